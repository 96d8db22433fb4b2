"""Linear-elastic stiffness of a deformation space (Eqs. (19)-(28), (39)).

For the displacement field ``dx(x) = sum_a b_a(x) dP_a`` the isotropic strain energy
``w = 1/2 int [lambda tr(eps)^2 + 2 mu eps:eps] dQ`` (Eq. (19)) is the quadratic form
``w = dP^T K dP`` (Eq. (28)). With ``g_ak = d b_a / d x_k`` (the matrix ``R`` of Eq. (26)) and
the weighted gradient Gram ``G[a,k,b,l] = sum_i w_i g_ak g_bl`` over the integration points,

``K[a alpha, b beta] = 1/2 (lambda G[a alpha b beta]
+ mu (delta_{alpha beta} sum_k G[a k b k] + G[a beta b alpha]))``,

which is ``1/2 sum_i S_i^T D S_i w_i`` of Eq. (39) without forming ``S`` or ``D``.

The blocks of ``G`` come from the space (:meth:`omffd.space.Space.gradient_grams`: per
knot-span cell for a lattice, by Bernstein moments on a box; all centres at once for
RBF), so this module has no lattice or RBF branches.
"""

import numbers

import numpy as np
import scipy.sparse as sp

from omffd._messages import plain
from omffd.space import Space

__all__ = ["assemble_stiffness", "check_poisson", "lame_constants"]

_DENSE_LIMIT = 15000


def lame_constants(young=1.0, poisson=0.25):
    """Return Lamé's constants ``(lambda, mu)`` of Eq. (20).

    Parameters
    ----------
    young : float
        Modulus of elasticity ``E`` > 0 (a scale of the energy).
    poisson : float
        Poisson ratio in (-1, 0.5).

    Returns
    -------
    lam, mu : float
        ``lambda = nu E / ((1 + nu)(1 - 2 nu))`` and ``mu = E / (2 (1 + nu))``.

    Examples
    --------
    >>> lam, mu = lame_constants(1.0, 0.25)
    >>> round(lam, 12), round(mu, 12)
    (0.4, 0.4)
    """
    poisson = check_poisson(poisson)
    if isinstance(young, (bool, np.bool_)) or not isinstance(young, numbers.Real):
        raise TypeError(f"young must be a positive real number, got {plain(young)}")
    if not young > 0:
        raise ValueError(f"young must be positive, got {plain(young)}")
    lam = poisson * young / ((1.0 + poisson) * (1.0 - 2.0 * poisson))
    mu = young / (2.0 * (1.0 + poisson))
    return lam, mu


def _stiffness_from_gram(gram, lam, mu):
    """Cell stiffness from the gradient Gram ``gram[a, k, b, l]``, shape (m*dim, m*dim)."""
    m, dim = gram.shape[0], gram.shape[1]
    trace = np.einsum("akbk->ab", gram)
    k = lam * gram + mu * gram.transpose(0, 3, 2, 1)
    k += mu * trace[:, None, :, None] * np.eye(dim)[None, :, None, :]
    return 0.5 * k.reshape(m * dim, m * dim)


def check_poisson(poisson):
    """Return the Poisson ratio as a float, or raise naming the argument.

    Parameters
    ----------
    poisson : float
        Poisson ratio, a real number in (-1, 0.5).

    Returns
    -------
    float

    Examples
    --------
    >>> check_poisson(0.3)
    0.3
    >>> check_poisson(0.5)
    Traceback (most recent call last):
        ...
    ValueError: poisson must be in (-1, 0.5), got 0.5
    """
    if isinstance(poisson, (bool, np.bool_)) or not isinstance(poisson, numbers.Real):
        raise TypeError(f"poisson must be a real number in (-1, 0.5), got {plain(poisson)}")
    if not (-1.0 < poisson < 0.5):
        raise ValueError(f"poisson must be in (-1, 0.5), got {plain(poisson)}")
    return float(poisson)


