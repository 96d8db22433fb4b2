"""User-defined global design variables: a function of (values, section coordinates)."""

import numpy as np

from omffd._messages import plain
from omffd._properties import FixedOptions, read_only

__all__ = ["CustomVariable"]


class CustomVariable(FixedOptions):
    """A global variable given as a Python function with its Jacobian.

    ``func(values, coords)`` returns the displacement (M, 3) it adds to the points ``coords``
    (M, 3) it acts on (the original lattice control points or pilot points), and
    ``jacobian(values, coords)`` its derivative with respect to ``values``, shape
    (M, 3, size). The displacement is added after the built-in global variables (see
    :class:`~omffd.geometry.SectionTransform`).

    Parameters
    ----------
    name : str
        Design variable name.
    func : callable
        ``func(values, coords) -> (M, 3)``.
    jacobian : callable
        ``jacobian(values, coords) -> (M, 3, size)``.
    value : float or (size,) array_like
        Initial values (their number is the size of the variable).

    Notes
    -----
    Every attribute is read-only: :meth:`Geometry.add_global_variable
    <omffd.geometry.Geometry.add_global_variable>` copies the initial values, and
    :meth:`Geometry.update <omffd.geometry.Geometry.update>` changes the current ones.

    Examples
    --------
    >>> def bump(v, x):
    ...     return np.outer(np.sin(np.pi * x[:, 1]), [0.0, 0.0, 1.0]) * v[0]
    >>> def bump_jac(v, x):
    ...     return bump(np.ones(1), x)[:, :, None]
    >>> var = CustomVariable("bump", bump, bump_jac, value=0.0)
    """

    kind = "custom"

    def __init__(self, name, func, jacobian, value):
        if not isinstance(name, str) or not name:
            raise TypeError(f"name must be a non-empty str, got {plain(name)}")
        name = str(name)  # a numpy str shows as np.str_('...') in messages
        if not callable(func) or not callable(jacobian):
            raise TypeError(f"custom variable {name!r}: func and jacobian must be callable")
        self._name, self._func, self._jacobian = name, func, jacobian
        self._size = int(np.size(value))
        if self._size == 0:
            raise ValueError(f"custom variable {name!r}: value must hold at least one number")
        self._value = self.check(value)
        self._value.setflags(write=False)

    name = read_only("_name", "str: Design variable name.")
    size = read_only("_size", "int: Number of values.")
    value = read_only("_value", "(size,) ndarray: The initial values (read-only; the current "
                                "ones are the geometry's, see Geometry.values).")
    func = read_only("_func", "callable: ``func(values, coords) -> (M, 3)``.")
    jacobian_func = read_only("_jacobian", "callable: ``jacobian(values, coords) -> "
                                           "(M, 3, size)`` as given.")

    def check(self, value):
        """Return ``value`` as a finite (size,) float array, or raise naming it.

        Parameters
        ----------
        value : array_like
            Control values, ``size`` of them.

        Returns
        -------
        (size,) ndarray
        """
        v = np.array(value, dtype=float).reshape(-1)
        if v.shape != (self.size,) or not np.all(np.isfinite(v)):
            raise ValueError(f"custom variable {self.name!r} needs {self.size} finite values, "
                             f"got {np.shape(value)}")
        return v

    def displacement(self, value, coords):
        """Call ``func`` and check its result.

        Parameters
        ----------
        value : (size,) ndarray
            The variable's values.
        coords : (M, 3) ndarray
            The section points it moves.

        Returns
        -------
        (M, 3) ndarray
            The displacement ``func(value, coords)``.
        """
        out = np.asarray(self._func(value, coords), dtype=float)
        if out.shape != coords.shape:
            raise ValueError(f"custom variable {self.name!r}: func returned shape {out.shape}, "
                             f"expected {coords.shape}")
        return out

    def jacobian(self, value, coords):
        """Call ``jacobian`` and check its result.

        Parameters
        ----------
        value : (size,) ndarray
            The variable's values.
        coords : (M, 3) ndarray
            The section points it moves.

        Returns
        -------
        (M, 3, size) ndarray
            ``d func / d value``.
        """
        out = np.asarray(self._jacobian(value, coords), dtype=float)
        if out.shape != coords.shape + (self.size,):
            raise ValueError(f"custom variable {self.name!r}: jacobian returned shape "
                             f"{out.shape}, expected {coords.shape + (self.size,)}")
        return out

    def __repr__(self):
        """Return a short description."""
        return f"CustomVariable({self.name!r}, size={self.size})"
