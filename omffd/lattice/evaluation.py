"""Evaluation of tensor-product lattice functions and of the lattice map (Eqs. (1)-(4))."""

import numpy as np

__all__ = ["map_and_jacobian", "outer", "tensor_functions"]


def outer(arrs, out=None):
    """Row-wise outer product of (N, w_d) arrays, flattened in C order to (N, prod w_d).

    Parameters
    ----------
    arrs : sequence of (N, w_d) ndarray
        The 1-D factors, at least two, one per direction.
    out : (N, prod w_d) ndarray, optional
        Where to write the product (a C-contiguous float array); a new one if omitted.

    Returns
    -------
    (N, prod w_d) ndarray
        ``out[i, C-index(a, b, ...)] = arrs[0][i, a] * arrs[1][i, b] * ...``; ``out`` itself
        when given.
    """
    acc = arrs[0]
    for a in arrs[1:-1]:
        acc = (acc[:, :, None] * a[:, None, :]).reshape(acc.shape[0], -1)
    last = arrs[-1]
    if out is None:
        out = np.empty((acc.shape[0], acc.shape[1] * last.shape[1]))
    np.multiply(acc[:, :, None], last[:, None, :],
                out=out.reshape(acc.shape[0], acc.shape[1], last.shape[1]))
    return out


def tensor_functions(lattice, params, grad, index=True):
    """Nonzero tensor-product functions of ``lattice`` at ``params`` (undamped).

    Parameters
    ----------
    lattice : Lattice
    params : (N, dim) ndarray
    grad : bool
        Also return the parametric gradients.
    index : bool
        Also return the global control point indices.

    Returns
    -------
    idx : (N, m) int ndarray or None
    values : (N, m) ndarray
    grads : (N, m, dim) ndarray or None
    """
    npt = params.shape[0]
    first, vals, ders = [], [], []
    for d, b in enumerate(lattice.bases):
        f, v, dv = b.evaluate(params[:, d])
        first.append(f)
        vals.append(v)
        ders.append(dv)
    idx = None
    if index:
        first = np.stack(first, axis=1)
        grids = np.meshgrid(*[np.arange(b.width) for b in lattice.bases], indexing="ij")
        offsets = np.stack([g.ravel() for g in grids], axis=1)  # C order over the cell
        idx = np.ravel_multi_index(
            tuple((first[:, None, :] + offsets[None, :, :]).transpose(2, 0, 1)),
            lattice.shape,
        )
    values = outer(vals)
    if not grad:
        return idx, values, None
    dim = lattice.dim
    grads = np.empty((npt, values.shape[1], dim))
    for d in range(dim):
        grads[:, :, d] = outer([ders[k] if k == d else vals[k] for k in range(dim)])
    return idx, values, grads


def map_and_jacobian(lattice, params, jacobian=True):
    """Evaluate ``x(U)`` and ``dx/dU`` together, by sum factorization per cell.

    Inside a knot-span cell the control points are shared, so the tensor-product sum is
    contracted one direction at a time (a small matrix product per cell) instead of gathering
    all ``m`` control points of every point.

    Parameters
    ----------
    lattice : Lattice
    params : (N, dim) ndarray
        Parametric coordinates (values outside [0, 1] use the end spans' polynomials).
    jacobian : bool
        Also return ``dx/dU``.

    Returns
    -------
    x : (N, dim) ndarray
    jac : (N, dim, dim) ndarray or None
    """
    npt, dim = params.shape
    x = np.empty((npt, dim))
    jac = np.empty((npt, dim, dim)) if jacobian else None
    order, starts, first = lattice.cell_groups(params)
    cp = lattice.control_points
    widths = [b.width for b in lattice.bases]
    for g in range(starts.size - 1):
        rows = order[starts[g] : starts[g + 1]]
        ev = [b.evaluate(params[rows, d]) for d, b in enumerate(lattice.bases)]
        v = [e[1] for e in ev]
        dv = [e[2] for e in ev]
        f = first[g]
        block = cp[tuple(slice(f[d], f[d] + widths[d]) for d in range(dim))]
        last = np.moveaxis(block, dim - 1, 0).reshape(widths[-1], -1)
        lead = (rows.size,) + tuple(widths[:-1]) + (dim,)
        a_val = (v[-1] @ last).reshape(lead)
        a_der = (dv[-1] @ last).reshape(lead) if jacobian else None
        if dim == 2:
            x[rows] = np.einsum("ia,iak->ik", v[0], a_val)
            if jacobian:
                jac[rows, :, 0] = np.einsum("ia,iak->ik", dv[0], a_val)
                jac[rows, :, 1] = np.einsum("ia,iak->ik", v[0], a_der)
            continue
        b_vv = np.einsum("ib,iabk->iak", v[1], a_val)
        x[rows] = np.einsum("ia,iak->ik", v[0], b_vv)
        if jacobian:
            jac[rows, :, 0] = np.einsum("ia,iak->ik", dv[0], b_vv)
            jac[rows, :, 1] = np.einsum("ia,iak->ik", v[0],
                                        np.einsum("ib,iabk->iak", dv[1], a_val))
            jac[rows, :, 2] = np.einsum("ia,iak->ik", v[0],
                                        np.einsum("ib,iabk->iak", v[1], a_der))
    return x, jac
