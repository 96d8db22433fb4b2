"""Derivatives of the objective and the constraints from the kriging mean, for the polish.

Without the model's derivatives (option ``gradients`` off), the gradient polish of the
incumbent (:class:`~omffd.opt.polish_phase.PolishPhase`) runs SLSQP on the model's values with
the derivatives of the kriging means of the objective and of the constraints as their
gradients. :class:`KrigingGradients` fits those models to every successful sample -- the point
just evaluated included -- and returns the mean's derivatives at a sample: exact for a model
predicted in NumPy (``KRG`` and ``KPLS`` with the kernels of
:class:`~omffd.opt.kriging_predictor.KrigingPredictor`;
:meth:`~omffd.opt.surrogate.KrigingSurrogate.predict_derivatives`), second-order
differences of the mean (step ``1e-4`` of each variable's range, central inside the bounds,
one-sided next to one) for one predicted by SMT (``has_derivatives`` False). The hyperparameters are
optimized at the first fit and again once the successful samples have grown by the fraction
``theta_growth``; in between each fit keeps them (one factorization per response), as the
infill cycle's fits do. Everything is decided by the samples, so a run that replays its
samples replays the derivatives.

Near the optimum of a smooth model, with a hundred or more samples around it, the kriging
mean's gradient is close to the model's; it is still an estimate, so SLSQP may end early (a
line search it cannot continue, or a step below the polish's ``step_tol``), after which a new
polish starts from the best sample (see :class:`~omffd.opt.polish_phase.PolishPhase`).
"""

import numpy as np

__all__ = ["KrigingGradients"]

#: Step of the central differences, relative to each variable's range.
FD_STEP = 1e-4


class KrigingGradients:
    """Kriging-mean derivatives of one objective and the constraints at a sample.

    Parameters
    ----------
    new_surrogate : callable
        ``new_surrogate() -> KrigingSurrogate``, unfitted (the driver's model options).
    theta_growth : float
        Keep the hyperparameters until the successful samples have grown by this fraction
        (0: optimize them at every fit).
    neighbours : int, optional
        Fit only this many successful samples, those nearest the point of interest (unit
        cube), with the hyperparameters optimized at every fit (warm-started from the last):
        a local model. None: every successful sample.

    Attributes
    ----------
    n_optimized : int or None
        Successful samples at the last hyperparameter optimization (None before the first).

    Examples
    --------
    >>> from omffd.opt.sample_set import SampleSet
    >>> from omffd.opt.surrogate import KrigingSurrogate
    >>> s = SampleSet(1, 1)
    >>> for x in np.linspace(0.0, 1.0, 9):  # f = x^2, c = 2 x
    ...     s.add([x], x**2, [2.0 * x], True, "evaluated", 0)
    >>> grads = KrigingGradients(lambda: KrigingSurrogate([0.0], [1.0], seed=0), 0.1)
    >>> df, dc = grads.at(s, 4)  # at x = 0.5
    >>> bool(abs(df[0] - 1.0) < 1e-3), bool(abs(dc[0, 0] - 2.0) < 1e-3)
    (True, True)
    """

    def __init__(self, new_surrogate, theta_growth, neighbours=None):
        self._new = new_surrogate
        self.theta_growth, self.neighbours = float(theta_growth), neighbours
        self._thetas = {}
        self.n_optimized = None

    def at(self, samples, i):
        """Return the kriging means' derivatives of the objective and constraints at sample `i`.

        Parameters
        ----------
        samples : SampleSet
            The run's samples (one objective); the models are fitted to the successful ones.
        i : int
            The sample (a negative index counts from the end).

        Returns
        -------
        df : (n_var,) ndarray
            Derivatives of the objective's kriging mean at ``samples.x[i]``.
        dc : (n_con, n_var) ndarray
            Those of each constraint's.
        """
        x = samples.x[i]
        sur, sur_c = self.models(samples, x)
        df = self.gradient(sur, x)[0]
        dc = self.gradient(sur_c, x) if sur_c is not None else np.zeros((0, x.size))
        return df, dc

    def models(self, samples, centre=None):
        """Fit the kriging of the objective and of the constraints to the successful samples.

        Parameters
        ----------
        samples : SampleSet
            The run's samples (one objective).
        centre : (n_var,) array_like, optional
            The point of interest (needed with ``neighbours``).

        Returns
        -------
        sur, sur_c : KrigingSurrogate
            The objective's model and the constraints' (None without constraints).
        """
        s = samples
        ok = s.success
        n = int(ok.sum())
        keep = self.n_optimized is not None and n < (1.0 + self.theta_growth) * self.n_optimized
        if self.neighbours is not None and n > self.neighbours:
            ok = self._nearest(s, ok, np.asarray(centre, dtype=float))
            keep = False
        sur = self._fit("f", s.x[ok], s.f[ok, :1], keep)
        sur_c = self._fit("c", s.x[ok], s.c[ok], keep) if s.n_con else None
        if not keep:
            self.n_optimized = n
        return sur, sur_c

    def _nearest(self, s, ok, centre):
        """Return the mask of the `neighbours` successful samples nearest `centre` (unit cube)."""
        sur = self._new()
        u = sur.to_unit(s.x) - sur.to_unit(centre[None])
        dist = np.where(ok, np.linalg.norm(u, axis=1), np.inf)
        near = np.zeros(ok.size, dtype=bool)
        near[np.argsort(dist, kind="stable")[: self.neighbours]] = True
        return near & ok

    def _fit(self, key, x, y, keep):
        sur = self._new()
        theta0 = self._thetas.get(key)
        sur.fit(x, y, theta0=theta0, optimize=not (keep and theta0 is not None))
        self._thetas[key] = sur.thetas
        return sur

    @staticmethod
    def gradient(sur, x):
        """Return the derivatives of the fitted means of `sur` at one point.

        Parameters
        ----------
        sur : KrigingSurrogate
            A fitted model (exact derivatives where it has them, else differences).
        x : (n_var,) ndarray
            The point, inside the bounds of `sur`.

        Returns
        -------
        (n_resp, n_var) ndarray
        """
        if sur.has_derivatives:
            return sur.predict_derivatives(x[None, :])[2][0]
        n, h = x.size, FD_STEP * (sur.upper - sur.lower)
        # per variable: offsets (in steps) and weights of a second-order difference, central
        # inside the bounds, one-sided (three points) next to a bound
        fwd, bwd = x - h < sur.lower, x + h > sur.upper
        offsets = np.where(fwd[:, None], [0.0, 1.0, 2.0],
                           np.where(bwd[:, None], [0.0, -1.0, -2.0], [-1.0, 0.0, 1.0]))
        weights = np.where(fwd[:, None], [-1.5, 2.0, -0.5],
                           np.where(bwd[:, None], [1.5, -2.0, 0.5], [-0.5, 0.0, 0.5]))
        pts = np.repeat(x[None, :], 3 * n, axis=0)
        k = np.repeat(np.arange(n), 3)
        pts[np.arange(3 * n), k] = np.clip(x[k] + offsets.ravel() * h[k], sur.lower[k],
                                           sur.upper[k])
        mean = sur.predict(pts)[0].reshape(n, 3, -1)
        return (np.einsum("kj,kjr->kr", weights, mean) / h[:, None]).T
