"""Weighted Bernstein moments of points in knot-span cells, and their contraction to Grams.

Inside a knot-span cell every blending function and each of its parametric derivatives is a
polynomial of the cell's local coordinates ``tau``; the product of two of them is, in each
direction, a polynomial of degree ``2 p`` with non-negative Bernstein coefficients (the
product tables). A weighted sum over the points of such products is therefore the
contraction of those coefficients with the points' weighted Bernstein *moments*
``sum_i w_i B_x(tau_0) B_y(tau_1) B_z(tau_2)`` (degree ``2 p``): exact, and one row of
moments a point however many functions the cell holds.

On a curvilinear lattice the Gram of the physical gradients (Eq. (39) with
``d b / d x = d b / d U (dx/dU)^-1``, Eq. (25)) is

``G[a, k, b, l] = sum_{g, d} sum_i w_i J_i[g, k] J_i[d, l] db_a/dU_g db_b/dU_d``

with ``J = dU/dx``: the moments of the points with the *channel* weights
``w J[g, k] J[d, l]``, one channel per unordered pair ``((g, k), (d, l))`` (45 in 3-D),
contracted with the product tables of the derivative directions ``(g, d)``.
"""

import numpy as np
from scipy.special import comb

from omffd._parallel import parallel
from omffd.lattice.cell_rows import (
    cell_factors,
    jacobian_rows,
    lead_products,
    outer_rows,
    small_inverse_rows,
)
from omffd.lattice.evaluation import cell_pieces

__all__ = ["bernstein_rows", "contract_moments", "curvilinear_moment_grams",
           "product_tables"]

_PIECE = 1024  # points of a cell whose moments are formed together (a few MB)
_CELL_CHUNK = 64  # cells contracted together


def _to_bernstein(coef):
    """Bernstein coefficients (degree ``p``) of polynomials given by power coefficients.

    ``b_j = sum_{k <= j} C(j, k) / C(p, k) c_k`` for each row of ``coef`` (w, p + 1).
    """
    p = coef.shape[1] - 1
    j = np.arange(p + 1)[:, None]
    k = np.arange(p + 1)[None, :]
    conv = np.where(k <= j, comb(j, k) / comb(p, k), 0.0)
    return coef @ conv.T


def _product_table(b1, b2):
    """``S[a, b, m]``: Bernstein coefficients (degree 2p) of the products of two rows sets.

    Uses ``B_i^p B_j^p = C(p, i) C(p, j) / C(2p, i + j) B_{i+j}^{2p}``: products of
    non-negative coefficient sets stay non-negative, so the contraction with the Bernstein
    moments has no cancellation.
    """
    p = b1.shape[1] - 1
    out = np.zeros((b1.shape[0], b2.shape[0], 2 * p + 1))
    for i in range(p + 1):
        a = comb(p, i) * comb(p, np.arange(p + 1)) / comb(2 * p, i + np.arange(p + 1))
        out[:, :, i : i + p + 1] += b1[:, i, None, None] * (b2 * a)[None, :, :]
    return out


def product_tables(lattice):
    """Bernstein product tables of each direction of a lattice, per knot span.

    Parameters
    ----------
    lattice : Lattice
        The lattice.

    Returns
    -------
    list of dict
        One per direction ``d``: ``tables[d][e1, e2]`` is a ``(spans, w, w, 2 p + 1)`` array,
        the Bernstein coefficients (degree ``2 p`` in the span's ``tau``) of the product of
        function ``a`` (differentiated if ``e1``) and function ``b`` (if ``e2``) of the span,
        ``w = p + 1`` the functions nonzero on it; derivatives are ``d / du``.

    Examples
    --------
    >>> import omffd
    >>> lat = omffd.Lattice.box([0, 0], [1, 1], (5, 4), degree=2)
    >>> t = product_tables(lat)
    >>> t[0][False, False].shape  # 3 spans of 3 functions, degree 4
    (3, 3, 3, 5)
    >>> np.allclose(t[0][False, False].sum(axis=(1, 2)), 1.0)  # (sum_a b_a)^2 = 1
    True
    """
    out = []
    for b in lattice.bases:
        vals, ders, _, _ = b.span_tables()
        ders = np.concatenate([ders, np.zeros(ders.shape[:2] + (1,))], axis=2)
        vals = [_to_bernstein(v) for v in vals]
        ders = [_to_bernstein(d) for d in ders]
        out.append({(e1, e2): np.stack([_product_table(d if e1 else v, d if e2 else v)
                                        for v, d in zip(vals, ders)])
                    for e1 in (False, True) for e2 in (False, True)})
    return out


