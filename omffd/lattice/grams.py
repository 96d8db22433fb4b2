"""Blending gradients of a lattice and their weighted Grams, cell by cell (Eqs. (25), (39)).

The physics-based energy needs ``G[a, k, b, l] = sum_i w_i g_ak(x_i) g_bl(x_i)`` with
``g_ak = d b_a / d x_k`` over integration points. Inside a knot-span cell the same ``m``
control points are nonzero, so ``G`` is assembled as one ``(m, dim, m, dim)`` block per cell.
Two exact ways are used:

- on an affine (box) lattice every blending function is, inside a cell, a polynomial of the
  local coordinates, so ``G`` is a contraction of its Bernstein coefficients with the
  weighted Bernstein *moments* ``sum_i w_i B_a(tau_s) B_b(tau_t) B_c(tau_u)`` (degree 2p) of
  the points of the cell; the cost per point is one row of moments, which makes Eq. (39) over
  millions of mesh nodes cheap, and the Bernstein form keeps it free of cancellation. On a
  rectilinear net (a separable map, ``x_d = f_d(U_d)``) the Jacobian is diagonal and
  ``dU_d/dx_d = 1 / f_d'(U_d)`` a factor of one direction: the moments of each pair of
  directions ``(k, l)`` are taken with the points weighed by ``1 / (f_k' f_l')``;
- otherwise (curvilinear lattices, high degrees) the physical gradients of the points of a
  cell are formed and ``G = X^T diag(w) X`` is one dense matrix product.

The energy is that of the undamped lattice: the damping (Eq. (35)) only fades the
displacement of embedded points towards the border.
"""

import numpy as np
from scipy.special import comb

from omffd._messages import plain
from omffd._parallel import parallel
from omffd.lattice.cell_rows import cell_factors, jacobian_rows, lead_products, small_inverse_rows
from omffd.lattice.evaluation import cell_pieces, tensor_functions
from omffd.lattice.moments import contract_moments, curvilinear_moment_grams, product_tables

__all__ = ["damped_shape_functions", "lattice_gradient_grams"]

_CHUNK = 16384
_PIECE = 4096  # points of a cell whose physical gradients are formed together (~6 MB)
_CELL_CHUNK = 64  # cells contracted together (a few MB of Gram blocks at a time)
_MOMENT_MAX_DEGREE = 5
_METHODS = ("auto", "moments", "direct")


def damped_shape_functions(lattice, params, grad=True, physical=True, index=True, damped=True):
    """Damped blending functions nonzero at ``params`` and their gradients (Eqs. (25), (35)).

    Parameters
    ----------
    lattice : Lattice
        The lattice.
    params : (N, dim) ndarray
        Parametric coordinates.
    grad : bool
        Also return gradients.
    physical : bool
        Gradients with respect to physical coordinates, ``db/dx = db/dU (dx/dU)^-1``
        (Eq. (25)); otherwise with respect to ``U``.
    index : bool
        Also return the global indices.
    damped : bool
        Apply the lattice's damping ``omega`` (Eq. (35)), with the product rule.

    Returns
    -------
    idx : (N, m) int ndarray or None
    values : (N, m) ndarray
    grads : (N, m, dim) ndarray or None

    Examples
    --------
    >>> import omffd
    >>> lat = omffd.Lattice.box([0, 0], [2, 1], (4, 4), degree=2)
    >>> idx, values, grads = damped_shape_functions(lat, np.array([[0.3, 0.6]]))
    >>> idx.shape, values.shape, grads.shape
    ((1, 9), (1, 9), (1, 9, 2))
    >>> np.allclose(grads.sum(axis=1), 0.0)  # the gradient of a partition of unity
    True
    """
    idx, vals, grads = tensor_functions(lattice, params, grad, index)
    if lattice.damping is not None and damped:
        omega, domega = lattice.damping(params)
        if grad:
            grads = grads * omega[:, None, None] + vals[:, :, None] * domega[:, None, :]
        vals = vals * omega[:, None]
    if grad and physical:
        if lattice.is_affine:
            grads = grads @ np.linalg.inv(lattice.affine_map[0])
        else:
            jinv = np.linalg.inv(lattice.jacobian(params))
            grads = np.einsum("nmd,ndk->nmk", grads, jinv)
    return idx, vals, grads


