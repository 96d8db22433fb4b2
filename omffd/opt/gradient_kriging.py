"""Gradient-enhanced kriging (GEK): one model per response from values and derivatives.

:class:`GradientKriging` is the :class:`~omffd.opt.surrogate.KrigingSurrogate` interface
(``fit`` on the design space given by its bounds, ``predict`` of every response, ``covariance``,
``condition``) whose ``fit`` also takes the derivatives ``dy/dx`` of the samples, e.g. the
analytic total derivatives of an OpenMDAO model. Each response is a Gaussian process with a
squared-exponential kernel of anisotropic length scales on the unit cube of the bounds,

    ``k(u, v) = sigma^2 exp(-sum_l theta_l (u_l - v_l)^2)``,

and a constant (ordinary-kriging) mean. The values and the derivatives of the samples are
observations of one process: their joint covariance holds ``k``, its first derivatives
``dk/dv_j = 2 theta_j (u_j - v_j) k`` and its second derivatives
``d2k/du_i dv_j = (2 theta_i delta_ij - 4 theta_i theta_j (u_i - v_i)(u_j - v_j)) k``, a matrix
of order ``n (1 + n_var)`` with every gradient known. ``theta`` maximizes the concentrated
likelihood (L-BFGS-B on ``log theta`` with its analytic gradient); the mean, the variance and
their gradients follow from one Cholesky factor of that matrix, with a relative nugget on its
diagonal.

Why a GEK of omffd's own rather than SMT's ``GEKPLS``: ``GEKPLS`` uses the derivatives only to
choose its PLS directions and, with ``extra_points``, to add first-order Taylor points at a step
``delta_x`` beside each sample (a kriging of values, nearly duplicate points); it needs a
gradient at every sample. The full GEK uses every derivative as an observation, accepts missing
ones (NaN entries), interpolates the gradients as well as the values, and in the measurements of
``benchmarks/bench_opt_gek.py`` (docs/opt.rst: 9 and 17 variables, 40 to 160 samples) is the
most accurate of the three in every case, also with the samples in a 9-D subspace of 17
variables; its price is a fit time that grows with ``(n (1 + n_var))^3`` (seconds to tens of
seconds at 160 samples and 17 variables, against about one for ``GEKPLS``).
"""

import numpy as np
import scipy.linalg as sla
from scipy.optimize import minimize

from omffd._messages import plain
from omffd.opt._gek_kernel import CovarianceFactor, kernel_blocks
from omffd.opt.surrogate import KrigingSurrogate

__all__ = ["GradientKriging"]

#: Bounds of the length-scale parameters ``theta`` on the unit cube of the design space.
THETA_BOUNDS = (1e-4, 1e3)
#: Most points predicted at once (bounds the (points, samples, n_var) temporaries).
_CHUNK_ENTRIES = 2_000_000