def bernstein_rows(tau, degree):
    """Bernstein polynomials of ``degree`` at ``tau``, function-major ``(degree + 1, N)``.

    Parameters
    ----------
    tau : (N,) ndarray
        Local coordinates in [0, 1].
    degree : int
        The degree.

    Returns
    -------
    (degree + 1, N) ndarray

    Examples
    --------
    >>> bernstein_rows(np.array([0.0, 0.5]), 2)
    array([[1.  , 0.25],
           [0.  , 0.5 ],
           [0.  , 0.25]])
    """
    up = np.empty((degree + 1, tau.size))
    down = np.empty((degree + 1, tau.size))
    up[0] = 1.0
    down[degree] = 1.0
    rest = 1.0 - tau
    for k in range(1, degree + 1):
        np.multiply(up[k - 1], tau, out=up[k])
        np.multiply(down[degree - k + 1], rest, out=down[degree - k])
    up *= down
    up *= comb(degree, np.arange(degree + 1))[:, None]
    return up


def contract_moments(mom, tables):
    """Batched ``blk[g, k, a.., p..] = sum_c sum mom[g, c, k, x..] S_0[g, c, a, p, x] ...``.

    Parameters
    ----------
    mom : (G, C, B, X, Y[, Z]) ndarray
        Bernstein moments of ``G`` cells: ``B`` blocks, each the sum of ``C`` channels
        (2-D or 3-D).
    tables : sequence of (G, C, P_d, P_d, X_d) ndarray
        The product tables of each direction per cell and channel (see
        :func:`product_tables`), the same for every block.

    Returns
    -------
    (G, B, m, m) ndarray
        ``m = prod P_d``, the rows ordered ``(a, b[, c])`` and the columns ``(p, q[, r])``
        (C order over the lattice), by batched matrix products over the cells and channels;
        the sum over channels is the last product's.

    Examples
    --------
    >>> s = [np.ones((1, 1, 2, 2, 3)), np.ones((1, 1, 2, 2, 3))]
    >>> contract_moments(np.ones((1, 1, 1, 3, 3)), s)[0, 0]  # every entry sums 9 ones
    array([[9., 9., 9., 9.],
           [9., 9., 9., 9.],
           [9., 9., 9., 9.],
           [9., 9., 9., 9.]])
    """
    g, c, nb = mom.shape[:3]
    pw = [s.shape[2] for s in tables]
    x = mom.shape[3]

    def half(s):  # (g, c, P, P, X_d) -> (g, c, X_d, P P): the right factor of a product
        return s.reshape(g, c, s.shape[2] ** 2, s.shape[-1]).transpose(0, 1, 3, 2)

    if mom.ndim == 5:  # 2-D: y, then x with the channels summed in the product
        y = mom.shape[4]
        t = np.matmul(mom.reshape(g, c, nb * x, y), half(tables[1]))  # (g, c, B x, b q)
        t = t.reshape(g, c, nb, x, pw[1] ** 2).transpose(0, 2, 1, 3, 4)
        s0 = tables[0].reshape(g, 1, c, pw[0] ** 2, x).transpose(0, 1, 3, 2, 4)
        t = np.matmul(s0.reshape(g, 1, pw[0] ** 2, c * x),
                      t.reshape(g, nb, c * x, pw[1] ** 2))  # (g, B, a p, b q)
        t = t.reshape(g, nb, pw[0], pw[0], pw[1], pw[1]).transpose(0, 1, 2, 4, 3, 5)
        return t.reshape(g, nb, pw[0] * pw[1], pw[0] * pw[1])
    y, z = mom.shape[4:]
    t = np.matmul(mom.reshape(g, c, nb * x * y, z), half(tables[2]))  # (g, c, B x y, c r)
    t = t.reshape(g, c, nb * x, y, pw[2] ** 2).transpose(0, 1, 2, 4, 3)
    t = np.matmul(t.reshape(g, c, nb * x * pw[2] ** 2, y), half(tables[1]))
    # (g, c, B, x, c r b q) -> (g, B, c, x, c r b q): whole rows moved, then the first
    # direction with the channels summed in the product, its pairs (a p) as rows
    t = t.reshape(g, c, nb, x, (pw[2] * pw[1]) ** 2).transpose(0, 2, 1, 3, 4)
    s0 = tables[0].reshape(g, 1, c, pw[0] ** 2, x).transpose(0, 1, 3, 2, 4)
    t = np.matmul(s0.reshape(g, 1, pw[0] ** 2, c * x),
                  t.reshape(g, nb, c * x, (pw[2] * pw[1]) ** 2))  # (g, B, a p, c r b q)
    t = t.reshape(g, nb, pw[0], pw[0], pw[2], pw[2], pw[1], pw[1])
    m = pw[0] * pw[1] * pw[2]
    return t.transpose(0, 1, 2, 6, 4, 3, 7, 5).reshape(g, nb, m, m)


