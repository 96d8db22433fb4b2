"""Newton inversion of a lattice map cell by cell, each cell's points kept together.

Most points converge inside the knot-span cell their Newton start lies in: there the map
is one polynomial, whose ``m`` control points and 1-D span tables are the same for all the
cell's points. The points are grouped by cell once, and every iteration of a piece of a
cell (a few thousand points, two threads) runs on contiguous arrays in cache: no regrouping,
no gathers over all points between iterations. A point whose iterate leaves its cell, takes
a limited step, or does not converge in a few iterations is handed back for the general
iteration (:func:`omffd.lattice.inversion.invert_map`), so the result is the same root.
"""

import numpy as np

from omffd._parallel import parallel
from omffd.lattice.cell_rows import cell_map, small_inverse_rows
from omffd.lattice.evaluation import cell_pieces

__all__ = ["cell_newton"]

_PIECE = 4096  # points of one cell iterated together
_MAX_ITER = 8
_TOL = 1e-13
_MAX_STEP = 0.25
_MAX_RATE = 0.01  # chord steps converging slower than this are left to Newton


def _iterate(lattice, block, first, span_lo, span_hi, u, target):
    """Iterate one piece of a cell; return the iterates and an accepted flag, (n,).

    The first step is Newton's; the next ones are chord steps with the same Jacobian (the
    map's values only: a third of the work), which converge linearly at a rate ``r`` about
    ``L s_1`` (``s_1`` the first step). A point stops when the error left after its step
    ``s_k``, about ``s_k r / (1 - r)`` with ``r = s_k / s_{k-1}``, is below ``_TOL / 10``
    with a factor two to spare (``r <= 0.01``): 1e-14 in parametric space.
    """
    n, dim = u.shape
    u = np.ascontiguousarray(u.T)  # (dim, n)
    target = np.ascontiguousarray(target.T)
    ok = np.zeros(n, dtype=bool)
    active = np.arange(n)
    prev = np.full(n, np.inf)
    inv = None
    for it in range(_MAX_ITER):
        ua = u if it == 0 else u[:, active]
        x, jac = cell_map(lattice, block, ua.T, first, it == 0)
        x -= target if it == 0 else target[:, active]
        if it == 0:
            inv = small_inverse_rows(jac)
        step = inv[:, 0] * x[0]
        for j in range(1, dim):
            step += inv[:, j] * x[j]
        new = ua - step
        np.abs(step, out=step)
        big = step.max(axis=0)
        with np.errstate(all="ignore"):
            rate = big / prev[active] if it else np.zeros(active.size)  # no rate yet
            done = (big <= _TOL) | ((it > 0) & (rate <= _MAX_RATE)
                                    & (2.0 * big * rate <= 0.1 * _TOL))
        # leaving the cell, a limited, non-finite or slowly converging step: left to the
        # general iteration
        keep = (big <= _MAX_STEP) & ~(rate > _MAX_RATE)  # False for NaN too
        for d in range(dim):
            keep &= (new[d] >= span_lo[d]) & (new[d] <= span_hi[d])
        if it == 0:
            u = new
        else:
            u[:, active] = new
        ok[active[done & keep]] = True
        prev[active] = big
        active = active[~done & keep]
        if active.size == 0:
            break
        inv = inv[:, :, ~done & keep]
    return u.T, ok


def cell_newton(lattice, points, start, lo=-0.5, hi=1.5):
    """Newton's iteration on ``x(U) = points`` within the knot-span cell of each start.

    Parameters
    ----------
    lattice : Lattice
        The lattice.
    points : (N, dim) ndarray
        Physical points.
    start : (N, dim) ndarray
        Newton starts, within ``[lo, hi]``.
    lo, hi : float
        Bounds of the iterates (the end cells' polynomials extend up to them).

    Returns
    -------
    params : (N, dim) ndarray
        Parametric coordinates where ``ok``.
    ok : (N,) bool ndarray
        Converged to 1e-13 in parametric space within the start's cell (or its extension
        beyond ``[0, 1]`` up to ``[lo, hi]`` for an end cell); the other points need the
        general iteration.

    Examples
    --------
    >>> import omffd
    >>> cp = omffd.Lattice.box([0, 0], [1, 1], (4, 4), degree=2).control_points.copy()
    >>> cp[1, 1] += 0.05  # a curvilinear lattice
    >>> lat = omffd.Lattice(cp, degree=2)
    >>> x = lat.evaluate([[0.3, 0.6]])
    >>> params, ok = cell_newton(lat, x, np.array([[0.31, 0.59]]))
    >>> np.allclose(params, [[0.3, 0.6]], atol=1e-14), ok.tolist()
    (True, [True])
    """
    npt, dim = points.shape
    params = np.array(start, dtype=float)
    ok = np.zeros(npt, dtype=bool)
    order, starts, first = lattice.cell_groups(start)
    cp = lattice.control_points
    widths = [b.width for b in lattice.bases]
    tables = [b.span_tables() if b.kind == "bspline" else None for b in lattice.bases]

    def bounds(f):
        low, high = np.empty(dim), np.empty(dim)
        for d, b in enumerate(lattice.bases):
            last = b.n - b.degree - 1
            if tables[d] is None:  # one cell (Bernstein)
                low[d], high[d] = lo, hi
                continue
            _, _, left, width = tables[d]
            low[d] = lo if f[d] == 0 else left[f[d]]
            high[d] = hi if f[d] == last else left[f[d]] + width[f[d]]
        return low, high

    def piece(item):
        g, sl = item
        rows = order[sl]
        f = first[g]
        block = cp[tuple(slice(f[d], f[d] + widths[d]) for d in range(dim))]
        block = block.reshape(-1, widths[-1] * dim).T
        low, high = bounds(f)
        u, good = _iterate(lattice, block, f, low, high, np.take(params, rows, axis=0),
                           np.take(points, rows, axis=0))
        params[rows] = u
        ok[rows] = good

    parallel(piece, cell_pieces(starts, _PIECE))
    return params, ok
