"""Kriging models of several responses over one design space, built with SMT.

:class:`KrigingSurrogate` fits one SMT ``KRG`` (or ``KPLS`` for many variables) model per
response column on inputs normalized to the unit cube, with BLAS limited to one thread while
training (threaded BLAS makes SMT's small dense factorizations many times slower), and predicts
means and standard deviations for all responses at once: in NumPy from the fitted parameters
(:class:`omffd.opt.kriging_predictor.KrigingPredictor`, ``KRG`` and ``KPLS``, several times
faster than SMT's ``predict_values`` and ``predict_variances`` on a few points) where the
model allows it, by SMT otherwise.
"""

import numpy as np
from threadpoolctl import ThreadpoolController

from omffd._messages import plain
from omffd.opt.kriging_predictor import KrigingPredictor

__all__ = ["KrigingSurrogate"]


_CONTROLLER = []


def _one_thread():
    """Limit the BLAS/OpenMP thread pools to one thread (a context manager).

    The pools are looked up once per process, after SMT (and through it SciPy's BLAS and the
    OpenMP runtime) is loaded: a fresh ``threadpool_limits`` scans the loaded libraries on
    every call, 5 ms -- as long as a prediction at 100 points. Libraries loaded later by other
    packages are not SMT's and are left alone.
    """
    if not _CONTROLLER:
        import smt.surrogate_models  # noqa: F401 - loads the libraries to be limited
        import smt.surrogate_models.krg_based.krg_sampling  # noqa: F401

        _CONTROLLER.append(ThreadpoolController())
    return _CONTROLLER[0].limit(limits=1)


