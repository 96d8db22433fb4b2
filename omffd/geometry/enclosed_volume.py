"""Enclosed volume of a closed triangulation, or of the block spanned by a thickness grid."""

import numpy as np
import scipy.sparse as sp

from omffd._properties import FixedOptions, read_only
from omffd.geometry.constraint_function import ConstraintFunction
from omffd.geometry.ray_cast import check_triangulation

__all__ = ["EnclosedVolume"]


class EnclosedVolume(ConstraintFunction, FixedOptions):
    """Volume ``V = 1/6 sum_t x_a . (x_b x x_c)`` enclosed by a closed triangulation.

    The triangle vertices are the constraint's points, moved with the geometry; outward
    triangles give a positive volume. :meth:`from_thickness_grid` closes the block spanned
    by the upper and lower points of a :class:`~omffd.geometry.ThicknessGrid` (pyGeo's
    ``addVolumeConstraint`` measures this block).

    Parameters
    ----------
    vertices : (M, 3) array_like
    triangles : (T, 3) array_like of int

    Attributes
    ----------
    points : (M, 3) ndarray
    size : int
        1.

    Examples
    --------
    >>> from omffd.mesh.sphere import icosphere
    >>> vol = EnclosedVolume(*icosphere(3))
    >>> round(float(vol.value(vol.points)[0]), 3)  # 4/3 pi = 4.189
    4.153
    """

    @property
    def size(self):
        """int: Number of values, 1."""
        return 1

    def __init__(self, vertices, triangles):
        v, t = check_triangulation(vertices, triangles, "EnclosedVolume")
        self._points, self._triangles = v, t
        self._points.setflags(write=False)
        self._triangles.setflags(write=False)

    points = read_only("_points", "(M, 3) ndarray: The undeformed points the function is "
                                  "evaluated on (read-only).")
    triangles = read_only("_triangles", "(T, 3) int ndarray: The triangles (read-only).")

    @classmethod
    def from_thickness_grid(cls, grid):
        """Close the block between the upper and lower points of a thickness grid.

        Parameters
        ----------
        grid : ThicknessGrid
            With at least 2 x 2 stations.
        """
        ns, nc = grid.shape
        if ns < 2 or nc < 2:
            raise ValueError(f"a volume needs at least 2 x 2 thickness stations, got {ns} x {nc}")
        k = grid.size
        idx = np.arange(k).reshape(ns, nc)
        tris = []
        for face, flip in ((idx, False), (idx + k, True)):  # upper, lower
            a, b, c, d = face[:-1, :-1], face[1:, :-1], face[1:, 1:], face[:-1, 1:]
            q = np.concatenate([np.stack([a, b, c], -1).reshape(-1, 3),
                                np.stack([a, c, d], -1).reshape(-1, 3)])
            tris.append(q[:, ::-1] if flip else q)
        # the four sides, walked around the grid's border in one sense
        for line in (idx[0], idx[:, -1], idx[-1][::-1], idx[::-1, 0]):
            up, lo = line, line + k
            a, b, c, d = up[:-1], up[1:], lo[1:], lo[:-1]
            tris.append(np.concatenate([np.stack([a, b, c], -1), np.stack([a, c, d], -1)]))
        tris = np.concatenate(tris)
        vol = cls(grid.points, tris)
        if vol.value(grid.points)[0] < 0:  # orient outward
            vol = cls(grid.points, tris[:, ::-1])
        return vol

    def _corners(self, x):
        x = np.asarray(x, dtype=float).reshape(-1, 3)
        t = self._triangles
        return x[t[:, 0]], x[t[:, 1]], x[t[:, 2]]

    def value(self, x):
        """Return the enclosed volume at the vertex coordinates ``x``.

        Parameters
        ----------
        x : (M, 3) array_like
            Coordinates of :attr:`points` (deformed or not).

        Returns
        -------
        (1,) ndarray
            Positive for outward triangles.
        """
        a, b, c = self._corners(x)
        return np.array([np.einsum("ij,ij->", a, np.cross(b, c)) / 6.0])

    def gradient(self, x):
        """Return the derivative of :meth:`value` with respect to ``x.ravel()``.

        Parameters
        ----------
        x : (M, 3) array_like
            Coordinates of :attr:`points` (deformed or not).

        Returns
        -------
        (1, 3 M) scipy.sparse.csr_matrix
            Sparse.
        """
        a, b, c = self._corners(x)
        t = self._triangles
        cols = (3 * t[:, :, None] + np.arange(3)).ravel()
        vals = np.stack([np.cross(b, c), np.cross(c, a), np.cross(a, b)], axis=1).ravel() / 6
        g = sp.csr_matrix((vals, (np.zeros(cols.size, dtype=int), cols)),
                          shape=(1, self._points.size))
        g.sum_duplicates()
        return g

    def __repr__(self):
        """Return a short description."""
        return f"EnclosedVolume(M={self._points.shape[0]}, T={self._triangles.shape[0]})"
