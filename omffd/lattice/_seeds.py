"""Newton starts for the inversion of a curvilinear lattice map (internal).

Samples of the map on a parametric grid, and for many points a uniform grid over their
bounding box whose cells each keep an affine start ``u = c + A X`` (the linearization at a
sample near the cell's centre). Kept per lattice while it lives: its control net is
read-only.
"""

import weakref

import numpy as np
from scipy.spatial import cKDTree

from omffd._parallel import workers
from omffd.lattice.evaluation import small_inverse

__all__ = ["Seeds", "lattice_seeds"]

_GRID_POINTS_PER_CELL = 2  # points per grid cell above which starts come from a grid


def _sample_params(lattice, per_span):
    axes = []
    for b in lattice.bases:
        edges = b.breakpoints
        axes.append(np.unique(np.concatenate(
            [np.linspace(a, c, per_span + 1) for a, c in zip(edges[:-1], edges[1:])]
        )))
    grids = np.meshgrid(*axes, indexing="ij")
    return np.stack([g.ravel() for g in grids], axis=1)



class Seeds:
    """Samples of a lattice map for Newton starts: the nearest sample, moved by its Jacobian.

    For many points the nearest sample is not searched per point: each cell of a uniform
    grid over the samples' bounding box keeps the sample nearest to its centre (one KD-tree
    query per cell), and a point takes its cell's (arithmetic, no search).

    Parameters
    ----------
    lattice : Lattice
        The lattice.
    per_span : int
        Samples per knot span and direction.
    npoints : int
        How many points are to be started (the grid is built for many).

    Examples
    --------
    >>> import omffd
    >>> cp = omffd.Lattice.box([0, 0], [1, 1], (4, 4), degree=2).control_points.copy()
    >>> cp[1, 1] += 0.05
    >>> lat = omffd.Lattice(cp, degree=2)
    >>> seeds = Seeds(lat, 4, 1)
    >>> u = seeds.start(lat.evaluate([[0.3, 0.6]]))
    >>> bool(np.abs(u - [0.3, 0.6]).max() < 0.01)
    True
    """

    def __init__(self, lattice, per_span, npoints):
        self.u = _sample_params(lattice, per_span)
        self.x, jac = lattice.map_and_jacobian(self.u)
        self.jinv = small_inverse(jac)[0]
        self.tree = cKDTree(self.x)
        self.grid = None
        per_axis = max(len(np.unique(self.u[:, d])) for d in range(lattice.dim))
        # as many grid cells as samples per axis: twice as many (8x the cells in 3-D) made
        # the starts a little closer (1.21 against 1.29 evaluations of the map a point after
        # the Jacobian's, on a warped net) but the grid's queries and lookups cost more
        self.cells = cells = per_axis
        if self.wants_grid(npoints):
            lo, hi = self.x.min(axis=0), self.x.max(axis=0)
            h = (hi - lo) / cells
            axes = [lo[d] + h[d] * (np.arange(cells) + 0.5) for d in range(lattice.dim)]
            centres = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(
                -1, lattice.dim)
            # a sample near the centre is enough (approximate search, within 1.5x)
            near = self.tree.query(centres, eps=0.5, workers=workers())[1]
            # per cell the start's affine map u = c + A X, (cells^dim, dim + dim^2)
            jinv = self.jinv[near]
            const = self.u[near] - np.einsum("nij,nj->ni", jinv, self.x[near])
            table = np.concatenate([const, jinv.reshape(near.size, -1)], axis=1)
            self.grid = (lo, 1.0 / h, cells, np.ascontiguousarray(table.T))  # entry-major

    def wants_grid(self, npoints):
        """Whether ``npoints`` points are many enough for the grid of starts.

        Parameters
        ----------
        npoints : int
            Number of points.

        Returns
        -------
        bool
        """
        return npoints >= _GRID_POINTS_PER_CELL * self.cells ** self.u.shape[1]

    def start(self, points):
        """Newton starts of points, within [-0.5, 1.5].

        Parameters
        ----------
        points : (M, dim) ndarray
            Physical points.

        Returns
        -------
        (M, dim) ndarray
            Parametric starts.
        """
        if self.grid is None:
            near = self.tree.query(points, eps=0.5, workers=workers())[1]
        else:
            lo, inv_h, cells, table = self.grid
            ijk = ((points - lo) * inv_h).astype(np.intp)
            np.clip(ijk, 0, cells - 1, out=ijk)
            dim = points.shape[1]
            maps = np.take(table, np.ravel_multi_index(tuple(ijk.T), (cells,) * dim), axis=1)
            u = maps[:dim].copy()  # c + A X, entry by entry: contiguous rows
            for i in range(dim):
                for j in range(dim):
                    u[i] += maps[dim + dim * i + j] * points[:, j]
            return np.clip(u, -0.5, 1.5, out=u).T
        u = self.u[near] - np.einsum("nij,nj->ni", self.jinv[near], self.x[near] - points)
        return np.clip(u, -0.5, 1.5)


_SEEDS = weakref.WeakKeyDictionary()  # lattice -> {per_span: Seeds}


def lattice_seeds(lattice, per_span, npoints):
    """Return the lattice's seeds, kept while it lives (its control net is read-only).

    Parameters
    ----------
    lattice : Lattice
        The lattice.
    per_span : int
        Samples per knot span and direction.
    npoints : int
        How many points are to be started: seeds without the grid are rebuilt with it
        when they are many.

    Returns
    -------
    Seeds

    Examples
    --------
    >>> import omffd
    >>> cp = omffd.Lattice.box([0, 0], [1, 1], (4, 4), degree=2).control_points.copy()
    >>> cp[1, 1] += 0.05
    >>> lat = omffd.Lattice(cp, degree=2)
    >>> lattice_seeds(lat, 4, 10) is lattice_seeds(lat, 4, 10)
    True
    """
    kept = _SEEDS.setdefault(lattice, {})
    seeds = kept.get(per_span)
    if seeds is None or (seeds.grid is None and seeds.wants_grid(npoints)):
        seeds = kept[per_span] = Seeds(lattice, per_span, npoints)
    return seeds