def _direct_grams(lattice, params, weights, order, starts, first, kept=None):
    """Yield (group, gram) from the physical gradients at the points (any lattice).

    Per piece of a cell (two threads): the 1-D factors once, the ``dim`` parametric
    gradient products ``db/dU_j`` from them, the Jacobian from those and the cell's control
    points (no second evaluation of the map), its inverse by cofactors, the physical
    gradients ``db/dx_k = sum_j db/dU_j dU_j/dx_k`` scaled by the square roots of the
    weights, and their Gram ``X X^T``, one GEMM of all ``dim^2`` blocks. ``kept``: the 1-D
    values of the sorted points (function-major) if an embedding holds them, else None.
    """
    dim = lattice.dim
    cp = lattice.control_points
    widths = [b.width for b in lattice.bases]
    m = int(np.prod(widths))
    affine = lattice.affine_map
    ainv = None if affine is None else np.linalg.inv(affine[0])
    root = np.sqrt(weights)
    pieces = cell_pieces(starts, _PIECE)
    grams = [None] * len(pieces)

    def piece(j):
        g, sl = pieces[j]
        rows = order[sl]
        n = rows.size
        if kept is None:
            vals, ders = cell_factors(lattice, params[rows], first[g])
        else:  # the values from the embedding, the derivatives only evaluated
            ders = cell_factors(lattice, params[rows], first[g], values=False)[1]
            vals = [v[:, sl] for v in kept]
        # sum factorization, function-major (m, n) arrays: the products of the first
        # dim - 1 directions (values, and one derivative each), then the last direction
        lead_v, lead_d = lead_products(vals, ders)
        if ainv is None:
            f = first[g]
            block = cp[tuple(slice(f[d], f[d] + widths[d]) for d in range(dim))]
            block = block.reshape(lead_v.shape[0], widths[-1] * dim).T
            jinv = small_inverse_rows(jacobian_rows(block, lead_v, lead_d, vals[-1], ders[-1]))
            jinv *= root[rows]
        else:
            jinv = ainv[:, :, None] * root[rows]
        # x[k] = db/dx_k = sum_e db/dU_e dU_e/dx_k, the last direction factored out
        x = np.empty((dim, lead_v.shape[0], widths[-1], n))
        for k in range(dim):
            a = lead_d[0] * jinv[0, k]
            for e in range(1, dim - 1):
                a += lead_d[e] * jinv[e, k]
            np.multiply(a[:, None, :], vals[-1][None], out=x[k])
            x[k] += lead_v[:, None, :] * (ders[-1] * jinv[dim - 1, k])[None]
        x = x.reshape(dim * m, n)
        grams[j] = x @ x.T  # rows (k, a): one GEMM of all blocks (k, l), not dim^2 small ones

    # whole groups at a time (a few MB of Gram blocks), each the sum of its pieces
    group_of = np.array([g for g, _ in pieces], dtype=np.intp)
    bounds = np.flatnonzero(np.r_[True, group_of[1:] != group_of[:-1], True])
    for b0 in range(0, bounds.size - 1, _CELL_CHUNK):
        lo, hi = bounds[b0], bounds[min(b0 + _CELL_CHUNK, bounds.size - 1)]
        parallel(piece, range(lo, hi))
        for a, b in zip(bounds[b0:], bounds[b0 + 1 : b0 + _CELL_CHUNK + 1]):
            gram = grams[a]
            for j in range(a + 1, b):
                gram += grams[j]
            grams[a:b] = [None] * (b - a)
            yield group_of[a], np.ascontiguousarray(
                gram.reshape(dim, m, dim, m).transpose(1, 0, 3, 2))


