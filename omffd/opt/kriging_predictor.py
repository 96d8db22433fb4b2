"""The prediction of a fitted SMT ``KRG`` model in plain NumPy, vectorized over points.

SMT's ``predict_values`` and ``predict_variances`` rebuild their inputs on every call (copies,
printer contexts, two passes over the distances): about 2 ms per call for a few points, which
the infill search's local polish makes thousands of. :class:`KrigingPredictor` reads the fitted
parameters once -- the correlation hyperparameters ``theta``, the regression weights ``beta``,
``gamma = R^-1 (y - F beta)``, the Cholesky factor ``C`` of the correlation matrix and SMT's
normalization of the inputs and outputs -- and returns the same mean and variance (the ordinary
kriging predictor and its mean squared error) from one pass over the distances, and with
:meth:`KrigingPredictor.predict_derivatives` their exact derivatives by the inputs (for the
infill polish's SLSQP).

Supported: SMT's ``KRG`` on continuous variables without noise estimation, with the constant
trend and the correlations ``squar_exp``, ``abs_exp``, ``pow_exp``, ``matern52`` and
``matern32``, and SMT's ``KPLS`` with the same restrictions (its correlations ``squar_exp``,
``abs_exp`` and ``pow_exp``). A ``KPLS`` correlation is ``exp(-sum_l theta_l sum_i |w_il|^p
|d_i|^p)`` with the PLS rotations ``w`` (``coeff_pls``, (nx, n_comp)): the ``KRG``
correlation of the per-variable hyperparameters ``theta_i = sum_l |w_il|^p theta_l``, which
the predictor uses. :meth:`KrigingPredictor.from_smt` returns None for any other model
(``KPLSK``, ``GEKPLS``, ...), which is then predicted by SMT.
"""

import numpy as np
from scipy.linalg import solve_triangular

__all__ = ["KrigingPredictor"]

_CORR = ("squar_exp", "abs_exp", "pow_exp", "matern52", "matern32")
#: Largest number of point-sample-variable differences held at once.
_CHUNK = 2_000_000


