"""Global design variables along a reference axis: twist, chord, sweep, dihedral, span."""

import numpy as np

from omffd._messages import plain
from omffd._properties import FixedOptions, read_only
from omffd._validation import integer
from omffd.basis import BSplineBasis

__all__ = ["GlobalVariable"]

KINDS = ("twist", "chord", "sweep", "dihedral", "stretch")
_BASELINE = {"twist": 0.0, "chord": 1.0, "sweep": 0.0, "dihedral": 0.0, "stretch": 0.0}


class GlobalVariable(FixedOptions):
    """A per-section global variable, a B-spline function of a few control values.

    The value at axis parameter ``s`` is ``g(s) = sum_k N_k(s) c_k``, with ``N_k`` the
    B-spline basis of ``n_control`` functions and degree ``min(degree, n_control - 1)`` on
    [0, 1] (a constant for one control value), as pyGeo's ``addGlobalDV`` functions evaluate
    a spline along the reference axis. :class:`~omffd.geometry.SectionTransform` gives the
    meaning of each kind:

    - ``"twist"``: rotation of the section about the span direction through its axis point,
      in degrees, right-handed about ``+span``;
    - ``"chord"``: scale factor of the section's offsets from the axis in the chord-normal
      plane (baseline 1);
    - ``"sweep"``: translation of the section along the chord direction (a shear in x along
      the span), in length units;
    - ``"dihedral"``: translation along the normal direction (a shear in z);
    - ``"stretch"``: relative span stretch; a section at span distance ``y`` from the root
      moves by ``g(s) y`` along the span.

    Parameters
    ----------
    name : str
        Design variable name.
    kind : {"twist", "chord", "sweep", "dihedral", "stretch"}
    n_control : int
        Number of control values (default 1: one value for the whole axis).
    value : float or (n_control,) array_like, optional
        Initial control values (default the baseline: 1 for chord, 0 otherwise).
    degree : int
        B-spline degree of ``g`` (default 1, piecewise linear between the control values).

    Notes
    -----
    Every attribute is read-only: :meth:`Geometry.add_global_variable
    <omffd.geometry.Geometry.add_global_variable>` copies the initial values, and
    :meth:`Geometry.update <omffd.geometry.Geometry.update>` changes the current ones.

    Examples
    --------
    >>> twist = GlobalVariable("twist", "twist", n_control=3)
    >>> twist.shape_functions([0.0, 0.25, 1.0])
    array([[1. , 0. , 0. ],
           [0.5, 0.5, 0. ],
           [0. , 0. , 1. ]])
    """

    def __init__(self, name, kind, n_control=1, value=None, degree=1):
        if not isinstance(name, str) or not name:
            raise TypeError(f"name must be a non-empty str, got {plain(name)}")
        name = str(name)  # a numpy str shows as np.str_('...') in messages
        if kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, got {plain(kind)}")
        integer(n_control, "n_control", lo=1)
        integer(degree, "degree", lo=1)
        self._name, self._kind, self._size = name, kind, int(n_control)
        self._value = self.check(_BASELINE[kind] if value is None else value)
        self._value.setflags(write=False)
        self._basis = (None if self._size == 1
                       else BSplineBasis(self._size, min(int(degree), self._size - 1)))

    name = read_only("_name", "str: Design variable name.")
    kind = read_only("_kind", "str: One of :data:`KINDS`.")
    size = read_only("_size", "int: Number of control values.")
    value = read_only("_value", "(n_control,) ndarray: The initial control values (read-only; "
                                "the current ones are the geometry's, see Geometry.values).")

    @property
    def baseline(self):
        """float: The value that leaves the geometry unchanged (1 for chord, 0 otherwise)."""
        return _BASELINE[self._kind]

    def check(self, value):
        """Return ``value`` as a finite (n_control,) float array, or raise naming it.

        Parameters
        ----------
        value : float or array_like
            One value for every control value, or ``n_control`` of them.

        Returns
        -------
        (n_control,) ndarray
        """
        v = np.array(np.broadcast_to(np.asarray(value, dtype=float), (self.size,))
                     if np.ndim(value) == 0 else value, dtype=float)
        if v.shape != (self.size,):
            raise ValueError(f"global variable {self.name!r} needs {self.size} values, got "
                             f"shape {np.shape(value)}")
        if not np.all(np.isfinite(v)):
            raise ValueError(f"global variable {self.name!r} must be finite")
        return v

    def shape_functions(self, s):
        """Return the matrix ``N_k(s)`` of the B-spline of the control values at ``s``.

        Parameters
        ----------
        s : (N,) array_like
            Parameters along the reference axis (clipped to [0, 1]).

        Returns
        -------
        (N, n_control) ndarray
            Ones for a single control value.
        """
        s = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, 1.0)
        if self._basis is None:
            return np.ones((s.size, 1))
        return self._basis.dense(s)

    def __repr__(self):
        """Return a short description."""
        return f"GlobalVariable({self.name!r}, {self.kind!r}, n_control={self.size})"
