"""From a thick wing surface to a vortex-lattice camber mesh and thickness-to-chord ratios.

The aerodynamic stand-in (OpenAeroStruct) works on a camber surface ``mesh (nx, ny, 3)`` and a
streamwise thickness-to-chord ratio per spanwise panel. :class:`VLMSurfaceMap` derives both
from the deformed thick surface, so that every change the pilot points make -- sweep,
dihedral, chord, twist and thickness -- reaches the aerodynamics:

- camber node ``(k, j)`` is the mid-point of the upper and lower surface nodes at the same
  chord fraction of spanwise station ``j`` (a constant sparse linear map);
- thickness-to-chord of station ``j`` is ``t_j / c_j`` with ``t_j`` the largest distance
  between an upper and a lower node at the same chord fraction and ``c_j`` the distance
  from the leading to the trailing edge; the panel value is the mean of its two stations.

The mesh follows OpenAeroStruct's half-wing convention: ``mesh[0]`` is the leading edge,
``mesh[:, 0]`` the tip at ``y = -semispan`` and ``mesh[:, -1]`` the root at ``y = 0`` (the
surface's ``y`` is mirrored).
"""

import numpy as np
import scipy.sparse as sp

from omffd._messages import plain

__all__ = ["VLMSurfaceMap"]


class VLMSurfaceMap:
    """Camber mesh and thickness-to-chord of a structured thick wing surface.

    Parameters
    ----------
    n_chord : int
        Chordwise stations per surface of the thick surface (``2 n_chord - 2`` distinct nodes
        around each station, see :func:`omffd.mesh.wing.wing_triangulation`).
    n_span : int
        Spanwise stations of the thick surface; all become vortex-lattice stations.
    n_vlm_chord : int
        Chordwise nodes of the camber mesh: the surface stations ``round(linspace(0, n_chord -
        1, n_vlm_chord))`` (leading and trailing edge included).

    Attributes
    ----------
    shape : tuple
        ``(nx, ny, 3)`` of the camber mesh.
    matrix : (nx * ny * 3, M * 3) scipy.sparse.csr_matrix
        ``mesh.ravel() = matrix @ points.ravel()`` for the ``M = (2 n_chord - 2) n_span``
        surface points.

    Examples
    --------
    >>> from omffd.aero.wing_geometry import WingGeometry
    >>> wing = WingGeometry.dlr_f4()
    >>> vlm = VLMSurfaceMap(wing.n_chord, wing.n_span, wing.n_vlm_chord)
    >>> vlm.mesh(wing.points).shape
    (5, 21, 3)
    >>> toc = vlm.thickness_to_chord(wing.points)      # root 15 %, outboard of the kink 12 %
    >>> round(float(toc[-1]), 3), round(float(toc[0]), 3)
    (0.15, 0.122)
    """

    def __init__(self, n_chord, n_span, n_vlm_chord):
        for name, val, low in (("n_chord", n_chord, 3), ("n_span", n_span, 2),
                               ("n_vlm_chord", n_vlm_chord, 2)):
            if not isinstance(val, (int, np.integer)) or val < low:
                raise ValueError(f"{name} must be an integer >= {low}, got {plain(val)}")
        if n_vlm_chord > n_chord:
            raise ValueError(f"n_vlm_chord ({n_vlm_chord}) must not exceed n_chord ({n_chord})")
        self.n_chord, self.n_span, self.n_vlm_chord = int(n_chord), int(n_span), int(n_vlm_chord)
        m = 2 * self.n_chord - 2
        self.n_points = m * self.n_span
        i = np.arange(self.n_chord)                       # chord station, LE (0) to TE
        j = np.arange(self.n_span)
        # node rows of the upper and lower surface at station (i, j); the TE is node 0
        self._upper = j[None, :] * m + (self.n_chord - 1 - i)[:, None] % m
        self._lower = j[None, :] * m + (self.n_chord - 1 + i)[:, None] % m
        self._le, self._te = self._upper[0], self._upper[-1]
        self.shape = (self.n_vlm_chord, self.n_span, 3)
        self.matrix = self._camber_matrix()

    def _camber_matrix(self):
        ks = np.round(np.linspace(0, self.n_chord - 1, self.n_vlm_chord)).astype(int)
        nx, ny = self.n_vlm_chord, self.n_span
        k, jj, a = np.meshgrid(np.arange(nx), np.arange(ny), np.arange(3), indexing="ij")
        j = ny - 1 - jj                                    # tip first
        row = ((k * ny + jj) * 3 + a).ravel()
        sign = np.where(a == 1, -0.5, 0.5).ravel()         # y mirrored
        up = (self._upper[ks[k], j] * 3 + a).ravel()
        lo = (self._lower[ks[k], j] * 3 + a).ravel()
        return sp.csr_matrix((np.concatenate([sign, sign]),
                              (np.concatenate([row, row]), np.concatenate([up, lo]))),
                             shape=(nx * ny * 3, self.n_points * 3))

    def _check(self, points):
        pts = np.asarray(points)
        if pts.shape != (self.n_points, 3):
            raise ValueError(f"points must have shape ({self.n_points}, 3), got {pts.shape}")
        return pts

    def mesh(self, points):
        """Camber mesh of the surface.

        Parameters
        ----------
        points : (M, 3) array_like
            Surface nodes (:attr:`omffd.aero.WingGeometry.points` order).

        Returns
        -------
        (nx, ny, 3) ndarray
            Leading edge first, tip first, ``y`` mirrored (OpenAeroStruct's half wing).
        """
        pts = self._check(points)
        return (self.matrix @ pts.reshape(-1)).reshape(self.shape)

    def _station_parts(self, pts):
        gap = pts[self._upper] - pts[self._lower]           # (n_chord, n_span, 3)
        dist = np.sqrt(np.sum(gap * gap, axis=-1))
        arg = np.argmax(dist, axis=0)                       # thickest chord station per span
        j = np.arange(self.n_span)
        t = dist[arg, j]
        chord_vec = pts[self._te] - pts[self._le]
        c = np.sqrt(np.sum(chord_vec * chord_vec, axis=-1))
        return gap[arg, j], t, chord_vec, c, arg

    def station_thickness_to_chord(self, points):
        """Thickness-to-chord ratio of every spanwise station.

        Parameters
        ----------
        points : (M, 3) array_like
            Surface nodes.

        Returns
        -------
        (n_span,) ndarray
            Root to tip.
        """
        _, t, _, c, _ = self._station_parts(self._check(points))
        return t / c

    def thickness_to_chord(self, points):
        """Thickness-to-chord ratio per vortex-lattice panel.

        Parameters
        ----------
        points : (M, 3) array_like
            Surface nodes.

        Returns
        -------
        (ny - 1,) ndarray
            Panel values in the mesh's order (tip first): the mean of the panel's two stations.
        """
        r = self.station_thickness_to_chord(points)[::-1]
        return 0.5 * (r[1:] + r[:-1])

    def thickness_to_chord_jacobian(self, points):
        """Exact derivative of :meth:`thickness_to_chord` with respect to ``points``.

        The thickest station is held (the maximum is differentiated at its argument).

        Parameters
        ----------
        points : (M, 3) array_like
            Surface nodes.

        Returns
        -------
        (ny - 1, M * 3) scipy.sparse.csr_matrix
        """
        pts = self._check(points)
        gap, t, chord_vec, c, arg = self._station_parts(pts)
        j = np.arange(self.n_span)
        d_t = gap / t[:, None] / c[:, None]                            # d(t/c)/d upper node
        d_c = -(t / c**2)[:, None] * chord_vec / c[:, None]            # d(t/c)/d TE node
        nodes = np.stack([self._upper[arg, j], self._lower[arg, j], self._te, self._le], axis=1)
        vals = np.stack([d_t, -d_t, d_c, -d_c], axis=1)                # (n_span, 4, 3)
        rows = np.repeat(j, 12)
        cols = (nodes[:, :, None] * 3 + np.arange(3)).reshape(-1)
        station = sp.csr_matrix((vals.reshape(-1), (rows, cols)),
                                shape=(self.n_span, self.n_points * 3))
        ny = self.n_span
        panel = sp.csr_matrix((np.full(2 * (ny - 1), 0.5),
                               (np.repeat(np.arange(ny - 1), 2),
                                (ny - 1 - np.stack([np.arange(ny - 1), np.arange(1, ny)],
                                                   axis=1)).ravel())), shape=(ny - 1, ny))
        return (panel @ station).tocsr()
