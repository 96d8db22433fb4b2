"""Function-major evaluation inside one knot-span cell: ``(functions, points)`` arrays.

The points of a cell share their nonzero functions; with the points along the rows (long
contiguous loops) the tensor products, the sum-factorized map and its Jacobian, and the
entry-major cofactor inverses run several times faster than in the point-major layout.
"""

import numpy as np

__all__ = ["cell_factors", "cell_map", "jacobian_rows", "lead_products", "outer_rows",
           "small_inverse_rows"]


def small_inverse_rows(jac):
    """Inverses of many 2x2 or 3x3 matrices stored entry-major, by cofactors.

    Parameters
    ----------
    jac : (d, d, N) ndarray
        ``jac[:, :, i]`` is the ``i``-th matrix; ``d`` = 2 or 3.

    Returns
    -------
    (d, d, N) ndarray
        The inverses (inf or NaN where a determinant is 0).

    Examples
    --------
    >>> a = np.array([[2.0, 0.0], [1.0, 4.0]])[:, :, None]
    >>> small_inverse_rows(a)[:, :, 0] @ a[:, :, 0]
    array([[1., 0.],
           [0., 1.]])
    """
    if jac.shape[0] == 2:
        det = jac[0, 0] * jac[1, 1] - jac[0, 1] * jac[1, 0]
        inv = np.stack([np.stack([jac[1, 1], -jac[0, 1]]), np.stack([-jac[1, 0], jac[0, 0]])])
    else:
        inv = np.empty_like(jac)  # the transposed cofactors, then divided by the determinant
        for i in range(3):
            i1, i2 = (i + 1) % 3, (i + 2) % 3
            for j in range(3):
                j1, j2 = (j + 1) % 3, (j + 2) % 3
                inv[j, i] = jac[i1, j1] * jac[i2, j2] - jac[i1, j2] * jac[i2, j1]
        det = jac[0, 0] * inv[0, 0] + jac[0, 1] * inv[1, 0] + jac[0, 2] * inv[2, 0]
    with np.errstate(all="ignore"):
        inv /= det
    return inv


def cell_factors(lattice, params, first, deriv=True, values=True):
    """1-D basis values (and derivatives) of points of one cell, function-major.

    The layout of :func:`cell_functions` transposed, ``(p_d + 1, N)`` C-contiguous, so that
    products over points run along rows (long loops, no strided broadcasts).

    Parameters
    ----------
    lattice : Lattice
    params : (N, dim) ndarray
        Parametric coordinates of points in the cell.
    first : (dim,) int array_like
        The cell's first nonzero function per direction.
    deriv : bool
        Also return the derivatives.
    values : bool
        Also return the values (else ``values`` is None).

    Returns
    -------
    values, derivs : list of (p_d + 1, N) ndarray
        One per direction (None without ``values``, ``deriv``).

    Examples
    --------
    >>> import omffd
    >>> lat = omffd.Lattice.box([0, 0], [1, 1], (4, 4), degree=2)
    >>> values, derivs = cell_factors(lat, np.array([[0.3, 0.6], [0.4, 0.5]]), [0, 1])
    >>> [v.shape for v in values], np.allclose(values[0].sum(axis=0), 1.0)
    ([(3, 2), (3, 2)], True)
    """
    vals, ders = [], []
    for d, b in enumerate(lattice.bases):
        u = params[:, d]
        if b.kind != "bspline" or np.any(u == 1.0):  # the end: exact zeros, by the basis
            ev = b.evaluate(u, deriv=deriv, first=np.full(u.size, first[d]))
            vals.append(np.ascontiguousarray(ev[1].T))
            ders.append(np.ascontiguousarray(ev[2].T) if deriv else None)
            continue
        coef, dcoef, lo, width = b.span_tables()
        j = int(first[d])
        tau = (u - lo[j]) / width[j]
        if values:
            c = coef[j][:, :, None]  # (functions, powers, 1)
            v = c[:, -1] * tau + c[:, -2]
            for k in range(coef.shape[2] - 3, -1, -1):
                v *= tau
                v += c[:, k]
            vals.append(v)
        if deriv:
            dc = dcoef[j][:, :, None]
            dv = np.repeat(dc[:, -1], u.size, axis=1)
            for k in range(dcoef.shape[2] - 2, -1, -1):
                dv *= tau
                dv += dc[:, k]
            ders.append(dv)
    return (vals if values else None), (ders if deriv else None)


def outer_rows(arrs):
    """Outer product of function-major (w_d, N) factors, flattened in C order: (prod w_d, N).

    Parameters
    ----------
    arrs : sequence of (w_d, N) ndarray
        One or more factors.

    Returns
    -------
    (prod w_d, N) ndarray
        ``out[C-index(a, b, ...), i] = arrs[0][a, i] * arrs[1][b, i] * ...``.

    Examples
    --------
    >>> outer_rows([np.array([[1.0], [2.0]]), np.array([[3.0], [4.0]])]).ravel()
    array([3., 4., 6., 8.])
    """
    acc = arrs[0]
    for a in arrs[1:]:
        acc = (acc[:, None, :] * a[None, :, :]).reshape(-1, a.shape[1])
    return acc