def assemble_stiffness(space, params, weights, poisson=0.25, method="auto"):
    """Assemble the stiffness matrix ``K`` over integration points (Eqs. (28), (39)).

    Parameters
    ----------
    space : Space
        The deformation space (:class:`omffd.Lattice` or :class:`omffd.RBFSpace`); its
        :meth:`~omffd.space.Space.gradient_grams` gives the Gram blocks.
    params : (M, dim) array_like
        Coordinates of the integration points as returned by ``space.locate`` or
        ``space.quadrature`` (parametric coordinates in [0, 1] for a lattice).
    weights : (M,) array_like
        Integration weight of each point times its modulus of elasticity, ``V_i E_i``
        (non-negative).
    poisson : float
        Poisson ratio ``nu`` (Eq. (20)); 0.25 by default as in the seed paper.
    method : str
        Gram assembly method, passed to the space: ``"auto"``; for a lattice also
        ``"moments"`` (lattices of degree <= 5) or ``"direct"``, both exact.

    Returns
    -------
    K : ndarray or scipy.sparse.csr_matrix, shape (n*dim, n*dim)
        Symmetric positive semi-definite; dense up to 15000 degrees of freedom, sparse above.
        Degrees of freedom are point-major: ``(P0x, P0y[, P0z], P1x, ...)``.

    Notes
    -----
    The energy is that of the undamped space: a lattice's damping (Eq. (35)) only fades the
    displacement of embedded points towards the border.

    Examples
    --------
    >>> import omffd
    >>> lat = omffd.Lattice.box([0, 0], [1, 1], (4, 4), degree=2)
    >>> params, weights = lat.quadrature()
    >>> K = assemble_stiffness(lat, params, weights)
    >>> K.shape, np.allclose(K, K.T)
    ((32, 32), True)
    >>> shift = np.tile([1.0, 0.0], lat.n)  # a rigid translation stores no energy
    >>> np.allclose(K @ shift, 0.0)
    True
    """
    if not isinstance(space, Space):
        raise TypeError(f"space must be an omffd Space (Lattice or RBFSpace), got "
                        f"{type(space).__name__}")
    params = np.asarray(params, dtype=float)
    w = np.asarray(weights, dtype=float)
    if params.ndim != 2 or params.shape[1] != space.dim:
        raise ValueError(f"params must have shape (M, {space.dim}), got {params.shape}")
    if w.shape != (params.shape[0],):
        raise ValueError(f"weights must have shape ({params.shape[0]},), got {w.shape}")
    if not np.all(np.isfinite(w)) or np.any(w < 0):
        raise ValueError("weights must be finite and non-negative")
    lam, mu = lame_constants(1.0, check_poisson(poisson))
    dim = space.dim
    ndof = space.n * dim
    blocks = space.gradient_grams(params, w, method=method)
    if ndof <= _DENSE_LIMIT:
        return _dense_sum(space, blocks, lam, mu, dim, ndof)
    rows_l, cols_l, data = [], [], []
    for bcols, gram in blocks:
        kc = _stiffness_from_gram(gram, lam, mu)
        ix = (np.asarray(bcols)[:, None] * dim + np.arange(dim)[None, :]).ravel()
        rows_l.append(np.repeat(ix, ix.size))
        cols_l.append(np.tile(ix, ix.size))
        data.append(kc.ravel())
    if not data:
        return sp.csr_matrix((ndof, ndof))
    k = sp.csr_matrix((np.concatenate(data), (np.concatenate(rows_l), np.concatenate(cols_l))),
                      shape=(ndof, ndof))
    return (0.5 * (k + k.T)).tocsr()


def _dense_sum(space, blocks, lam, mu, dim, ndof):
    """Sum the blocks' stiffness into a dense (ndof, ndof) matrix, exactly symmetric.

    Each block is symmetrized before it is added in place at its rows and columns, so that
    ``K[i, j]`` and ``K[j, i]`` receive the same additions in the same order (no full-size
    temporaries, no index arrays of all the entries). A block whose control points form a
    box of the space's grid of control points (a lattice's knot-span cell, or all RBF
    centres) is added through a strided view, several times faster than by index arrays.
    """
    grid = tuple(space.control_points.shape[:-1])
    out = np.zeros((ndof, ndof))
    view = out.reshape(grid + (dim,) + grid + (dim,))
    for bcols, gram in blocks:
        kc = _stiffness_from_gram(gram, lam, mu)
        kc = 0.5 * (kc + kc.T)
        bcols = np.asarray(bcols)
        box = _index_box(bcols, grid)
        if box is not None:
            ext = tuple(s.stop - s.start for s in box) + (dim,)
            sl = box + (slice(None),)
            view[sl + sl] += kc.reshape(ext + ext)
            continue
        ix = (bcols[:, None] * dim + np.arange(dim)[None, :]).ravel()
        if np.unique(ix).size == ix.size:
            out[np.ix_(ix, ix)] += kc
        else:  # repeated control points in a block: accumulate each occurrence
            np.add.at(out, (ix[:, None], ix[None, :]), kc)
    return out


def _index_box(cols, grid):
    """Slices of ``grid`` whose C-order indices are exactly ``cols``, or None."""
    if cols.size == 0 or cols.min() < 0 or cols.max() >= np.prod(grid):
        return None
    idx = np.unravel_index(cols, grid)
    lo = [int(i.min()) for i in idx]
    hi = [int(i.max()) + 1 for i in idx]
    if int(np.prod([b - a for a, b in zip(lo, hi)])) != cols.size:
        return None
    ranges = np.meshgrid(*[np.arange(a, b) for a, b in zip(lo, hi)], indexing="ij")
    if not np.array_equal(np.ravel_multi_index(ranges, grid).ravel(), cols):
        return None
    return tuple(slice(a, b) for a, b in zip(lo, hi))
