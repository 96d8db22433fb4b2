"""Enclosed volume of a closed triangulated surface (Sec. IV.F)."""

import numpy as np
import scipy.sparse as sp

from omffd._properties import read_only
from omffd.manipulation.constraints.base import GeometricConstraint

__all__ = ["VolumeConstraint"]


def _skew(v):
    """Cross-product matrices of the rows of ``v``, shape (T, 3, 3)."""
    z = np.zeros(v.shape[0])
    return np.stack([np.stack([z, -v[:, 2], v[:, 1]], 1),
                     np.stack([v[:, 2], z, -v[:, 0]], 1),
                     np.stack([-v[:, 1], v[:, 0], z], 1)], 1)


class VolumeConstraint(GeometricConstraint):
    """Hold the volume enclosed by a closed, consistently oriented triangle surface.

    ``V = 1/6 sum_t x_a . (x_b x x_c)`` over triangles ``(a, b, c)``; outward-oriented
    triangles give a positive volume.

    Parameters
    ----------
    vertices : (M, 3) array_like
        Surface vertices.
    triangles : (T, 3) array_like of int
        Vertex indices of each triangle.
    target : float, optional
        Volume to hold (default: the original volume).
    """

    name = "VolumeConstraint"

    def __init__(self, vertices, triangles, target=None):
        super().__init__(vertices, target)
        try:
            tri = np.array(triangles)
        except (TypeError, ValueError):
            raise TypeError(f"{self.name}: triangles must be a (T, 3) int array") from None
        if self.points.shape[1] != 3:
            raise ValueError(f"{self.name}: vertices must have shape (M, 3)")
        if tri.ndim != 2 or tri.shape[1] != 3 or tri.shape[0] < 4:
            raise ValueError(f"{self.name}: triangles must have shape (T, 3) with T >= 4, got "
                             f"{tri.shape}")
        if not np.issubdtype(tri.dtype, np.integer):
            raise ValueError(f"{self.name}: triangles must hold integer vertex indices")
        if tri.min() < 0 or tri.max() >= self.points.shape[0]:
            raise ValueError(f"{self.name}: triangles index vertices outside 0.."
                             f"{self.points.shape[0] - 1}")
        tri.setflags(write=False)
        self._triangles = tri

    triangles = read_only("_triangles", "Vertex indices of each triangle, (T, 3) (read-only).")

    def _corners(self, x):
        t = self._triangles
        return x[t[:, 0]], x[t[:, 1]], x[t[:, 2]]

    def _value(self, x):
        a, b, c = self._corners(x)
        return np.einsum("ij,ij->", a, np.cross(b, c)) / 6.0

    def _grad_x(self, x):
        a, b, c = self._corners(x)
        g = np.zeros_like(x)
        t = self._triangles
        np.add.at(g, t[:, 0], np.cross(b, c) / 6.0)
        np.add.at(g, t[:, 1], np.cross(c, a) / 6.0)
        np.add.at(g, t[:, 2], np.cross(a, b) / 6.0)
        return g

    def _hess_x(self, x):
        a, b, c = self._corners(x)
        t = self._triangles
        m = x.shape[0]
        rows, cols, vals = [], [], []
        # d2V / dx_p dx_q = -[x_r]x / 6 for each cyclic (p, q, r), and its transpose
        for p, q, r in ((0, 1, c), (1, 2, a), (2, 0, b)):
            blk = -_skew(r) / 6.0
            for vp, vq, bb in ((t[:, p], t[:, q], blk), (t[:, q], t[:, p],
                                                         blk.transpose(0, 2, 1))):
                ii = (3 * vp[:, None, None] + np.arange(3)[None, :, None]).repeat(3, 2)
                jj = (3 * vq[:, None, None] + np.arange(3)[None, None, :]).repeat(3, 1)
                rows.append(ii.ravel())
                cols.append(jj.ravel())
                vals.append(bb.ravel())
        return sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows),
                                                     np.concatenate(cols))), shape=(3 * m, 3 * m))
