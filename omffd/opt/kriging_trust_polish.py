"""Trust-region polish of the incumbent on the kriging means, one model evaluation per step.

Without the model's derivatives, the end of a surrogate run can still converge to a local
optimum the way a derivative-free trust-region method does, with the kriging as the local
model: :class:`KrigingTrustPolish` keeps a centre (the best feasible point so far) and a
half-width ``delta`` (unit cube of the bounds); each step minimizes the kriging mean of the
objective under the kriging means of the constraints (their feasible intervals, no margin)
inside the box ``centre +- delta`` and the bounds (the constraint models shifted by their
error at the centre, so that they match its true values), by SLSQP on the models (their exact
derivatives where they have them; bounds reached exactly), and asks for that one point. Its
true value decides the step, as in any trust region (Conn, Gould and Toint, *Trust-Region
Methods*, 2000, Ch. 6): the ratio ``rho`` of the actual to the predicted decrease; a feasible
point with ``rho >= 0.25`` becomes the centre, ``rho >= 0.75`` on the box's edge doubles
``delta``; an infeasible point or ``rho < 0.25`` sets it to half the step taken (in the
largest coordinate; at most half of ``delta``). The models are refitted to every
sample before each step (the caller's ``fit``), so a rejected point corrects them where the
next step is sought. The polish ends when ``delta`` falls below ``delta_min``, when the models
predict no decrease (relative ``1e-12`` of the objective scale) from the centre, or when the
caller stops it.

Every step is decided by the samples (a deterministic SLSQP from the centre on models fitted
to them), so a run that replays its samples replays the polish.
"""

import numpy as np
from scipy.optimize import minimize

from omffd._messages import plain
from omffd.opt.gradient_polish import polish_box
from omffd.opt.kriging_gradients import KrigingGradients

__all__ = ["KrigingTrustPolish"]