def cell_map(lattice, block, params, first, jacobian=True):
    """Map (and Jacobian) of points of one knot-span cell by sum factorization.

    Parameters
    ----------
    lattice : Lattice
    block : (p_last + 1) dim x m_lead ndarray
        The cell's control points, ``cp[cell].reshape(m_lead, -1).T`` (``m_lead`` the
        functions of the first dim - 1 directions).
    params : (N, dim) ndarray
        Parametric coordinates of points in the cell (or its polynomial's extension).
    first : (dim,) int array_like
        The cell's first nonzero function per direction.
    jacobian : bool
        Also return the Jacobian.

    Returns
    -------
    x : (dim, N) ndarray
        The points, component-major.
    jac : (dim, dim, N) ndarray or None
        ``jac[i, j] = dx_i / dU_j``.

    Examples
    --------
    >>> import omffd
    >>> lat = omffd.Lattice.box([0, 0], [2, 1], (4, 4), degree=2)
    >>> block = lat.control_points[1:4, 0:3].reshape(3, -1).T
    >>> x, jac = cell_map(lat, block, np.array([[0.6, 0.2]]), [1, 0])
    >>> np.allclose(x[:, 0], [1.2, 0.2]), np.allclose(jac[:, :, 0], np.diag([2.0, 1.0]))
    (True, True)
    """
    n, dim = params.shape
    vals, ders = cell_factors(lattice, params, first, jacobian)
    t = (block @ outer_rows(vals[:-1])).reshape(-1, dim, n)
    x = np.einsum("cn,ckn->kn", vals[-1], t)
    if not jacobian:
        return x, None
    lead_v, lead_d = lead_products(vals, ders)
    return x, jacobian_rows(block, lead_v, lead_d, vals[-1], ders[-1], t)


def lead_products(vals, ders):
    """Products of the first ``dim - 1`` directions' factors: values, and one derivative each.

    Parameters
    ----------
    vals, ders : list of (p_d + 1, N) ndarray
        The 1-D values and derivatives, function-major (as from :func:`cell_factors`).

    Returns
    -------
    lead_v : (m_lead, N) ndarray
        ``outer_rows(vals[:-1])``.
    lead_d : list of (m_lead, N) ndarray
        ``lead_d[e]``: the same product with direction ``e`` differentiated.

    Examples
    --------
    >>> v, d = [np.array([[1.0], [2.0]])] * 2, [np.array([[3.0], [4.0]])] * 2
    >>> lead_v, lead_d = lead_products(v, d)
    >>> lead_v.ravel(), lead_d[0].ravel()
    (array([1., 2.]), array([3., 4.]))
    """
    dim = len(vals)
    lead_v = outer_rows(vals[:-1])
    lead_d = [outer_rows([ders[k] if k == e else vals[k] for k in range(dim - 1)])
              for e in range(dim - 1)]
    return lead_v, lead_d


def jacobian_rows(block, lead_v, lead_d, last_v, last_d, t=None):
    """Jacobian ``dx/dU`` of points of one cell by sum factorization, entry-major.

    Parameters
    ----------
    block : (p_last + 1) dim x m_lead ndarray
        The cell's control points, as for :func:`cell_map`.
    lead_v, lead_d : ndarray, list of ndarray
        As from :func:`lead_products`.
    last_v, last_d : (p_last + 1, N) ndarray
        The last direction's values and derivatives.
    t : (p_last + 1, dim, N) ndarray, optional
        ``(block @ lead_v)`` reshaped, if already formed.

    Returns
    -------
    (dim, dim, N) ndarray
        ``jac[i, j] = dx_i / dU_j``.

    Examples
    --------
    >>> import omffd
    >>> lat = omffd.Lattice.box([0, 0], [2, 1], (4, 4), degree=2)
    >>> block = lat.control_points[1:4, 0:3].reshape(3, -1).T
    >>> vals, ders = cell_factors(lat, np.array([[0.6, 0.2]]), [1, 0])
    >>> jac = jacobian_rows(block, *lead_products(vals, ders), vals[-1], ders[-1])
    >>> np.allclose(jac[:, :, 0], np.diag([2.0, 1.0]))
    True
    """
    n = last_v.shape[1]
    dim = len(lead_d) + 1
    if t is None:
        t = (block @ lead_v).reshape(-1, dim, n)
    jac = np.empty((dim, dim, n))
    jac[:, dim - 1] = np.einsum("cn,ckn->kn", last_d, t)
    for e in range(dim - 1):
        jac[:, e] = np.einsum("cn,ckn->kn", last_v, (block @ lead_d[e]).reshape(-1, dim, n))
    return jac