class KrigingSurrogate:
    """One kriging model per response column, sharing the design space.

    Parameters
    ----------
    lower, upper : (n_var,) array_like
        Bounds of the design space; inputs are mapped to ``[0, 1]^n_var`` before fitting.
    model : {"KRG", "KPLS"}
        SMT surrogate class; ``"KPLS"`` reduces the hyperparameters to `n_comp` for many
        variables.
    n_start : int
        Number of starting points of SMT's hyperparameter optimization (SMT's default is 10;
        1 or 2 keeps a 17-variable, 161-sample fit within seconds).
    n_comp : int
        Number of PLS components of ``KPLS``.
    corr : str
        SMT correlation function, e.g. ``"squar_exp"`` or ``"matern52"``.
    nugget : float
        Diagonal regularization of the correlation matrix.
    seed : int, optional
        Seed of SMT's multistart.

    Examples
    --------
    >>> x = np.linspace(0.0, 1.0, 8)[:, None]
    >>> sur = KrigingSurrogate([0.0], [1.0], seed=0).fit(x, np.sin(6 * x))
    >>> mean, std = sur.predict(np.array([[0.5]]))
    >>> mean.shape, std.shape
    ((1, 1), (1, 1))
    """

    def __init__(self, lower, upper, model="KRG", n_start=2, n_comp=4, corr="squar_exp",
                 nugget=1e-10, seed=None):
        lower = np.atleast_1d(np.asarray(lower, dtype=float))
        upper = np.atleast_1d(np.asarray(upper, dtype=float))
        if lower.ndim != 1 or lower.shape != upper.shape:
            raise ValueError("`lower` and `upper` must be 1-D arrays of the same length.")
        if not np.all(upper > lower):
            raise ValueError("`upper` must be greater than `lower` for every variable.")
        if model not in ("KRG", "KPLS"):
            raise ValueError(f"`model` must be 'KRG' or 'KPLS', got {plain(model)}.")
        if not isinstance(n_start, (int, np.integer)) or n_start < 1:
            raise ValueError(f"`n_start` must be an integer >= 1, got {plain(n_start)}.")
        self.lower, self.upper = lower, upper
        self.model, self.n_start, self.n_comp = model, int(n_start), int(n_comp)
        self.corr, self.nugget, self.seed = corr, float(nugget), seed
        self._models = []
        self._predictors = []  # KrigingPredictor per model, or None where SMT predicts
        self._y_mean = self._y_std = None

    @property
    def n_var(self):
        """Number of design variables (int)."""
        return self.lower.size

    def to_unit(self, x):
        """Map design points to the unit cube.

        Parameters
        ----------
        x : (n, n_var) array_like
            Design points.

        Returns
        -------
        (n, n_var) ndarray
            ``(x - lower) / (upper - lower)``.
        """
        return (np.asarray(x, dtype=float) - self.lower) / (self.upper - self.lower)

    @property
    def thetas(self):
        """The fitted correlation hyperparameters of each response (list of ndarray)."""
        return [np.array(mdl.optimal_theta, dtype=float) for mdl in self._models]

    def _new_model(self, theta0=None, optimize=True):
        from smt.surrogate_models import KPLS, KRG

        kwargs = dict(print_global=False, n_start=self.n_start, corr=self.corr,
                      nugget=self.nugget, theta_bounds=[1e-4, 1e3])
        if theta0 is not None:
            kwargs["theta0"] = np.clip(np.asarray(theta0, dtype=float), 1e-4, 1e3).tolist()
            if not optimize:
                kwargs["hyper_opt"] = "NoOp"
        if self.seed is not None:
            kwargs["seed"] = int(self.seed)
        if self.model == "KPLS":
            return KPLS(n_comp=min(self.n_comp, self.n_var), **kwargs)
        return KRG(**kwargs)

    def _check_samples(self, x, y):
        """Return ``x`` (n, n_var) and ``y`` (n, n_resp) as float arrays, or raise naming them."""
        x = np.asarray(x, dtype=float)
        y = np.asarray(y, dtype=float)
        if y.ndim == 1:
            y = y[:, None]
        if x.ndim != 2 or x.shape[1] != self.n_var:
            raise ValueError(f"`x` must have shape (n, {self.n_var}), got {x.shape}.")
        if y.ndim != 2 or y.shape[0] != x.shape[0]:
            raise ValueError(f"`y` must have {x.shape[0]} rows, got shape {y.shape}.")
        if not (np.all(np.isfinite(x)) and np.all(np.isfinite(y))):
            raise ValueError("`x` and `y` must be finite; drop failed samples before fitting.")
        if x.shape[0] < 2:
            raise ValueError(f"`x` must hold at least 2 samples, got {x.shape[0]}.")
        return x, y

    def fit(self, x, y, theta0=None, optimize=True):
        """Fit one model per column of `y`.

        Parameters
        ----------
        x : (n, n_var) array_like
            Sample points, all finite.
        y : (n,) or (n, n_resp) array_like
            Responses at the samples, all finite.
        theta0 : list of array_like, optional
            First starting point of each column's hyperparameter optimization (e.g. the
            :attr:`thetas` of an earlier fit: a warm start); SMT's random starts follow it.
            Default SMT's ``theta0`` (0.01).
        optimize : bool
            False, with `theta0`: keep `theta0` as the hyperparameters (no likelihood
            optimization; the models still interpolate the new samples).

        Returns
        -------
        KrigingSurrogate
            ``self``.
        """
        x, y = self._check_samples(x, y)
        if theta0 is not None and len(theta0) != y.shape[1]:
            raise ValueError(f"`theta0` must hold one array per response ({y.shape[1]}), got "
                             f"{len(theta0)}.")
        u = self.to_unit(x)
        self._y_mean = y.mean(axis=0)
        self._y_std = np.where(y.std(axis=0) > 0, y.std(axis=0), 1.0)
        ys = (y - self._y_mean) / self._y_std
        self._models = []
        with _one_thread():
            for j in range(y.shape[1]):
                mdl = self._new_model(None if theta0 is None else theta0[j], optimize)
                mdl.set_training_values(u, ys[:, j])
                mdl.train()
                self._models.append(mdl)
        self._predictors = [KrigingPredictor.from_smt(mdl) for mdl in self._models]
        return self

    def covariance(self, x):
        """Return the posterior covariance of each response between the points `x`.

        Parameters
        ----------
        x : (n, n_var) array_like
            Points.

        Returns
        -------
        (n_resp, n, n) ndarray
            Kriging covariance (the diagonal is the variance of :meth:`predict`): SMT's
            ``covariance_matrix`` of the fitted model.
        """
        if not self._models:
            raise ValueError("The surrogate is not fitted; call `fit` first.")
        from smt.surrogate_models.krg_based.krg_sampling import covariance_matrix

        u = self.to_unit(np.atleast_2d(x))
        with _one_thread():
            cov = np.array([covariance_matrix(mdl, u) if pred is None else pred.covariance(u)
                            for mdl, pred in zip(self._models, self._predictors)])
        return cov * (self._y_std**2)[:, None, None]

    def _conditioned(self, x, x_given):
        """Return the variance at `x` given `x_given`, and ``C(g, g)^-1 c(g, x)``."""
        x = np.atleast_2d(np.asarray(x, dtype=float))
        x_given = np.asarray(x_given, dtype=float).reshape(-1, self.n_var)
        q = x_given.shape[0]
        cov = self.covariance(np.vstack([x_given, x]))
        var = np.diagonal(cov[:, q:, q:], axis1=1, axis2=2).copy()
        solved = None
        if q:
            cgg = cov[:, :q, :q]
            cgg = cgg + 1e-12 * np.eye(q) * np.trace(cgg, axis1=1, axis2=2)[:, None, None] / q
            cgx = cov[:, :q, q:]
            solved = np.linalg.solve(cgg, cgx)
            var -= np.einsum("rqn,rqn->rn", cgx, solved)
        return var, solved

    def conditioned_std(self, x, x_given):
        """Return the standard deviations at `x` once the points `x_given` are also known.

        The kriging believer: see :meth:`condition` (the means do not move).

        Parameters
        ----------
        x : (n, n_var) array_like
            Points to predict at.
        x_given : (q, n_var) array_like
            Points taken as known.

        Returns
        -------
        (n, n_resp) ndarray
            Conditioned standard deviation of each response.
        """
        var, _ = self._conditioned(x, x_given)
        return np.sqrt(np.maximum(var, 0.0)).T

    def condition(self, x, x_given, y_given=None):
        """Return the prediction at `x` once the values at `x_given` are also known.

        With the hyperparameters kept, knowing ``y_given`` at ``x_given`` moves the mean by
        ``c(x, g) C(g, g)^-1 (y_given - mean(g))`` and lowers the variance to the Schur
        complement ``var(x) - c(x, g) C(g, g)^-1 c(g, x)``. With ``y_given`` the predicted
        means (the kriging believer of a batch) the means do not move.

        Parameters
        ----------
        x : (n, n_var) array_like
            Points to predict at.
        x_given : (q, n_var) array_like
            Points taken as known.
        y_given : (q, n_resp) array_like, optional
            Their values; default the predicted means.

        Returns
        -------
        mean, std : (n, n_resp) ndarray
            Conditioned mean and standard deviation of each response.
        """
        x = np.atleast_2d(np.asarray(x, dtype=float))
        x_given = np.asarray(x_given, dtype=float).reshape(-1, self.n_var)
        mean, _ = self.predict(x)
        var, solved = self._conditioned(x, x_given)
        if solved is not None and y_given is not None:
            shift = np.asarray(y_given, dtype=float).reshape(x_given.shape[0], -1) - (
                self.predict(x_given)[0])
            mean = mean + np.einsum("rqn,qr->nr", solved, shift)
        return mean, np.sqrt(np.maximum(var, 0.0)).T

    @property
    def has_derivatives(self):
        """Whether :meth:`predict_derivatives` is available: every response in NumPy (bool)."""
        return bool(self._predictors) and all(p is not None for p in self._predictors)

    def predict_derivatives(self, x):
        """Predict every response at `x` with the gradients of its mean and deviation.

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

        Raises
        ------
        ValueError
            If a response is predicted by SMT (``has_derivatives`` is False, e.g. a
            ``KPLS`` with ``eval_n_comp`` or a kernel the NumPy predictor does not have).
        """
        if not self.has_derivatives:
            raise ValueError("`predict_derivatives` needs every response predicted in NumPy "
                             "(KRG with a supported kernel); see `has_derivatives`.")
        u = self.to_unit(np.atleast_2d(x))
        with _one_thread():
            parts = [pred.predict_derivatives(u) for pred in self._predictors]
        mean, var = (np.stack([p[k] for p in parts], axis=1) for k in (0, 1))
        dmean, dvar = (np.stack([p[k] for p in parts], axis=1) for k in (2, 3))
        span, ys = self.upper - self.lower, self._y_std[None, :, None]
        sd = np.sqrt(var)
        with np.errstate(divide="ignore", invalid="ignore"):
            dstd = np.where(sd[..., None] > 0, dvar / (2.0 * sd[..., None]), 0.0)
        return (mean * self._y_std + self._y_mean, sd * self._y_std, dmean * ys / span,
                dstd * ys / span)

    def predict(self, x):
        """Predict every response at `x`.

        Parameters
        ----------
        x : (n, n_var) array_like
            Points to predict at.

        Returns
        -------
        mean, std : (n, n_resp) ndarray
            Kriging mean and standard deviation of each response (SMT's ``predict_values``
            and the root of its ``predict_variances``).
        """
        if not self._models:
            raise ValueError("The surrogate is not fitted; call `fit` first.")
        u = self.to_unit(np.atleast_2d(x))
        mean = np.empty((u.shape[0], len(self._models)))
        var = np.empty_like(mean)
        with _one_thread():
            for j, (mdl, pred) in enumerate(zip(self._models, self._predictors)):
                if pred is not None:
                    mean[:, j], var[:, j] = pred.predict(u)
                else:
                    mean[:, j] = mdl.predict_values(u).ravel()
                    var[:, j] = mdl.predict_variances(u).ravel()
        std = np.sqrt(np.maximum(var, 0.0)) * self._y_std
        return mean * self._y_std + self._y_mean, std