class KrigingPredictor:
    """Mean and variance of a fitted SMT ``KRG`` (constant trend), in NumPy.

    Parameters
    ----------
    model : smt.surrogate_models.KRG or smt.surrogate_models.KPLS
        A trained model; see :meth:`from_smt` for the ones supported.

    Examples
    --------
    >>> from smt.surrogate_models import KRG
    >>> x = np.linspace(0.0, 1.0, 6)[:, None]
    >>> mdl = KRG(print_global=False, seed=0)
    >>> mdl.set_training_values(x, np.sin(6 * x))
    >>> mdl.train()
    >>> pred = KrigingPredictor.from_smt(mdl)
    >>> mean, var = pred.predict(np.array([[0.25], [0.5]]))
    >>> bool(np.allclose(mean, mdl.predict_values(np.array([[0.25], [0.5]])).ravel()))
    True
    """

    def __init__(self, model):
        par = model.optimal_par
        self.corr = model.options["corr"]
        self.power = float(model._pow_exp_power)
        self.theta = np.asarray(model.optimal_theta, dtype=float).reshape(-1)
        from smt.surrogate_models import KPLS

        if type(model) is KPLS:  # per-variable theta of the PLS components
            self.theta = np.abs(np.asarray(model.coeff_pls, dtype=float)) ** self.power @ (
                self.theta)
        self.x_train = np.asarray(model.X_norma, dtype=float)
        self.x_offset = np.asarray(model.X_offset, dtype=float)
        self.x_scale = np.asarray(model.X_scale, dtype=float)
        self.y_mean = float(np.ravel(model.y_mean)[0])
        self.y_std = float(np.ravel(model.y_std)[0])
        self.beta = float(np.ravel(par["beta"])[0])
        self.gamma = np.asarray(par["gamma"], dtype=float).reshape(-1)
        self.chol = np.asarray(par["C"], dtype=float)
        self.ft = np.asarray(par["Ft"], dtype=float).reshape(-1)
        self.g = float(np.ravel(par["G"])[0])
        self.sigma2 = float(np.ravel(par["sigma2"])[0])

    @classmethod
    def from_smt(cls, model):
        """Return the predictor of `model`, or None where SMT must predict it.

        Parameters
        ----------
        model : smt.surrogate_models.SurrogateModel
            A trained SMT model.

        Returns
        -------
        KrigingPredictor or None
            None unless `model` is a ``KRG`` or a ``KPLS`` (exactly, not a subclass) on
            continuous inputs, with one output, the constant trend, no noise estimation and
            one of the correlations ``squar_exp``, ``abs_exp``, ``pow_exp``, ``matern52``,
            ``matern32`` (``KPLS``: the first three, a fixed ``n_comp``).
        """
        from smt.surrogate_models import KPLS, KRG

        opts = model.options
        if type(model) not in (KRG, KPLS) or not getattr(model, "is_continuous", False):
            return None
        if type(model) is KPLS and (opts["eval_n_comp"] or opts["corr"] not in _CORR[:3]):
            return None
        if not isinstance(opts["corr"], str) or opts["corr"] not in _CORR:
            return None
        if opts["poly"] != "constant" or opts["eval_noise"] or model.ny != 1:
            return None
        if np.max(np.asarray(model._noise0, dtype=float)) > 0.0:
            return None
        return cls(model)

    def _correlation(self, x):
        """Return the correlations (n, nt) of the points `x` (SMT's input space)."""
        xn = (x - self.x_offset) / self.x_scale
        n, nt, nx = xn.shape[0], self.x_train.shape[0], self.x_train.shape[1]
        r = np.empty((n, nt))
        step = max(_CHUNK // max(nt * nx, 1), 1)
        square = self.corr not in ("matern52", "matern32") and self.power == 2.0
        for i in range(0, n, step):  # chunks of points bound the memory
            diff = xn[i:i + step, None, :] - self.x_train[None, :, :]
            if square:  # the squared differences in place: |d|^2 is d^2 exactly
                np.square(diff, out=diff)
                r[i:i + step] = np.exp(-(diff @ self.theta))
            else:
                r[i:i + step] = self._kernel(np.abs(diff, out=diff))
        return r

    def _kernel(self, diff):
        """Correlation of absolute differences ``diff`` (..., nx) as SMT computes it."""
        if self.corr in ("matern52", "matern32"):
            ll = self.theta * diff
            if self.corr == "matern52":
                poly = 1.0 + np.sqrt(5.0) * ll + 5.0 / 3.0 * ll**2
                return poly.prod(axis=-1) * np.exp(-np.sqrt(5.0) * ll.sum(axis=-1))
            poly = 1.0 + np.sqrt(3.0) * ll
            return poly.prod(axis=-1) * np.exp(-np.sqrt(3.0) * ll.sum(axis=-1))
        d = diff**2 if self.power == 2.0 else diff**self.power
        return np.exp(-(d @ self.theta))

    def predict(self, x):
        """Return the kriging mean and variance at `x`.

        Parameters
        ----------
        x : (n, nx) array_like
            Points in the model's input space (what it was trained on).

        Returns
        -------
        mean, var : (n,) ndarray
            SMT's ``predict_values`` and ``predict_variances`` (variance clipped at 0).
        """
        x = np.atleast_2d(np.asarray(x, dtype=float))
        r = self._correlation(x)
        mean = self.y_mean + self.y_std * (self.beta + r @ self.gamma)
        rt = solve_triangular(self.chol, r.T, lower=True, check_finite=False)
        u = (self.ft @ rt - 1.0) / self.g
        var = self.sigma2 * (1.0 - np.einsum("ij,ij->j", rt, rt) + u**2)
        return mean, np.maximum(var, 0.0)

    def _kernel_gradient(self, d):
        """Correlations (n, nt) of signed differences `d` (n, nt, nx) and their x-gradient."""
        sign = np.sign(d)
        if self.corr in ("matern52", "matern32"):
            ll = self.theta * np.abs(d)
            if self.corr == "matern52":
                c5 = np.sqrt(5.0)
                poly = 1.0 + c5 * ll + 5.0 / 3.0 * ll**2
                dlog = (c5 + 10.0 / 3.0 * ll) / poly - c5
            else:
                c3 = np.sqrt(3.0)
                poly = 1.0 + c3 * ll
                dlog = c3 / poly - c3
            r = poly.prod(axis=-1) * np.exp(-(c5 if self.corr == "matern52" else c3)
                                            * ll.sum(axis=-1))
            return r, r[..., None] * dlog * self.theta * sign
        p, ad = self.power, np.abs(d)
        r = np.exp(-((ad**2 if p == 2.0 else ad**p) @ self.theta))
        dd = 2.0 * d if p == 2.0 else p * ad ** (p - 1.0) * sign
        return r, -r[..., None] * self.theta * dd

    def predict_derivatives(self, x):
        """Return the kriging mean and variance at `x` and their gradients.

        Parameters
        ----------
        x : (n, nx) array_like
            Points in the model's input space.

        Returns
        -------
        mean, var : (n,) ndarray
            As :meth:`predict`.
        dmean, dvar : (n, nx) ndarray
            Their derivatives with respect to `x` (the variance's is 0 where it is clipped
            at 0; ``abs_exp`` and ``pow_exp`` with a power of 1 are not differentiable at a
            sample, where the one-sided mean of the two slopes is returned).
        """
        x = np.atleast_2d(np.asarray(x, dtype=float))
        n, (nt, nx) = x.shape[0], self.x_train.shape
        d = ((x - self.x_offset) / self.x_scale)[:, None, :] - self.x_train[None, :, :]
        r, dr = self._kernel_gradient(d)
        dr = dr / self.x_scale
        mean = self.y_mean + self.y_std * (self.beta + r @ self.gamma)
        dmean = self.y_std * np.einsum("itk,t->ik", dr, self.gamma)
        both = solve_triangular(self.chol, np.hstack([r.T, dr.transpose(1, 0, 2).reshape(
            nt, n * nx)]), lower=True, check_finite=False)
        rt, drt = both[:, :n], both[:, n:].reshape(nt, n, nx)
        u = (self.ft @ rt - 1.0) / self.g
        du = np.einsum("t,tik->ik", self.ft, drt) / self.g
        var = self.sigma2 * (1.0 - np.einsum("ij,ij->j", rt, rt) + u**2)
        dvar = self.sigma2 * (-2.0 * np.einsum("ti,tik->ik", rt, drt) + 2.0 * u[:, None] * du)
        dvar[var <= 0.0] = 0.0
        return mean, np.maximum(var, 0.0), dmean, dvar

    def covariance(self, x):
        """Return the posterior covariance between the points `x`.

        Parameters
        ----------
        x : (n, nx) array_like
            Points in the model's input space.

        Returns
        -------
        (n, n) ndarray
            SMT's ``covariance_matrix`` (its diagonal is the variance of :meth:`predict`).
        """
        x = np.atleast_2d(np.asarray(x, dtype=float))
        xn = (x - self.x_offset) / self.x_scale
        k = self._kernel(np.abs(xn[:, None, :] - xn[None, :, :]))
        rt = solve_triangular(self.chol, self._correlation(x).T, lower=True, check_finite=False)
        u = (self.ft @ rt - 1.0) / self.g
        return self.sigma2 * (k - rt.T @ rt + np.outer(u, u))
