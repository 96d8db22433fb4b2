"""Gradient-based polish of the incumbent on the true model, point by point (SLSQP, ask/tell).

Once the kriging search has found the basin of the best design, a gradient-based local
optimization of the model itself converges faster than more infill points: SciPy's SLSQP with
the model's total derivatives, the bounds and the constraints met exactly at the end.
:class:`GradientPolish` runs ``scipy.optimize.minimize(method="SLSQP")`` in a worker thread
whose objective and constraint callbacks block until the caller has evaluated the point they
ask for: :meth:`GradientPolish.request` returns the next point (None once SLSQP has ended),
:meth:`GradientPolish.answer` hands its value, constraints and derivatives back. Every point
SLSQP needs is thus an ordinary sample of the caller (the
:class:`~omffd.opt.surrogate_optimizer.SurrogateOptimizer` asks it and records it), one
function and one gradient evaluation each; the values and derivatives at a point are
evaluated once, whatever callbacks ask for them. SLSQP is deterministic: the same start and the
same answers give the same requests, so a run that replays its samples replays the polish.

SLSQP works in the unit cube of the design space, on the objective less its value at the start
divided by `f_scale`; its tolerance ``ftol`` is 1e-12 of that scale, so in practice the
polish ends on SLSQP's own convergence or when the caller stops it. A failed evaluation, a
non-finite value or a missing derivative ends the polish (SLSQP has no use for them): the
caller goes on with its own search. A polish left in the middle (the caller stops asking, an
exception) keeps its worker waiting; it is a daemon thread, which does not keep the
interpreter alive, and :meth:`GradientPolish.stop` ends it.
"""

import queue
import threading

import numpy as np
from scipy.optimize import minimize

from omffd._messages import plain

__all__ = ["GradientPolish"]

#: SLSQP's ``ftol``, relative to the objective scale.
FTOL = 1e-12


class _Stop(Exception):
    """Raised in the worker thread's callbacks to end SLSQP."""


def polish_box(lower, upper, f_scale):
    """Check the bounds and the objective scale of a polish (this one's and the trust region's).

    Parameters
    ----------
    lower, upper : (n_var,) array_like
        Bounds of the design variables.
    f_scale : float
        Scale of the objective.

    Returns
    -------
    lower, upper, span : (n_var,) ndarray
        The bounds as float arrays and ``upper - lower``.

    Raises
    ------
    ValueError
        Naming `lower` and `upper` unless every lower bound is below its upper one, naming
        `f_scale` unless it is a positive number.
    """
    lower = np.asarray(lower, dtype=float).reshape(-1)
    upper = np.asarray(upper, dtype=float).reshape(-1)
    span = upper - lower
    if not np.all(span > 0):
        raise ValueError(f"`lower` must be below `upper`, got {plain(lower)} and "
                         f"{plain(upper)}.")
    if not (np.isfinite(f_scale) and f_scale > 0):
        raise ValueError(f"`f_scale` must be a positive number, got {plain(f_scale)}.")
    return lower, upper, span