def _channels(dim):
    """Index the moments of the Gram's blocks ``(k, l)``, ``k <= l``, by ``(g, d)``.

    The channels are the unordered pairs ``(i, j)``, ``i <= j``, of the ``dim^2`` entries
    ``i = (g, k)`` of dU/dx; returns them, the blocks and ``index[block, (g, d)]``, the
    channel of ``((g, k), (d, l))`` in each block ``(k, l)``.
    """
    pairs = [(i, j) for i in range(dim * dim) for j in range(i, dim * dim)]
    where = {p: n for n, p in enumerate(pairs)}
    blocks = [(k, q) for k in range(dim) for q in range(k, dim)]
    index = np.array([[where[min(g * dim + k, d * dim + q), max(g * dim + k, d * dim + q)]
                       for g in range(dim) for d in range(dim)] for k, q in blocks])
    return pairs, blocks, index


def curvilinear_moment_grams(lattice, params, weights, order, starts, first, kept=None):
    """Yield ``(group, gram)`` of the physical blending gradients by channel moments (exact).

    Per piece of a cell (two threads): the 1-D factors, the map's Jacobian from them and the
    cell's control points, its inverse ``J = dU/dx`` by cofactors, the channel weights
    ``w J[g, k] J[d, l]`` and the points' Bernstein moments of degree ``2 p`` in every
    channel, one GEMM ``(moments of the leading directions) x (channels x last direction)``.
    Per chunk of cells: the batched contraction with the product tables (Eq. (39)).

    Parameters
    ----------
    lattice : Lattice
        Any lattice (2-D or 3-D).
    params : (M, dim) ndarray
        Parametric integration points in [0, 1].
    weights : (M,) ndarray
        Non-negative weights.
    order, starts, first : ndarray
        The points' grouping by knot-span cell (:meth:`omffd.Lattice.cell_groups`).
    kept : list of (p_d + 1, M) ndarray, optional
        The undamped 1-D values of the sorted points, if an embedding holds them.

    Yields
    ------
    group : int
        The cell's index in ``first``.
    gram : (m, dim, m, dim) ndarray
        ``sum_i w_i d b_a / d x_k  d b_b / d x_l`` over the cell's points.

    Examples
    --------
    >>> import omffd
    >>> from omffd.lattice.grams import lattice_gradient_grams
    >>> cp = omffd.Lattice.box([0, 0], [1, 1], (4, 4), degree=2).control_points.copy()
    >>> cp[..., 1] += 0.1 * np.sin(3 * cp[..., 0])  # curvilinear
    >>> lat = omffd.Lattice(cp, degree=2)
    >>> par, w = np.random.default_rng(0).random((50, 2)), np.ones(50)
    >>> grams = dict(curvilinear_moment_grams(lat, par, w, *lat.cell_groups(par)))
    >>> direct = list(lattice_gradient_grams(lat, par, w, method="direct"))
    >>> bool(np.allclose(grams[0], direct[0][1], rtol=0, atol=1e-13))
    True
    """
    dim = lattice.dim
    cp = lattice.control_points
    widths = [b.width for b in lattice.bases]
    degrees = [2 * (w - 1) for w in widths]
    spans = [b.span_tables()[2:] for b in lattice.bases]
    pairs, blocks, index = _channels(dim)
    iu = np.array([i for i, _ in pairs])
    ju = np.array([j for _, j in pairs])
    root = np.sqrt(weights)
    pieces = cell_pieces(starts, _PIECE)
    moments = [None] * len(pieces)

    def piece(j):
        g, sl = pieces[j]
        rows = order[sl]
        par = params[rows]
        if kept is None:
            vals, ders = cell_factors(lattice, par, first[g])
        else:  # the values from the embedding, the derivatives only evaluated
            ders = cell_factors(lattice, par, first[g], values=False)[1]
            vals = [v[:, sl] for v in kept]
        f = first[g]
        block = cp[tuple(slice(f[d], f[d] + widths[d]) for d in range(dim))]
        lead_v, lead_d = lead_products(vals, ders)
        block = block.reshape(lead_v.shape[0], widths[-1] * dim).T
        jinv = small_inverse_rows(jacobian_rows(block, lead_v, lead_d, vals[-1], ders[-1]))
        jinv *= root[rows]
        v = jinv.reshape(dim * dim, rows.size)
        chan = v[iu] * v[ju]  # (channels, n)
        bern = [bernstein_rows((par[:, d] - spans[d][0][f[d]]) / spans[d][1][f[d]], degrees[d])
                for d in range(dim)]
        last = (chan[:, None, :] * bern[-1][None]).reshape(-1, rows.size)
        moments[j] = outer_rows(bern[:-1]) @ last.T  # (leading moments, channels x last)

    yield from _contracted(lattice, pieces, moments, piece, first, len(pairs), blocks, index)


