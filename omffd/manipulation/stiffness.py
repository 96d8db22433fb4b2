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
        ``"moments"`` (affine lattices of degree <= 5) or ``"direct"``, both exact.

    Returns
    -------
    K : ndarray or scipy.sparse.csr_matrix, shape (n*dim, n*dim)
        Symmetric positive semi-definite; dense up to 15000 degrees of freedom, sparse above.
        Degrees of freedom are point-major: ``(P0x, P0y[, P0z], P1x, ...)``.

    Notes
    -----
    The energy is that of the undamped space: a lattice's damping (Eq. (35)) only fades the
    displacement of embedded points towards the border.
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
    dense = ndof <= _DENSE_LIMIT
    rows_l, cols_l, data = [], [], []
    for bcols, gram in blocks:
        kc = _stiffness_from_gram(gram, lam, mu)
        ix = (np.asarray(bcols)[:, None] * dim + np.arange(dim)[None, :]).ravel()
        if dense:
            rows_l.append((ix[:, None] * ndof + ix[None, :]).ravel())
        else:
            rows_l.append(np.repeat(ix, ix.size))
            cols_l.append(np.tile(ix, ix.size))
        data.append(kc.ravel())
    if dense:
        flat = np.concatenate(rows_l) if rows_l else np.zeros(0, dtype=np.intp)
        vals = np.concatenate(data) if data else np.zeros(0)
        out = np.bincount(flat, vals, minlength=ndof * ndof).reshape(ndof, ndof)
        return 0.5 * (out + out.T)
    if not data:
        return sp.csr_matrix((ndof, ndof))
    k = sp.csr_matrix((np.concatenate(data), (np.concatenate(rows_l), np.concatenate(cols_l))),
                      shape=(ndof, ndof))
    return (0.5 * (k + k.T)).tocsr()
