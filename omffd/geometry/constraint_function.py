"""The interface of a geometric constraint function: values of moving points and their gradient.

:meth:`omffd.geometry.Geometry.add_constraint` takes any :class:`ConstraintFunction`: the
built-in ones (:class:`~omffd.geometry.ThicknessGrid`, :class:`~omffd.geometry.EdgeRadius`,
:class:`~omffd.geometry.EnclosedVolume`, :class:`~omffd.geometry.SurfaceArea`, pyGeo's
``DVConstraints`` in plain NumPy) or a user's subclass.
"""

import abc

__all__ = ["ConstraintFunction"]


class ConstraintFunction(abc.ABC):
    """``K`` values ``c(x)`` of ``M`` points that move with the geometry, and ``dc/dx``.

    A subclass sets the attributes below in its constructor and implements :meth:`value` and
    :meth:`gradient`; the geometry embeds :attr:`points` once and evaluates both at their
    deformed coordinates.

    Attributes
    ----------
    points : (M, 3) ndarray
        The undeformed points the function is evaluated on.
    size : int
        Number of values ``K``.

    Examples
    --------
    >>> import numpy as np
    >>> import scipy.sparse as sp
    >>> class Height(ConstraintFunction):
    ...     size = 1
    ...     def __init__(self, point):
    ...         self.points = np.array([point], dtype=float)
    ...     def value(self, x):
    ...         return np.asarray(x, dtype=float).reshape(-1, 3)[:, 2]
    ...     def gradient(self, x):
    ...         return sp.csr_matrix(([1.0], ([0], [2])), shape=(1, 3))
    >>> Height([0.5, 0.5, 0.1]).value([[0.5, 0.5, 0.2]])
    array([0.2])
    """

    points = None
    size = None

    @abc.abstractmethod
    def value(self, x):
        """Return the values at the point coordinates ``x``.

        Parameters
        ----------
        x : (M, 3) array_like
            Coordinates of :attr:`points` (deformed or not).

        Returns
        -------
        (K,) ndarray
        """

    @abc.abstractmethod
    def gradient(self, x):
        """Return the derivative of :meth:`value` with respect to ``x.ravel()``.

        Parameters
        ----------
        x : (M, 3) array_like
            Coordinates of :attr:`points`.

        Returns
        -------
        (K, 3 M) scipy.sparse matrix or ndarray
        """