def _contracted(lattice, pieces, moments, piece, first, n_channels, blocks, index):
    """Run ``piece`` over the pieces a chunk of cells at a time; yield the cells' Grams."""
    dim = lattice.dim
    tables = product_tables(lattice)
    pattern = [[(d == g, d == e) for g in range(dim) for e in range(dim)] for d in range(dim)]
    shape = tuple(2 * b.width - 1 for b in lattice.bases)
    m = int(np.prod([b.width for b in lattice.bases]))
    group_of = np.array([g for g, _ in pieces], dtype=np.intp)
    bounds = np.flatnonzero(np.r_[True, group_of[1:] != group_of[:-1], True])
    for b0 in range(0, bounds.size - 1, _CELL_CHUNK):
        cuts = bounds[b0 : b0 + _CELL_CHUNK + 1]
        parallel(piece, range(cuts[0], cuts[-1]))
        mom = np.stack([sum(moments[a + 1 : b], moments[a]) for a, b in zip(cuts, cuts[1:])])
        moments[cuts[0] : cuts[-1]] = [None] * (cuts[-1] - cuts[0])
        cells = group_of[cuts[:-1]]
        mom = mom.reshape((cells.size,) + shape[:-1] + (n_channels, shape[-1]))
        mom = np.moveaxis(mom, -2, 1)[:, index.T]  # (cells, (g, d), blocks, X, Y[, Z])
        s = [np.stack([tables[d][p][first[cells, d]] for p in pattern[d]], axis=1)
             for d in range(dim)]
        blk = contract_moments(mom, s)
        gram = np.empty((cells.size, m, dim, m, dim))
        for n, (k, q) in enumerate(blocks):
            gram[:, :, k, :, q] = blk[:, n]
            if k != q:
                gram[:, :, q, :, k] = blk[:, n].transpose(0, 2, 1)
        yield from zip(cells, gram)