class KrigingTrustPolish:
    """Trust-region steps on the kriging means from one start, by :meth:`request` / :meth:`answer`.

    Parameters
    ----------
    x0 : (n_var,) array_like
        The start (the best feasible sample), inside the bounds.
    f0 : float
        Its objective.
    c0 : (n_con,) array_like
        Its constraints.
    fit : callable
        ``fit() -> (sur, sur_c)``: the objective's and the constraints' kriging models fitted
        to every sample so far (``sur_c`` None without constraints).
    lower, upper : (n_var,) array_like
        Bounds, ``lower < upper``.
    con_lower, con_upper : (n_con,) array_like
        Feasible interval of each constraint.
    f_scale : float
        Positive scale of the objective (e.g. the range of the sampled values).
    delta0, delta_min : float
        First and smallest half-width of the box (unit cube).
    feasibility_tol : float
        Constraint violation accepted as feasible.

    Attributes
    ----------
    delta : float
        The half-width now.
    message : str
        Why it ended ("" while it runs).
    n_requested : int
        Points requested so far.
    best_x, best_f : (n_var,) ndarray, float
        The centre and its objective.

    Examples
    --------
    >>> from omffd.opt.surrogate import KrigingSurrogate
    >>> X = list(np.random.default_rng(0).random((12, 2)))
    >>> def fit():  # the models of f = |x - (0.7, 0.2)|^2 over the points so far
    ...     x = np.array(X)
    ...     return KrigingSurrogate([0, 0], [1, 1], seed=0).fit(
    ...         x, np.sum((x - [0.7, 0.2]) ** 2, axis=1)), None
    >>> f = [float(np.sum((x - [0.7, 0.2]) ** 2)) for x in X]
    >>> polish = KrigingTrustPolish(X[int(np.argmin(f))], min(f), [], fit, [0, 0], [1, 1],
    ...                             f_scale=1.0)
    >>> while (x := polish.request()) is not None:
    ...     X.append(x)
    ...     polish.answer(float(np.sum((x - [0.7, 0.2]) ** 2)), [])
    >>> round(min(f), 4), bool(polish.best_f < 1e-6), polish.n_requested, polish.message
    (0.0015, True, 7, 'trust region below delta_min')
    """

    def __init__(self, x0, f0, c0, fit, lower, upper, con_lower=(), con_upper=(), f_scale=1.0,
                 delta0=0.1, delta_min=1e-6, feasibility_tol=1e-6):
        self.lower, self.upper, self._span = polish_box(lower, upper, f_scale)
        if not 0 < delta_min <= delta0:
            raise ValueError(f"`delta_min` must lie in (0, delta0], got {plain(delta_min)} "
                             f"and delta0={plain(delta0)}.")
        self.con_lower = np.asarray(con_lower, dtype=float).reshape(-1)
        self.con_upper = np.asarray(con_upper, dtype=float).reshape(-1)
        self._fit, self.f_scale, self.feasibility_tol = fit, float(f_scale), float(feasibility_tol)
        self.best_x = np.asarray(x0, dtype=float).reshape(self.lower.size).copy()
        self.best_f, self.best_c = float(f0), np.asarray(c0, dtype=float).reshape(-1)
        self.delta, self.delta_min = float(delta0), float(delta_min)
        self.message, self.n_requested = "", 0
        self._pending = None  # (u, predicted decrease, step on the box's edge)

    @property
    def running(self):
        """Whether the polish has not ended (bool)."""
        return not self.message

    def request(self):
        """Return the next point to evaluate, or None once the polish has ended.

        Returns
        -------
        (n_var,) ndarray or None
        """
        if self._pending is not None:
            raise RuntimeError("`request` before the `answer` of the last point.")
        while self.running:
            if self.delta < self.delta_min:
                self.message = "trust region below delta_min"
                break
            step = self._step(*self._fit())
            if step is not None:
                self._pending = step
                self.n_requested += 1
                return self._to_design(step[0])
        return None

    def answer(self, f, c=(), ok=True):
        """Hand back the evaluation of the last requested point.

        Parameters
        ----------
        f : float
            Its objective.
        c : (n_con,) array_like
            Its constraints.
        ok : bool
            Whether the evaluation succeeded (a failure shrinks the box).
        """
        if self._pending is None:
            raise RuntimeError("`answer` without a pending `request`.")
        (u, predicted, edge), self._pending = self._pending, None
        c = np.asarray(c, dtype=float).reshape(-1)
        feasible = ok and np.isfinite(f) and c.size == self.con_lower.size and bool(np.all(
            (c >= self.con_lower - self.feasibility_tol)
            & (c <= self.con_upper + self.feasibility_tol)))
        rho = (self.best_f - f) / predicted if feasible else -np.inf
        if rho >= 0.25:
            self.best_x, self.best_f, self.best_c = self._to_design(u), float(f), c
        if rho >= 0.75 and edge:
            self.delta *= 2.0
        elif rho < 0.25:  # half the step taken (or of the box, the smaller)
            step = np.abs(u - (self.best_x - self.lower) / self._span).max()
            self.delta = 0.5 * min(self.delta, max(step, self.delta_min))

    def stop(self):
        """End the polish now (a pending request is dropped)."""
        self._pending = None
        self.message = self.message or "stopped"

    def _to_design(self, u):
        x = self.lower + u * self._span
        return np.where(u <= 1e-12, self.lower, np.where(u >= 1.0 - 1e-12, self.upper, x))

    def _step(self, sur, sur_c):
        """Minimize the models in the box; return ``(u, decrease, on edge)``, or None."""
        u0 = (self.best_x - self.lower) / self._span
        lo, hi = np.maximum(u0 - self.delta, 0.0), np.minimum(u0 + self.delta, 1.0)
        f0 = float(sur.predict(self.best_x[None])[0][0, 0])
        scale = self.f_scale

        def values(u):
            x = self._to_design(np.clip(u, 0.0, 1.0))
            return x, sur.predict(x[None])[0][0, 0]

        def objective(u):
            return (values(u)[1] - f0) / scale

        def gradient(u):
            return KrigingGradients.gradient(sur, values(u)[0])[0] * self._span / scale

        cons = []
        if sur_c is not None:
            lo_c, hi_c = np.isfinite(self.con_lower), np.isfinite(self.con_upper)
            # the constraint models shifted to the centre's true values (zero-order match)
            shift = self.best_c - sur_c.predict(self.best_x[None])[0][0]

            def con(u):
                c = sur_c.predict(values(u)[0][None])[0][0] + shift
                return np.concatenate([c[lo_c] - self.con_lower[lo_c],
                                       self.con_upper[hi_c] - c[hi_c]])

            def con_jac(u):
                dc = KrigingGradients.gradient(sur_c, values(u)[0]) * self._span
                return np.vstack([dc[lo_c], -dc[hi_c]])

            cons = [{"type": "ineq", "fun": con, "jac": con_jac}]
        with np.errstate(all="ignore"):
            res = minimize(objective, u0, jac=gradient, method="SLSQP",
                           bounds=list(zip(lo, hi)), constraints=cons,
                           options={"maxiter": 200, "ftol": 1e-14})
        u = np.clip(res.x, lo, hi)
        decrease = -scale * objective(u)  # the models' own: from their value at the centre
        if cons and np.any(con(u) < -self.feasibility_tol):
            self.delta *= 0.5  # no predicted-feasible point in the box: a smaller one
            return None
        if not decrease > 1e-12 * scale:
            self.message = "no predicted decrease"
            return None
        edge = bool(np.any((np.abs(u - lo) < 1e-9) & (lo > 0.0))
                    or np.any((np.abs(u - hi) < 1e-9) & (hi < 1.0)))
        return u, decrease, edge