class GradientPolish:
    """SLSQP on the true model from one start, fed by :meth:`request` and :meth:`answer`.

    Parameters
    ----------
    x0 : (n_var,) array_like
        The start (a sample), inside the bounds.
    start : tuple
        ``(f, c, df, dc)`` at `x0`: the objective (float), the constraints (n_con,), their
        derivatives (n_var,) and (n_con, n_var); the start is not asked again.
    lower, upper : (n_var,) array_like
        Bounds of the design variables, ``lower < upper``.
    con_lower, con_upper : (n_con,) array_like
        Feasible interval of each constraint (``-inf``/``inf`` for a one-sided one).
    f_scale : float
        Positive scale of the objective (e.g. the range of the sampled values).
    max_iter : int
        SLSQP iterations at most.
    feasibility_tol : float
        Constraint violation accepted for ``best_x``.
    step_tol : float
        End SLSQP (message "step below step_tol") when it asks for a point closer than this
        (Euclidean, unit cube of the bounds) to one it has evaluated: with inexact derivatives
        its line search otherwise shrinks its step towards the last iterate, one sample per
        step. 0: never.

    Attributes
    ----------
    message : str
        How SLSQP ended ("" while it runs); "stopped" after :meth:`stop`, "failed
        evaluation" after an answer it cannot use.
    n_requested : int
        Points requested so far.
    best_x, best_f : (n_var,) ndarray, float
        The best feasible point answered so far (the start if none is better) and its value.

    Examples
    --------
    >>> def model(x):  # (x0 - 2)^2 + (x1 - 2)^2 with x0 + x1 <= 3
    ...     return np.sum((x - 2.0) ** 2), [x.sum()], 2.0 * (x - 2.0), [[1.0, 1.0]]
    >>> x0 = np.zeros(2)
    >>> polish = GradientPolish(x0, model(x0), [0.0, 0.0], [1.8, 1.8], [-np.inf], [3.0],
    ...                         f_scale=8.0)
    >>> while (x := polish.request()) is not None:
    ...     polish.answer(*model(x))
    >>> np.round(polish.best_x, 8).tolist(), polish.message
    ([1.5, 1.5], 'Optimization terminated successfully')
    """

    def __init__(self, x0, start, lower, upper, con_lower=(), con_upper=(), f_scale=1.0,
                 max_iter=1000, feasibility_tol=1e-9, step_tol=0.0):
        self.lower, self.upper, self._span = polish_box(lower, upper, f_scale)
        self.con_lower = np.asarray(con_lower, dtype=float).reshape(-1)
        self.con_upper = np.asarray(con_upper, dtype=float).reshape(-1)
        x0 = np.asarray(x0, dtype=float).reshape(self.lower.size)
        self.feasibility_tol, self.step_tol = float(feasibility_tol), float(step_tol)
        self.f_scale, self.f0 = float(f_scale), float(start[0])
        self._u0 = np.clip((x0 - self.lower) / self._span, 0.0, 1.0)
        self._memo = {}
        self.best_x, self.best_f = x0.copy(), self.f0  # the start, whether feasible or not
        good = self._store(self._u0, *start)
        self.message, self.n_requested = ("" if good else "failed evaluation"), 0
        self._requests, self._answers = queue.Queue(), queue.Queue()
        self._pending = None
        self._thread = None
        if good:
            self._thread = threading.Thread(target=self._work, args=(int(max_iter),),
                                            daemon=True)
            self._thread.start()

    # ------------------------------------------------------------------ caller's side
    def request(self):
        """Return the next point SLSQP needs, or None once it has ended.

        Returns
        -------
        (n_var,) ndarray or None
            The point, in the design space (bounds reached exactly).
        """
        if self._thread is None:
            return None
        kind, x = self._requests.get()
        if kind == "point":
            self._pending = x
            self.n_requested += 1
            return x.copy()
        self._thread.join()
        self._thread = None
        return None

    def answer(self, f, c=(), df=None, dc=None, ok=True):
        """Hand back the evaluation of the last requested point.

        Parameters
        ----------
        f : float
            The objective.
        c : (n_con,) array_like
            The constraints.
        df : (n_var,) array_like
            The objective's derivatives.
        dc : (n_con, n_var) array_like
            The constraints' derivatives.
        ok : bool
            Whether the evaluation succeeded (a failure ends the polish).
        """
        if self._pending is None:
            raise RuntimeError("`answer` without a pending `request`.")
        self._pending = None
        self._answers.put((f, c, df, dc, ok))

    def stop(self):
        """End SLSQP now (e.g. the budget is spent); a pending request is dropped."""
        if self._thread is None:
            return
        if self._pending is not None:
            self._pending = None
            self._answers.put(None)
        while True:  # the worker asks again or ends once it sees the stop
            kind, _ = self._requests.get()
            if kind == "done":
                break
            self._answers.put(None)
        self._thread.join()
        self._thread = None
        self.message = self.message or "stopped"

    @property
    def running(self):
        """Whether SLSQP has not ended yet (bool)."""
        return self._thread is not None

    # ------------------------------------------------------------------ worker's side
    def _store(self, u, f, c, df, dc, ok=True):
        """Memoize the scaled value, constraints and gradients at `u`; False if unusable."""
        n, m = self.lower.size, self.con_lower.size
        vals = [np.asarray(v, dtype=float) for v in (f, c, np.nan if df is None else df,
                                                       np.nan if dc is None else dc)]
        if not ok or vals[0].size != 1 or vals[1].size != m or vals[2].size != n or (
                vals[3].size != m * n) or not all(np.all(np.isfinite(v)) for v in vals):
            return False
        f, c, df, dc = vals[0].item(), vals[1].reshape(m), vals[2].reshape(n), vals[3].reshape(
            m, n)
        lo, hi = np.isfinite(self.con_lower), np.isfinite(self.con_upper)
        g = np.concatenate([c[lo] - self.con_lower[lo], self.con_upper[hi] - c[hi]])
        dg = np.vstack([dc[lo], -dc[hi]]) * self._span
        self._memo[u.tobytes()] = ((f - self.f0) / self.f_scale, df * self._span / self.f_scale,
                                   g, dg.reshape(g.size, n))
        if np.all(g >= -self.feasibility_tol) and f < self.best_f:
            self.best_x, self.best_f = self._to_design(u), f
        return True

    def _to_design(self, u):
        x = self.lower + u * self._span
        return np.where(u <= 0.0, self.lower, np.where(u >= 1.0, self.upper, x))

    def _at(self, u):
        u = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
        key = u.tobytes()
        if key not in self._memo:
            if self.step_tol > 0 and min(np.linalg.norm(u - np.frombuffer(k)) for k in
                                         self._memo) < self.step_tol:
                self.message = "step below step_tol"
                raise _Stop(self.message)
            self._requests.put(("point", self._to_design(u)))
            ans = self._answers.get()
            if ans is None:
                raise _Stop("stopped")
            if not self._store(u, *ans):
                self.message = "failed evaluation"
                raise _Stop(self.message)
        return self._memo[key]

    def _work(self, max_iter):
        """Run SLSQP (the worker thread) until it ends or a callback raises _Stop."""
        n_g = self._memo[self._u0.tobytes()][2].size
        cons = ([{"type": "ineq", "fun": lambda u: self._at(u)[2],
                  "jac": lambda u: self._at(u)[3]}] if n_g else [])
        try:
            with np.errstate(all="ignore"):
                res = minimize(lambda u: self._at(u)[0], self._u0, jac=lambda u: self._at(u)[1],
                               method="SLSQP", bounds=[(0.0, 1.0)] * self._u0.size,
                               constraints=cons, options={"maxiter": max_iter, "ftol": FTOL})
            self.message = str(res.message)
        except _Stop:
            pass
        except Exception as exc:  # noqa: BLE001 - SLSQP's own failure ends the polish
            self.message = f"SLSQP raised {type(exc).__name__}: {exc}"
        finally:
            self._requests.put(("done", None))
