"""The covariance of a gradient-enhanced kriging: kernel blocks and their Cholesky factor.

Private helpers of :class:`omffd.opt.gradient_kriging.GradientKriging` (its module
docstring gives the kernel and its derivatives): :func:`kernel_blocks` forms the
value/derivative blocks of the squared-exponential kernel between two point sets, and
:class:`CovarianceFactor` holds the Cholesky factor of the observations' covariance with the
concentrated likelihood and its gradient.
"""

import numpy as np
import scipy.linalg as sla


def kernel_blocks(ua, ub, theta, grad_rows=False):
    """Covariances of the values (and gradients) at `ua` with the values and gradients at `ub`.

    Returns the rows of the values at `ua`, ``(na, nb (1 + d))`` ordered as ``[values of ub,
    gradients of ub sample by sample]``; with `grad_rows` also the rows of the gradients,
    ``(na d, nb (1 + d))``, and the pieces ``(r, k, s, kgg)`` the likelihood gradient reuses.
    """
    na, nb, d = ua.shape[0], ub.shape[0], ua.shape[1]
    r = ua[:, None, :] - ub[None, :, :]
    k = np.exp(-((r * r) @ theta))
    s = 2.0 * theta * r
    vrow = np.concatenate([k, (s * k[..., None]).reshape(na, nb * d)], axis=1)
    if not grad_rows:
        return vrow
    gv = -(s * k[..., None]).transpose(0, 2, 1)
    kgg = (np.diag(2.0 * theta) - s[..., :, None] * s[..., None, :]) * k[..., None, None]
    grow = np.concatenate([gv, kgg.transpose(0, 2, 1, 3).reshape(na, d, nb * d)], axis=2)
    return vrow, grow.reshape(na * d, nb * (1 + d)), (r, k, s, kgg)


class CovarianceFactor:
    """The factorized observation covariance of one response for given ``theta``."""

    def __init__(self, u, obs, z, theta, nugget):
        n, d = u.shape
        self.obs, self.theta, self.nugget = obs, theta, nugget
        if np.any(obs[n:]):
            vrow, grow, self.pieces = kernel_blocks(u, u, theta, grad_rows=True)
            cov = np.vstack([vrow, grow])[np.ix_(obs, obs)]
        else:  # values only: the ordinary kriging matrix
            r = u[:, None, :] - u[None, :, :]
            cov = np.exp(-((r * r) @ theta))
            self.pieces = (r, cov.copy(), None, None)
        cov[np.diag_indices_from(cov)] *= 1.0 + nugget
        self.chol = sla.cholesky(cov, lower=True, check_finite=False)
        f = np.zeros(cov.shape[0])
        f[: np.count_nonzero(obs[:n])] = 1.0
        self.lf = sla.solve_triangular(self.chol, f, lower=True, check_finite=False)
        lz = sla.solve_triangular(self.chol, z, lower=True, check_finite=False)
        self.ftf = self.lf @ self.lf
        self.kinv_f = sla.solve_triangular(self.chol, self.lf, lower=True, trans="T",
                                           check_finite=False)
        self.mu = (self.lf @ lz) / self.ftf
        res = lz - self.mu * self.lf
        self.sigma2 = max(res @ res / z.size, 1e-300)
        self.beta = sla.solve_triangular(self.chol, res, lower=True, trans="T",
                                         check_finite=False)
        self.nll = 0.5 * z.size * np.log(self.sigma2) + np.sum(np.log(np.diag(self.chol)))

    @classmethod
    def robust(cls, u, obs, z, theta, nugget):
        """Factorize, raising the nugget by 10 until the factorization succeeds."""
        for _ in range(8):
            try:
                return cls(u, obs, z, theta, nugget)
            except np.linalg.LinAlgError:
                nugget = max(10.0 * nugget, 1e-12)
        raise np.linalg.LinAlgError("The kriging covariance is not positive definite.")

    def posterior(self, cross):
        """``L^-1 k``, the gap ``1 - f^T K^-1 k`` and the standardized variance at rows `cross`."""
        v = sla.solve_triangular(self.chol, cross.T, lower=True, check_finite=False)
        gap = 1.0 - self.lf @ v
        return v, gap, self.sigma2 * (1.0 - np.sum(v * v, axis=0) + gap**2 / self.ftf)

    def nll_gradient(self, n, d):
        """Gradient of the negative concentrated log-likelihood with respect to ``log theta``."""
        r, k, s, kgg = self.pieces
        kinv = sla.lapack.dpotri(self.chol, lower=1)[0]  # lower triangle, zeros above
        w_obs = np.outer(self.beta, self.beta / self.sigma2)
        w_obs -= kinv
        w_obs -= kinv.T
        w_obs[np.diag_indices_from(w_obs)] += np.diag(kinv)
        dist2 = r * r
        if kgg is None:
            return 0.5 * np.einsum("ab,abl->l", w_obs * k, dist2) * self.theta
        if np.all(self.obs):
            w = w_obs
        else:
            w = np.zeros((n * (1 + d), n * (1 + d)))
            w[np.ix_(self.obs, self.obs)] = w_obs
        w_vv, w_vg = w[:n, :n], w[:n, n:].reshape(n, n, d)
        w_gg = w[n:, n:].reshape(n, d, n, d).transpose(0, 2, 1, 3)
        grad = -np.einsum("ab,abl->l", w_vv * k, dist2)
        grad += 2.0 * (2.0 * np.einsum("abl,abl->l", w_vg, r * k[..., None])
                       - np.einsum("abl,ab->l", dist2, k * np.einsum("abj,abj->ab", w_vg, s)))
        ws = np.matmul(w_gg, s[..., None])[..., 0]
        grad += 2.0 * (1.0 + self.nugget) * np.einsum("abll,ab->l", w_gg, k)
        grad -= 4.0 * np.einsum("abl,abl->l", ws, r * k[..., None])
        grad -= np.einsum("abl,ab->l", dist2, np.einsum("abij,abij->ab", w_gg, kgg))
        return -0.5 * grad * self.theta
