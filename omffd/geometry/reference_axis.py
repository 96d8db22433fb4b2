"""Reference axis: a B-spline curve along a lifting surface (e.g. its quarter-chord line)."""

import numbers

import numpy as np

from omffd._messages import plain
from omffd._properties import FixedOptions, read_only
from omffd._validation import integer
from omffd.basis import BSplineBasis
from omffd.lattice.lattice import Lattice

__all__ = ["ReferenceAxis"]

_AXES = {"x": 0, "y": 1, "z": 2, 0: 0, 1: 1, 2: 2}
_DIRECTIONS = {"i": 0, "j": 1, "k": 2, 0: 0, 1: 1, 2: 2}
_SAMPLES = 257
_NEWTON = 8


def axis_index(value, name):
    """Return the coordinate index 0, 1 or 2 of ``value`` ("x", "y", "z" or an int)."""
    if isinstance(value, (bool, np.bool_)) or value not in _AXES:
        raise ValueError(f"{name} must be one of 'x', 'y', 'z', 0, 1, 2, got {plain(value)}")
    return _AXES[value]


class ReferenceAxis(FixedOptions):
    """A curve through given points, parameterized by ``s`` in [0, 1] from its first point.

    The curve interpolates ``points`` at their normalized chord-length parameters with a
    B-spline of degree ``min(degree, K - 1)`` (degree 1 is the polyline through the points).
    Points are attached to the axis by their parameter :meth:`project` (the closest point of
    the curve), and the global variables of :class:`~omffd.geometry.SectionTransform` act on
    their offsets from it, as pyGeo's ``addRefAxis`` does.

    Parameters
    ----------
    points : (K, 3) array_like
        Points on the axis, K >= 2, consecutive points distinct, ordered from root to tip.
    degree : int
        B-spline degree (default 1).
    span_axis, chord_axis : {"x", "y", "z", 0, 1, 2}
        Global coordinate directions of the span (rotation axis of the twist) and of the
        chord (default ``"y"`` and ``"x"``); the third is the normal (dihedral) direction.

    Attributes
    ----------
    points : (K, 3) ndarray
        The given points (read-only).
    params : (K,) ndarray
        Their parameters along the curve.
    span, chord, normal : (3,) ndarray
        Unit vectors of the frame.
    span_index, chord_index : int
        Their coordinate indices.
    basis : BSplineBasis
        The curve's B-spline basis.

    Every attribute is read-only: the curve is fitted once, so build a new axis to change
    one (a lattice's sections are attached to the axis they were given).

    Examples
    --------
    >>> axis = ReferenceAxis([[0.25, 0.0, 0.0], [0.5, 4.0, 0.0]])
    >>> axis.evaluate([0.5])
    array([[0.375, 2.   , 0.   ]])
    """

    def __init__(self, points, degree=1, span_axis="y", chord_axis="x"):
        pts = np.array(points, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] < 2:
            raise ValueError(f"points must have shape (K, 3) with K >= 2, got {np.shape(points)}")
        if not np.all(np.isfinite(pts)):
            raise ValueError("points must be finite")
        seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        if np.any(seg == 0):
            raise ValueError(f"points {int(np.flatnonzero(seg == 0)[0])} and "
                             f"{int(np.flatnonzero(seg == 0)[0]) + 1} coincide")
        integer(degree, "degree", lo=1)
        s_i, c_i = axis_index(span_axis, "span_axis"), axis_index(chord_axis, "chord_axis")
        if s_i == c_i:
            raise ValueError("span_axis and chord_axis must differ")
        eye = np.eye(3)
        span, chord = eye[s_i], eye[c_i]
        normal = np.abs(np.cross(span, chord))  # the remaining global direction, positive
        self._span_index, self._chord_index = s_i, c_i
        params = np.concatenate([[0.0], np.cumsum(seg)]) / seg.sum()
        p = min(int(degree), pts.shape[0] - 1)
        knots = None
        if p > 1:  # averaged knots (de Boor), so that the collocation matrix is regular
            inner = [params[j: j + p].mean() for j in range(1, pts.shape[0] - p)]
            knots = np.concatenate([np.zeros(p + 1), inner, np.ones(p + 1)])
        self._basis = BSplineBasis(pts.shape[0], p, knots)
        colloc = self._basis.dense(params)
        self._control = np.linalg.solve(colloc, pts)
        for array in (pts, params, span, chord, normal):
            array.setflags(write=False)
        self._points, self._params = pts, params
        self._span, self._chord, self._normal = span, chord, normal

    points = read_only("_points", "(K, 3) ndarray: The given points (read-only).")
    params = read_only("_params", "(K,) ndarray: Their parameters along the curve (read-only).")
    span = read_only("_span", "(3,) ndarray: Unit vector of the span direction (read-only).")
    chord = read_only("_chord", "(3,) ndarray: Unit vector of the chord direction (read-only).")
    normal = read_only("_normal", "(3,) ndarray: Unit vector of the third direction, "
                                  "positive (read-only).")
    span_index = read_only("_span_index", "int: Coordinate index of :attr:`span`.")
    chord_index = read_only("_chord_index", "int: Coordinate index of :attr:`chord`.")
    basis = read_only("_basis", "BSplineBasis: The curve's basis, degree ``min(degree, K - 1)``.")

    @classmethod
    def from_sections(cls, lattice, direction="j", chord_fraction=None, degree=1,
                      span_axis="y", chord_axis="x", reverse=False):
        """Axis through the centroids of the control-point sections of a lattice.

        Parameters
        ----------
        lattice : Lattice
            A 3-D lattice.
        direction : {"i", "j", "k", 0, 1, 2}
            Lattice index direction along the span: section ``m`` is the set of control
            points with that index equal to ``m``.
        chord_fraction : float, optional
            Place each axis point at this fraction of its section's extent along
            ``chord_axis`` (0.25 gives the quarter-chord line of a lattice that hugs the
            wing) instead of at the centroid.
        degree, span_axis, chord_axis
            As in :class:`ReferenceAxis`.
        reverse : bool
            Start the axis at the last section instead of the first (the axis starts at the
            root: span stretch keeps its first point in place, and control values run from
            it), e.g. for a left half wing whose lattice index runs from the tip.

        Returns
        -------
        ReferenceAxis
        """
        if not isinstance(lattice, Lattice):
            raise TypeError(f"lattice must be an omffd.Lattice, got {type(lattice).__name__}")
        if lattice.dim != 3:
            raise ValueError(f"lattice must be a 3-D omffd.Lattice, got a {lattice.dim}-D one")
        if isinstance(direction, (bool, np.bool_)) or direction not in _DIRECTIONS:
            raise ValueError(f"direction must be one of 'i', 'j', 'k', 0, 1, 2, got "
                             f"{plain(direction)}")
        d = _DIRECTIONS[direction]
        cp = np.moveaxis(np.asarray(lattice.control_points), d, 0).reshape(
            lattice.shape[d], -1, 3)
        pts = cp.mean(axis=1)
        if chord_fraction is not None:
            if isinstance(chord_fraction, (bool, np.bool_)) or not isinstance(
                    chord_fraction, numbers.Real):
                raise TypeError(f"chord_fraction must be a number in [0, 1], got "
                                f"{plain(chord_fraction)}")
            f = float(chord_fraction)
            if not 0.0 <= f <= 1.0:
                raise ValueError(f"chord_fraction must lie in [0, 1], got {plain(chord_fraction)}")
            c = axis_index(chord_axis, "chord_axis")
            lo, hi = cp[:, :, c].min(axis=1), cp[:, :, c].max(axis=1)
            pts[:, c] = lo + f * (hi - lo)
        if reverse:
            pts = pts[::-1]
        return cls(pts, degree=degree, span_axis=span_axis, chord_axis=chord_axis)

    def evaluate(self, s, deriv=False):
        """Return points of the curve (or its tangents ``dC/ds``) at parameters ``s``.

        Parameters
        ----------
        s : (N,) array_like
            Curve parameters (clipped to [0, 1]).
        deriv : bool
            The tangents instead of the points.

        Returns
        -------
        (N, 3) ndarray
        """
        s = np.clip(np.atleast_1d(np.asarray(s, dtype=float)), 0.0, 1.0)
        return self._basis.dense(s, deriv=deriv) @ self._control

    def project(self, points):
        """Parameters of the closest points of the curve, shape (N,).

        A coarse sampling of the curve gives a start, refined by Gauss-Newton steps on
        ``(C(s) - x) . C'(s) = 0`` and clipped to [0, 1].

        Parameters
        ----------
        points : (N, 3) array_like
            The points to project.

        Returns
        -------
        (N,) ndarray
            Parameters in [0, 1].
        """
        x = np.asarray(points, dtype=float)
        if x.ndim != 2 or x.shape[1] != 3:
            raise ValueError(f"points must have shape (N, 3), got {np.shape(points)}")
        grid = np.linspace(0.0, 1.0, _SAMPLES)
        curve = self.evaluate(grid)
        s = np.empty(x.shape[0])
        for a in range(0, x.shape[0], 4096):
            d2 = ((x[a: a + 4096, None, :] - curve[None]) ** 2).sum(axis=2)
            s[a: a + 4096] = grid[np.argmin(d2, axis=1)]
        for _ in range(_NEWTON):
            tan = self.evaluate(s, deriv=True)
            res = np.einsum("ij,ij->i", self.evaluate(s) - x, tan)
            s = np.clip(s - res / np.maximum(np.einsum("ij,ij->i", tan, tan), 1e-300), 0, 1)
        return s

    @property
    def root(self):
        """The first point of the axis, ``C(0)``."""
        return self.points[0]

    def __repr__(self):
        """Return a short description."""
        return (f"ReferenceAxis(K={self.points.shape[0]}, degree={self.basis.degree}, "
                f"span={'xyz'[self.span_index]!r}, chord={'xyz'[self.chord_index]!r})")