def _bernstein_values(tau, degree):
    """Bernstein polynomials of ``degree`` at ``tau``, shape (M, degree + 1)."""
    up = np.empty((tau.size, degree + 1))
    down = np.empty((tau.size, degree + 1))
    up[:, 0] = 1.0
    down[:, degree] = 1.0
    rest = 1.0 - tau
    for k in range(1, degree + 1):
        np.multiply(up[:, k - 1], tau, out=up[:, k])
        np.multiply(down[:, degree - k + 1], rest, out=down[:, degree - k])
    up *= down
    up *= comb(degree, np.arange(degree + 1))
    return up


def _moment_grams(lattice, params, weights, order, starts, first):
    """Yield (group, gram) by Bernstein moments of the points (affine or separable, exact)."""
    dim = lattice.dim
    spans = [b.span_tables()[2:] for b in lattice.bases]  # (lo, width) of each span
    par = params[order]  # sorted by cell: each group is a contiguous slice
    wts = weights[order]
    sep = lattice.separable_map
    if sep is not None:  # dU_d/dx_d = 1 / f_d'(U_d) per point, folded into the moments
        ainv, diagonal = None, False
        inv_diag = 1.0 / sep.jacobian_diagonal(par)
        pairs = [(gam, dlt) for gam in range(dim) for dlt in range(gam, dim)]
    else:
        ainv = np.linalg.inv(lattice.affine_map[0])  # dU/dx
        # a box: dU/dx is diagonal up to the round-off of the affine map's fit
        off = ainv - np.diag(np.diag(ainv))
        diagonal = bool(np.abs(off).max() <= 1e-13 * np.abs(ainv).max())
        inv_diag, pairs = None, [None]
    products = product_tables(lattice)  # products[d][e1, e2][span]
    widths = [b.width for b in lattice.bases]
    m = int(np.prod(widths))
    moments = [None] * (starts.size - 1)

    def moment(g):
        sl = slice(starts[g], starts[g + 1])
        mom = [0.0] * len(pairs)
        for c0 in range(sl.start, sl.stop, _CHUNK):
            sub = slice(c0, min(c0 + _CHUNK, sl.stop))
            base = []
            for d, b in enumerate(lattice.bases):
                span = first[g, d]
                tau = (par[sub, d] - spans[d][0][span]) / spans[d][1][span]
                base.append(_bernstein_values(tau, 2 * b.degree))
            base[0] *= wts[sub, None]
            if sep is None:
                mom[0] = mom[0] + _moment_product(base)
                continue
            # the pair (gam, dlt) of a separable map weighs the points by 1 / (f_gam' f_dlt'):
            # the pairs' weights as columns of the last factor, one GEMM for all pairs
            h = inv_diag[sub]
            f = np.stack([h[:, a] * h[:, b] for a, b in pairs], axis=1)  # (len, pairs)
            last = (f[:, :, None] * base[-1][:, None, :]).reshape(f.shape[0], -1)
            both = _moment_product(base[:-1] + [last])  # (X[, Y], pairs * Z)
            both = both.reshape(both.shape[:-1] + (len(pairs), -1))
            for j in range(len(pairs)):
                mom[j] = mom[j] + both[..., j, :]
        moments[g] = mom

    parallel(moment, range(starts.size - 1))  # the per-point work, on two threads
    n_cells = starts.size - 1
    for c0 in range(0, n_cells, _CELL_CHUNK):  # the contraction, a chunk of cells at a time
        cells = np.arange(c0, min(c0 + _CELL_CHUNK, n_cells))
        mom = np.stack([np.stack(moments[g]) for g in cells])
        gpar = np.empty((cells.size, m, dim, m, dim))
        for gam in range(dim):
            for dlt in range(dim):
                s = [products[d][d == gam, d == dlt][first[cells, d]] for d in range(dim)]
                j = 0 if sep is None else pairs.index((min(gam, dlt), max(gam, dlt)))
                blk = contract_moments(mom[:, j][:, None, None], [t[:, None] for t in s])
                gpar[:, :, gam, :, dlt] = blk[:, 0]
        if diagonal:
            scale = np.diag(ainv)
            gpar *= scale[None, None, :, None, None] * scale[None, None, None, None, :]
        elif sep is None:  # G[a, d, b, e] = sum_kl G_U[a, k, b, l] ainv[k, d] ainv[l, e]
            gpar = np.tensordot(gpar @ ainv, ainv, axes=([2], [0])).transpose(0, 1, 4, 2, 3)
        for i, g in enumerate(cells):
            yield g, gpar[i]