class GradientKriging(KrigingSurrogate):
    """Gradient-enhanced kriging of several responses over one design space.

    The interface of :class:`~omffd.opt.surrogate.KrigingSurrogate` (its ``condition`` and
    ``conditioned_std`` work unchanged from this class's ``covariance``); ``fit`` also takes
    the derivatives of the responses, and :meth:`predict_gradient` returns the gradients of
    the mean and of the standard deviation. Without derivatives it is an ordinary kriging of
    the values.

    Parameters
    ----------
    lower, upper : (n_var,) array_like
        Bounds of the design space; the model works on ``[0, 1]^n_var``, so its predictions do
        not depend on the units of the variables.
    n_start : int
        Starting points of the likelihood maximization: ``theta = 1`` (or the previous fit's,
        see `warm_start`), then log-uniform ones in ``[0.01, 100]`` drawn with `seed`.
    nugget : float
        Relative diagonal regularization: the diagonal of the covariance is multiplied by
        ``1 + nugget`` (multiplied by 10 until the Cholesky factorization succeeds).
    max_iter : int
        Iteration limit of each L-BFGS-B run.
    warm_start : bool
        Start the next :meth:`fit` from the current ``theta`` (a sequence of growing sample
        sets, as in a surrogate-based optimization).
    seed : int, optional
        Seed of the extra starting points (``None``: unseeded).

    Attributes
    ----------
    theta : (n_resp, n_var) ndarray
        The fitted length-scale parameters, on the unit cube.

    Examples
    --------
    >>> x = np.linspace(0.0, 2.0, 4)[:, None]
    >>> sur = GradientKriging([0.0], [2.0]).fit(x, np.sin(x), np.cos(x)[:, :, None])
    >>> mean, std = sur.predict(np.array([[1.0]]))
    >>> print(f"{mean[0, 0]:.3f} {np.sin(1.0):.3f}")
    0.841 0.841
    >>> print(f"{sur.predict_gradient(x[:1])[0, 0, 0]:.6f}")
    1.000000
    """

    def __init__(self, lower, upper, n_start=1, nugget=1e-12, max_iter=100, warm_start=False,
                 seed=None):
        super().__init__(lower, upper, n_start=n_start, nugget=nugget, seed=seed)
        if not isinstance(max_iter, (int, np.integer)) or max_iter < 1:
            raise ValueError(f"`max_iter` must be an integer >= 1, got {plain(max_iter)}.")
        if not nugget >= 0.0:
            raise ValueError(f"`nugget` must be >= 0, got {plain(nugget)}.")
        self.model, self.corr = "GEK", "squar_exp"
        self.max_iter, self.warm_start = int(max_iter), bool(warm_start)
        self.theta = None
        self._u = None

    def _check(self, x, y, dy):
        x, y = self._check_samples(x, y)
        shape = (x.shape[0], y.shape[1], self.n_var)
        if dy is None:
            return x, y, np.full(shape, np.nan)
        dy = np.asarray(dy, dtype=float)
        if dy.ndim == 2 and y.shape[1] == 1:
            dy = dy[:, None, :]
        if dy.shape != shape:
            raise ValueError(f"`dy` must have shape {shape}, got {dy.shape}.")
        if np.any(np.isinf(dy)):
            raise ValueError("`dy` must be finite or NaN (missing), got an infinite entry.")
        return x, y, dy

    @property
    def thetas(self):
        """The fitted length-scale parameters of each response (list of ndarray)."""
        return [] if self.theta is None else [t.copy() for t in self.theta]

    def fit(self, x, y, dy=None, theta0=None, optimize=True):
        """Fit one model per column of `y`, from the values and the available derivatives.

        Parameters
        ----------
        x : (n, n_var) array_like
            Sample points, all finite.
        y : (n,) or (n, n_resp) array_like
            Responses at the samples, all finite.
        dy : (n, n_resp, n_var) array_like, optional
            Derivatives ``dy/dx`` at the samples, in the units of `x` (``(n, n_var)`` for one
            response). NaN entries are missing: a sample whose row is all NaN is a value only.
        theta0 : list of (n_var,) array_like, optional
            First starting point of each response's likelihood maximization (e.g. the
            :attr:`thetas` of an earlier fit); it replaces the `warm_start` start.
        optimize : bool
            False, with `theta0`: keep `theta0` (no likelihood maximization; the model still
            interpolates every sample and derivative), one factorization per response.

        Returns
        -------
        GradientKriging
            ``self``.
        """
        x, y, dy = self._check(x, y, dy)
        n, n_resp = y.shape
        if theta0 is not None:
            theta0 = np.asarray(theta0, dtype=float)
            if theta0.shape != (n_resp, self.n_var):
                raise ValueError(f"`theta0` must have shape {(n_resp, self.n_var)}, got "
                                 f"{theta0.shape}.")
        elif not optimize:
            raise ValueError("`optimize=False` needs `theta0`.")
        u, observations = self._observations(x, y, dy)
        rng = np.random.default_rng(self.seed)
        previous = self.theta if self.warm_start else None
        if previous is not None and previous.shape != (n_resp, self.n_var):
            previous = None
        previous = theta0 if theta0 is not None else previous
        self._models, thetas = [], []
        for j, (obs, z) in enumerate(observations):
            start = np.ones(self.n_var) if previous is None else previous[j]
            if optimize:
                fac = self._train(u, obs, z, start, rng)
            else:
                fac = CovarianceFactor.robust(u, obs, z, np.clip(start, *THETA_BOUNDS),
                                              self.nugget)
            self._models.append(fac)
            thetas.append(fac.theta)
        self.theta, self._u = np.array(thetas), u
        return self

    def _observations(self, x, y, dy):
        """Unit-cube points and, per response, the observed entries and their values."""
        n = x.shape[0]
        u = self.to_unit(x)
        self._y_mean = y.mean(axis=0)
        self._y_std = np.where(y.std(axis=0) > 0, y.std(axis=0), 1.0)
        ys = (y - self._y_mean) / self._y_std
        gs = dy * (self.upper - self.lower) / self._y_std[:, None]
        out = []
        for j in range(y.shape[1]):
            obs = np.concatenate([np.ones(n, dtype=bool), np.isfinite(gs[:, j]).ravel()])
            out.append((obs, np.concatenate([ys[:, j], gs[:, j].ravel()])[obs]))
        return u, out

    def negative_log_likelihood(self, x, y, dy=None, theta=None):
        """Return the objective that :meth:`fit` minimizes, and its gradient, at `theta`.

        Parameters
        ----------
        x, y, dy : array_like
            Samples, as for :meth:`fit`.
        theta : (n_resp, n_var) array_like
            Length-scale parameters of each response (on the unit cube).

        Returns
        -------
        nll : (n_resp,) ndarray
            Negative concentrated log-likelihood of each response (up to a constant).
        gradient : (n_resp, n_var) ndarray
            Its derivatives with respect to ``log theta``.

        Examples
        --------
        >>> x = np.linspace(0.0, 2.0, 4)[:, None]
        >>> sur = GradientKriging([0.0], [2.0])
        >>> nll, grad = sur.negative_log_likelihood(x, np.sin(x), np.cos(x), [[2.0]])
        >>> nll.shape, grad.shape
        ((1,), (1, 1))
        """
        x, y, dy = self._check(x, y, dy)
        theta = np.asarray(theta, dtype=float)
        if theta.shape != (y.shape[1], self.n_var) or not np.all(theta > 0):
            raise ValueError(f"`theta` must be a positive array of shape "
                             f"{(y.shape[1], self.n_var)}, got {plain(theta)}.")
        u, observations = self._observations(x, y, dy)
        facs = [CovarianceFactor(u, obs, z, t, self.nugget)
                for (obs, z), t in zip(observations, theta)]
        return (np.array([f.nll for f in facs]),
                np.array([f.nll_gradient(*u.shape) for f in facs]))

    def _train(self, u, obs, z, start, rng):
        """Maximize the concentrated likelihood over ``log theta`` from `n_start` starts."""
        n, d = u.shape
        bounds = [tuple(np.log(THETA_BOUNDS))] * d
        lo, hi = bounds[0]

        def objective(log_theta):
            try:
                fac = CovarianceFactor.robust(u, obs, z, np.exp(log_theta), self.nugget)
            except np.linalg.LinAlgError:
                return 1e300, np.zeros(d)
            return fac.nll, fac.nll_gradient(n, d)

        starts = [np.clip(np.log(start), lo, hi)]
        starts += list(rng.uniform(np.log(1e-2), np.log(1e2), (self.n_start - 1, d)))
        best = None
        for s0 in starts:
            res = minimize(objective, s0, jac=True, method="L-BFGS-B", bounds=bounds,
                           options={"maxiter": self.max_iter, "ftol": 1e-7, "gtol": 1e-5})
            if best is None or res.fun < best.fun:
                best = res
        return CovarianceFactor.robust(u, obs, z, np.exp(best.x), self.nugget)

    def _require_fit(self):
        if not self._models:
            raise ValueError("The surrogate is not fitted; call `fit` first.")

    def _unit(self, x):
        x = np.atleast_2d(np.asarray(x, dtype=float))
        if x.ndim != 2 or x.shape[1] != self.n_var:
            raise ValueError(f"`x` must have shape (n, {self.n_var}), got {x.shape}.")
        return self.to_unit(x)

    def _chunks(self, x, per_point=1):
        u = self._unit(x)
        size = max(1, _CHUNK_ENTRIES // (self._u.shape[0] * (self.n_var + 1) * per_point))
        return [u[i:i + size] for i in range(0, u.shape[0], size)] or [u]

    def predict(self, x):
        """Predict every response at `x`.

        Parameters
        ----------
        x : (n, n_var) array_like
            Points to predict at.

        Returns
        -------
        mean, std : (n, n_resp) ndarray
            Kriging mean and standard deviation of each response (the standard deviation
            includes the uncertainty of the constant mean, as SMT's ``KRG`` does).
        """
        self._require_fit()
        means, varis = [], []
        for uc in self._chunks(x):
            mean = np.empty((uc.shape[0], len(self._models)))
            var = np.empty_like(mean)
            for j, fac in enumerate(self._models):
                cross = kernel_blocks(uc, self._u, fac.theta)[:, fac.obs]
                mean[:, j] = fac.mu + cross @ fac.beta
                var[:, j] = fac.posterior(cross)[2]
            means.append(mean)
            varis.append(var)
        mean, var = np.vstack(means), np.vstack(varis)
        return mean * self._y_std + self._y_mean, np.sqrt(np.maximum(var, 0.0)) * self._y_std

    def predict_gradient(self, x, return_std=False):
        """Return the gradient of the predicted mean (and standard deviation) at `x`.

        Parameters
        ----------
        x : (n, n_var) array_like
            Points.
        return_std : bool
            Also return the gradient of the standard deviation of :meth:`predict`.

        Returns
        -------
        dmean : (n, n_resp, n_var) ndarray
            ``d mean / dx`` in the units of `x`; at a sample with a known derivative it
            reproduces that derivative.
        dstd : (n, n_resp, n_var) ndarray
            ``d std / dx``, with `return_std` only (zero where the standard deviation is).
        """
        _, _, dmean, dstd = self._predict_with_gradients(x, return_std)
        return (dmean, dstd) if return_std else dmean

    def _predict_with_gradients(self, x, with_std):
        """Mean, std (None without `with_std`) and their gradients from one pass of kernel rows."""
        self._require_fit()
        d, m, out = self.n_var, len(self._models), []
        for uc in self._chunks(x, per_point=d):
            p = uc.shape[0]
            pred, grad = np.zeros((2, p, m)), np.zeros((2, p, m, d))
            for j, fac in enumerate(self._models):
                vrow, grow = kernel_blocks(uc, self._u, fac.theta, grad_rows=True)[:2]
                cross, grow = vrow[:, fac.obs], grow[:, fac.obs]
                pred[0, :, j] = fac.mu + cross @ fac.beta
                grad[0, :, j] = (grow @ fac.beta).reshape(p, d)
                if not with_std:
                    continue
                v, gap, var = fac.posterior(cross)
                # v . dv = (K^-1 k) . dk and lf . dv = (K^-1 F) . dk: no solve per derivative
                kinv_k = sla.solve_triangular(fac.chol, v, lower=True, trans="T",
                                              check_finite=False)
                dk = grow.reshape(p, d, -1)
                dvar = -2.0 * fac.sigma2 * (np.einsum("np,pdn->pd", kinv_k, dk)
                                            + gap[:, None] * (dk @ fac.kinv_f) / fac.ftf)
                std = np.sqrt(np.maximum(var, 0.0))
                pred[1, :, j] = std
                grad[1, :, j] = np.where(std[:, None] > 0, dvar / (2.0 * np.where(
                    std > 0, std, 1.0))[:, None], 0.0)
            out.append((pred, grad))
        pred = np.concatenate([o[0] for o in out], axis=1)
        grad = np.concatenate([o[1] for o in out], axis=1) * (
            self._y_std[:, None] / (self.upper - self.lower))
        std = pred[1] * self._y_std if with_std else None
        return pred[0] * self._y_std + self._y_mean, std, grad[0], (grad[1] if with_std
                                                                      else None)

    @property
    def has_derivatives(self):
        """Whether :meth:`predict_derivatives` is available: once fitted (bool)."""
        return bool(self._models)

    def predict_derivatives(self, x):
        """Predict every response at `x` with the gradients of its mean and deviation.

        The interface of :meth:`KrigingSurrogate.predict_derivatives
        <omffd.opt.surrogate.KrigingSurrogate.predict_derivatives>` (the infill polish's
        exact derivatives), in one pass over the kernel rows.

        Parameters
        ----------
        x : (n, n_var) array_like
            Points to predict at.

        Returns
        -------
        mean, std : (n, n_resp) ndarray
            As :meth:`predict`.
        dmean, dstd : (n, n_resp, n_var) ndarray
            Their derivatives with respect to `x` (``dstd`` is 0 where ``std`` is 0).

        Examples
        --------
        >>> x = np.linspace(0.0, 2.0, 4)[:, None]
        >>> sur = GradientKriging([0.0], [2.0]).fit(x, np.sin(x), np.cos(x)[:, :, None])
        >>> mean, std, dmean, dstd = sur.predict_derivatives(np.array([[0.5]]))
        >>> print(f"{dmean[0, 0, 0]:.3f} {np.cos(0.5):.3f}")
        0.878 0.878
        """
        return self._predict_with_gradients(x, True)

    def covariance(self, x):
        """Return the posterior covariance of each response between the points `x`.

        Parameters
        ----------
        x : (n, n_var) array_like
            Points.

        Returns
        -------
        (n_resp, n, n) ndarray
            Kriging covariance; its diagonal is the variance of :meth:`predict`.
        """
        self._require_fit()
        u = self._unit(x)
        cov = []
        for fac in self._models:
            cross = kernel_blocks(u, self._u, fac.theta)[:, fac.obs]
            v, gap, _ = fac.posterior(cross)
            prior = kernel_blocks(u, u, fac.theta)[:, : u.shape[0]]
            cov.append(fac.sigma2 * (prior - v.T @ v + np.outer(gap, gap) / fac.ftf))
        return np.array(cov) * (self._y_std**2)[:, None, None]
