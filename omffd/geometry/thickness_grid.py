"""Thickness at a grid of chordwise x spanwise stations (pyGeo's 2-D thickness constraints)."""

import numpy as np
import scipy.sparse as sp

from omffd._properties import FixedOptions, read_only
from omffd._validation import integer
from omffd.geometry.constraint_function import ConstraintFunction
from omffd.geometry.ray_cast import ray_intersections

__all__ = ["ThicknessGrid", "stations"]


def _polyline(points, n):
    """``n`` points spaced uniformly in index along a polyline (linear interpolation)."""
    pts = np.asarray(points, dtype=float)
    u = np.linspace(0.0, pts.shape[0] - 1, n)
    i = np.minimum(np.floor(u).astype(int), pts.shape[0] - 2)
    f = (u - i)[:, None]
    return (1 - f) * pts[i] + f * pts[i + 1]


def stations(le, te, n_span, n_chord):
    """Return grid points between leading- and trailing-edge polylines.

    Parameters
    ----------
    le, te : (L, 3) array_like
        The leading- and trailing-edge polylines (``L >= 2`` points each).
    n_span, n_chord : int
        Stations along the span (evenly along the polylines) and chordwise between them.

    Returns
    -------
    (n_span, n_chord, 3) ndarray
    """
    le, te = np.asarray(le, dtype=float), np.asarray(te, dtype=float)
    if le.ndim != 2 or le.shape[1] != 3 or le.shape[0] < 2 or te.shape != le.shape:
        raise ValueError(f"le and te must both have shape (L, 3) with L >= 2, got "
                         f"{le.shape} and {te.shape}")
    for name, k in (("n_span", n_span), ("n_chord", n_chord)):
        integer(k, name, lo=1)
    a, b = _polyline(le, int(n_span)), _polyline(te, int(n_span))
    f = np.linspace(0.0, 1.0, int(n_chord))[None, :, None]
    return (1 - f) * a[:, None, :] + f * b[:, None, :]


class ThicknessGrid(ConstraintFunction, FixedOptions):
    """Thicknesses at ``n_span x n_chord`` stations, measured along a direction.

    The stations are spread uniformly between the leading-edge and trailing-edge polylines
    ``le`` and ``te`` (the ends included: give polylines slightly inside the surface, as for
    pyGeo's ``addThicknessConstraints2D``). At each station the line along ``direction``
    is intersected with the closed triangulated ``surface``; the nearest hits on either side
    become two points of the constraint, embedded in the geometry and moved with it. The
    thickness is the distance between them.

    Parameters
    ----------
    le, te : (L, 3) array_like
        Leading- and trailing-edge polylines (same number of points, root to tip).
    n_span, n_chord : int
        Stations along the span and along the chord.
    vertices : (M, 3) array_like
    triangles : (T, 3) array_like of int
        The closed surface.
    direction : (3,) array_like
        Projection direction (default ``z``).

    Attributes
    ----------
    points : (2 K, 3) ndarray
        Upper hits (the first ``K = n_span * n_chord``, span-major), then lower hits.
    size : int
        ``K``.
    shape : (int, int)
        ``(n_span, n_chord)``.

    Examples
    --------
    >>> from omffd.mesh.sphere import icosphere
    >>> v, t = icosphere(3)
    >>> grid = ThicknessGrid([[-0.5, -0.1, 0], [-0.5, 0.1, 0]], [[0.5, -0.1, 0], [0.5, 0.1, 0]],
    ...                      2, 3, v, t)
    >>> np.round(grid.value(grid.points), 2)
    array([1.71, 1.99, 1.71, 1.71, 1.99, 1.71])
    """

    def __init__(self, le, te, n_span, n_chord, vertices, triangles, direction=(0, 0, 1)):
        grid = stations(le, te, n_span, n_chord)
        self._shape = grid.shape[:2]
        self._size = int(np.prod(self._shape))
        self._stations = grid.reshape(-1, 3)
        self._stations.setflags(write=False)
        d = np.asarray(direction, dtype=float)
        tp, tm, _, _ = ray_intersections(self._stations, d, vertices, triangles)
        miss = np.flatnonzero(np.isnan(tp) | np.isnan(tm))
        if miss.size:
            i, j = np.divmod(miss[0], self._shape[1])
            raise ValueError(f"ThicknessGrid: the line through station (span {i}, chord {j}) "
                             f"at {np.round(self._stations[miss[0]], 6).tolist()} does not "
                             f"cross the surface on both sides ({miss.size} stations miss); "
                             "move le/te inside the surface")
        d = d / np.linalg.norm(d)
        self._points = np.vstack([self._stations + tp[:, None] * d,
                                 self._stations + tm[:, None] * d])
        self._points.setflags(write=False)

    shape = read_only("_shape", "tuple of int: ``(n_span, n_chord)`` of the grid.")
    size = read_only("_size", "int: Number of values ``n_span * n_chord``.")
    stations = read_only("_stations", "(n_span * n_chord, 3) ndarray: The grid stations "
                                      "(read-only).")
    points = read_only("_points", "(M, 3) ndarray: The undeformed points the function is "
                                  "evaluated on (read-only).")

    def value(self, x):
        """Return the thicknesses at the point coordinates ``x``.

        Parameters
        ----------
        x : (2 K, 3) array_like
            Coordinates of :attr:`points` (deformed or not).

        Returns
        -------
        (K,) ndarray
            Distance between each upper and lower point.
        """
        x = np.asarray(x).reshape(2, self._size, 3)
        return np.linalg.norm(x[0] - x[1], axis=1)

    def gradient(self, x):
        """Return the derivative of :meth:`value` with respect to ``x.ravel()``.

        Parameters
        ----------
        x : (2 K, 3) array_like
            Coordinates of :attr:`points` (deformed or not).

        Returns
        -------
        (K, 6 K) scipy.sparse.csr_matrix
            Sparse.
        """
        x = np.asarray(x, dtype=float).reshape(2, self._size, 3)
        diff = x[0] - x[1]
        e = diff / np.linalg.norm(diff, axis=1)[:, None]
        k = np.arange(self._size)
        rows = np.repeat(k, 6)
        cols = np.concatenate([(3 * k[:, None] + np.arange(3)),
                               (3 * (k[:, None] + self._size) + np.arange(3))], axis=1).ravel()
        vals = np.concatenate([e, -e], axis=1).ravel()
        return sp.csr_matrix((vals, (rows, cols)), shape=(self._size, 6 * self._size))

    def __repr__(self):
        """Return a short description."""
        return f"ThicknessGrid(n_span={self._shape[0]}, n_chord={self._shape[1]})"