def _moment_product(pw):
    """``sum_i pw[0][i, x] pw[1][i, y] (pw[2][i, z])``, shape (X, Y[, Z])."""
    if len(pw) == 2:
        return pw[0].T @ pw[1]
    left = (pw[0][:, :, None] * pw[1][:, None, :]).reshape(pw[0].shape[0], -1)
    return (left.T @ pw[2]).reshape(pw[0].shape[1], pw[1].shape[1], pw[2].shape[1])


def _moments_apply(lattice):
    return all(b.degree <= _MOMENT_MAX_DEGREE for b in lattice.bases)


def _box_moments(lattice):
    return lattice.is_affine or lattice.separable_map is not None


def lattice_gradient_grams(lattice, params, weights, method="auto"):
    """Yield the Gram blocks of a lattice's physical blending gradients, one per cell.

    Parameters
    ----------
    lattice : Lattice
        The lattice.
    params : (M, dim) ndarray
        Parametric integration points in [0, 1].
    weights : (M,) ndarray
        Non-negative weights ``V_i E_i``.
    method : {"auto", "moments", "direct"}
        ``"moments"`` (degree <= 5 only) or ``"direct"``; both are exact. ``"auto"`` takes
        the moments on affine and separable (rectilinear) lattices, where they are faster,
        and the direct Gram on curvilinear ones, where the moments (one channel per pair
        of entries of ``dU/dx``, :mod:`omffd.lattice.moments`) were measured slower.

    Yields
    ------
    columns : (m,) int ndarray
        The cell's control points.
    gram : (m, dim, m, dim) ndarray
        ``sum_i w_i d b_a / d x_k  d b_b / d x_l`` over the cell's points.

    Examples
    --------
    >>> import omffd
    >>> from omffd.lattice.quadrature import lattice_quadrature
    >>> lat = omffd.Lattice.box([0, 0], [1, 1], (4, 4), degree=2)
    >>> params, weights = lattice_quadrature(lat)
    >>> blocks = list(lattice_gradient_grams(lat, params, weights))
    >>> len(blocks), blocks[0][0].shape, blocks[0][1].shape  # 2 x 2 cells of 9 control points
    (4, (9,), (9, 2, 9, 2))
    """
    if not isinstance(method, str) or method not in _METHODS:
        raise ValueError(f"method must be 'auto', 'moments' or 'direct', got {plain(method)}")
    if method == "moments" and not _moments_apply(lattice):
        raise ValueError("method 'moments' needs a lattice of degree <= 5, got degrees "
                         f"{tuple(b.degree for b in lattice.bases)}")
    order, starts, first, kept = lattice.cell_groups(params, values=True)
    # a curvilinear lattice's moments (45 channels in 3-D) are exact but not faster than
    # the direct Gram here (its GEMM has 2.4 times fewer multiply-adds but a shape that
    # runs at 60 % of the direct one's speed, and the contraction costs more)
    use_moments = method == "moments" or (method == "auto" and _moments_apply(lattice)
                                          and _box_moments(lattice))
    if use_moments and _box_moments(lattice):
        grams = _moment_grams(lattice, params, weights, order, starts, first)
    elif use_moments:
        grams = curvilinear_moment_grams(lattice, params, weights, order, starts, first, kept)
    else:
        grams = _direct_grams(lattice, params, weights, order, starts, first, kept)
    cols = lattice.cell_columns(first) if first.shape[0] else np.zeros((0, 1), dtype=np.intp)
    for g, gram in grams:
        yield cols[g], gram
