"""Ask/tell core of the surrogate-based optimization (Sec. V.A and Fig. 18 of the seed paper).

:class:`SurrogateOptimizer` holds the whole algorithm of
:class:`~omffd.opt.surrogate_driver.SurrogateDriver` as a plain object, without OpenMDAO: the
initial design (a Latin hypercube or the user's points), the kriging fits and the infill
search of each cycle (:class:`~omffd.opt.infill_cycle.InfillCycle`), the batches, the budget
and the convergence test, the history and the result. The caller evaluates the points:
``ask()`` returns the next batch, ``tell(X, F, C)`` hands their responses back. Every value is
in the optimizer's own space: the bounds given, every objective minimized.

The samples of an earlier run (:meth:`SurrogateOptimizer.resume`) are replayed: a point
proposed again is taken from them, not asked, so with the same seed and options the run
proposes and fits exactly what an uninterrupted run would.

Option ``gradient_polish`` ends the run with SLSQP on the model from the best feasible sample
(:class:`~omffd.opt.polish_phase.PolishPhase`; the model's derivatives or the kriging's): one
point per ask, each a sample (one cycle and history entry each, ``"phase": "polish"``),
replayed too.
"""

import logging
import os
import time

import numpy as np

from omffd.opt.driver_options import optimizer_options
from omffd.opt.infill_cycle import InfillCycle
from omffd.opt.initial_samples import latin_hypercube
from omffd.opt.optimizer_space import OptimizerSpace
from omffd.opt.polish_phase import PolishPhase
from omffd.opt.restart_pool import RestartPool
from omffd.opt.result import SurrogateResult
from omffd.opt.sample_outcome import SampleOutcome
from omffd.opt.sample_set import SampleSet

__all__ = ["SurrogateOptimizer"]

_logger = logging.getLogger(__name__)


class SurrogateOptimizer(SampleOutcome):
    """Kriging + EI/EHVI optimizer of 1 to 3 objectives under constraints, by ask and tell.

    Parameters
    ----------
    lower, upper : (n_var,) array_like
        Finite bounds of the design variables, ``lower < upper``.
    n_obj : int
        Number of objectives (1 to 3), all minimized.
    con_lower, con_upper : (n_con,) array_like, optional
        Feasible interval of each constraint (``-inf``/``inf`` for a one-sided one).
    initial_points : (m, n_var) array_like, optional
        The initial design instead of a Latin hypercube of ``n_initial`` points.
    variable_names, objective_names : list of str, optional
        Names in the Sobol tables, log lines and messages.
    label : str
        Text in front of the log lines.
    logger : logging.Logger, optional
        Where the cycle and significance lines go (default ``omffd.opt.surrogate_optimizer``;
        the driver passes its own).
    **options
        The options of :class:`~omffd.opt.surrogate_driver.SurrogateDriver`, same names and
        defaults, less the OpenMDAO-only ones (:data:`~omffd.opt.driver_options.DRIVER_ONLY`);
        ``ref_point`` is in this space. ``seed=None`` draws a seed from the operating
        system's entropy (attribute ``seed``, and the result's ``seed``).

    Attributes
    ----------
    samples : SampleSet
        Every sample so far: prior, replayed (``"restart"``) and told (``"evaluated"``).
    history : list of dict
        One entry per completed infill cycle (see :class:`SurrogateResult`).
    cycle : int
        The cycle of the last batch asked (0: the initial design).
    n_converged : int
        Consecutive cycles whose largest EI (EHVI) was below ``ei_tol``.
    converged, finished : bool
        Whether the EI criterion stopped the run; whether it ended (``ask`` returns nothing).
    front, surrogate : object
        The last infill search and its objective model (None before the first cycle).
    ref_point : (n_obj,) ndarray or None
        The hypervolume reference point (several objectives; from the samples if not given).
    seed : int
        The seed of the run.

    Examples
    --------
    >>> opt = SurrogateOptimizer([0.0, 0.0], [1.0, 1.0], n_initial=6, max_evaluations=10,
    ...                          infill_pop_size=8, infill_generations=4, sobol_samples=0,
    ...                          seed=0)
    >>> while not opt.finished:
    ...     X = opt.ask()
    ...     _ = opt.tell(X, np.sum((X - 0.3) ** 2, axis=1))
    >>> res = opt.result()
    >>> res.n_evaluations, bool(res.best_f < 0.01)
    (10, True)
    """

    def __init__(self, lower, upper, n_obj=1, con_lower=(), con_upper=(), *,
                 initial_points=None, variable_names=None, objective_names=None,
                 label="SurrogateOptimizer", logger=None, **options):
        self.space = space = OptimizerSpace(lower, upper, n_obj, con_lower, con_upper,
                                            variable_names, objective_names)
        lower, upper, n_con = space.lower, space.upper, space.n_con
        self.options = opts = optimizer_options(**options)
        if opts["seed"] is None:
            opts["seed"] = int.from_bytes(os.urandom(4), "little") >> 1
        self.seed, self.label, self._log = opts["seed"], label, logger or _logger
        self.ref_point = space.scaled_ref_point(opts["ref_point"])
        self._initial = None if initial_points is None else np.asarray(
            initial_points, dtype=float).reshape(-1, lower.size)
        self.samples, self.tol = SampleSet(lower.size, n_con, n_obj), 1e-9 * (upper - lower)
        self.history, self.cycle, self.n_converged = [], -1, 0
        self.converged = self.finished = False
        self.front = self.surrogate = None
        self._pool = RestartPool(SampleSet(lower.size, n_con, n_obj))
        self._infill = InfillCycle(self.space, opts)
        self.polish = PolishPhase(space, opts, label, self._log, self._infill.new_surrogate)
        self._queue, self._points = [], None  # the batch asked: RestartPool.queue's steps
        self._batch = None  # (t0, t1, timing, phase) of the cycle asked, for its history

    # ------------------------------------------------------------------ samples given
    def add_prior(self, X, F, C=None, ok=None, df=None, dc=None):
        """Add samples known beforehand (e.g. a coarser level's): not counted in the budget.

        Parameters
        ----------
        X, F, C, ok, df, dc
            As in :meth:`tell`.
        """
        for x, f, c, good, gf, gc in list(self.samples.rows(X, F, C, ok, df, dc)):
            self.samples.add(x, f, c, good, "prior", -1, df=gf, dc=gc)

    def resume(self, X, F, C=None, ok=None, df=None, dc=None):
        """Hand over the samples of an earlier run of the same problem, before the first ask.

        They count in the budget and are never asked again: the run replays the earlier one
        (same seed and options: the same proposals), taking each proposed point from them.

        Parameters
        ----------
        X, F, C, ok, df, dc
            As in :meth:`tell`, in the order they were evaluated.
        """
        if self.cycle >= 0:
            raise ValueError("`resume` must come before the first `ask`.")
        for x, f, c, good, gf, gc in list(self.samples.rows(X, F, C, ok, df, dc)):
            self._pool.samples.add(x, f, c, good, "restart", -1, df=gf, dc=gc)
        self._pool = RestartPool(self._pool.samples)

    # ------------------------------------------------------------------ ask / tell
    @property
    def n_pending(self):
        """Number of points asked and not told yet (int)."""
        return sum(1 for step in self._queue if step[0] == "evaluate")

    @property
    def n_resumed(self):
        """Number of samples handed over by :meth:`resume` (int)."""
        return self._pool.n_total

    @property
    def budget_used(self):
        """Samples counted in ``max_evaluations``: told and replayed ones (int)."""
        return int(np.sum(self.samples.source != "prior"))

    def ask(self, n=None):
        """Return the next points to evaluate: the initial design, then the infill batches.

        Parameters
        ----------
        n : int, optional
            Points of this infill batch (default ``batch_size``, or ``batch_schedule``'s).

        Returns
        -------
        (m, n_var) ndarray
            The points, to be told in this order; none (m = 0) when the run is finished
            (budget, ``max_cycles``, convergence, or no new infill point).
        """
        if self._queue:
            raise RuntimeError(f"Tell the {self.n_pending} points of the last ask first.")
        while not self.finished:
            points, replay = self._propose(n)
            if points is None:
                self._finish()
                break
            self._queue = (self._pool.queue(points, self.tol) if replay else
                           [("evaluate", j) for j in range(points.shape[0])])
            self._points = points
            todo = [step[1] for step in self._queue if step[0] == "evaluate"]
            self._advance()
            if todo:
                return points[todo]
        return np.zeros((0, self.samples.n_var))

    def tell(self, X, F, C=None, ok=None, df=None, dc=None):
        """Add the responses of evaluated points (those of the last ask, in its order).

        Parameters
        ----------
        X : (k, n_var) array_like
            The points.
        F : (k,) or (k, n_obj) array_like
            Their objectives (NaN if the evaluation failed).
        C : (k, n_con) array_like, optional
            Their constraints (may be omitted without constraints).
        ok : (k,) array_like of bool, optional
            Whether each evaluation succeeded (default: where the responses are finite).
        df : (k, n_obj, n_var) array_like, optional
            Objective gradients, stored with the samples.
        dc : (k, n_con, n_var) array_like, optional
            Constraint gradients, stored with the samples.

        Returns
        -------
        (k,) ndarray of int
            The sample index of each point.
        """
        idx = []
        for x, f, c, good, gf, gc in list(self.samples.rows(X, F, C, ok, df, dc)):
            if self._queue and self._queue[0][0] == "evaluate":
                self._queue.pop(0)
            self._record(x, f, c, good, "evaluated", gf, gc)
            idx.append(len(self.samples) - 1)
            self._advance()
        return np.array(idx, dtype=int)

    def _advance(self):
        """Add the replayed samples up to the next point to evaluate; close a full batch."""
        while self._queue and self._queue[0][0] != "evaluate":
            step = self._queue.pop(0)
            if step[0] == "flush":
                self._pool_rest()
            else:
                f, c, ok, df, dc = self._pool.take(step[2])
                self._record(self._points[step[1]], f, c, ok, "restart", df, dc)
        if not self._queue:
            self._close_batch()

    def _record(self, x, f, c, ok, source, df, dc):
        """Add a sample of the batch asked; a polish point's goes to the polish too."""
        self.samples.add(x, f, c, ok, source, max(self.cycle, 0), df=df, dc=dc)
        if self._batch is not None and self._batch[3] == "polish":
            self.polish.answer(self.samples)

    def _finish(self):
        self.polish.stop()
        self._pool_rest()
        self.finished = True

    def _pool_rest(self):
        for x, f, c, ok, df, dc in self._pool.take_rest():
            self.samples.add(x, f, c, ok, "restart", -1, df=df, dc=dc)

    # ------------------------------------------------------------------ the algorithm
    def _left(self):
        return max(0, self.options["max_evaluations"] - self.budget_used)

    def _propose(self, n):
        """Return ``(points, replay)`` of the next batch, ``(None, False)`` at the end."""
        opts, s, lay = self.options, self.samples, self.space
        if self.cycle < 0:
            self.cycle = 0
            doe = self._initial_design()
            match, pool = self._pool.match(doe, self.tol), self._pool
            if np.any(match < 0) and len(pool) > np.sum(match >= 0):
                # another design than the earlier run's (no seed): keep its samples, top up
                n_doe = max(0, doe.shape[0] - pool.n_total)
                self._pool_rest()
                todo = doe[~s.contains(doe, self.tol)]
                return todo[: min(n_doe, self._left())], False
            return doe[: self._left()], True
        if self._left() == 0 or (opts["max_cycles"] is not None
                                 and self.cycle >= opts["max_cycles"]):
            return None, False
        t0 = time.perf_counter()
        if self.polish.due(s, self.history, self._left(), now=self.converged):
            x = self.polish.next_point(s)
            if x is not None:
                self.cycle += 1
                self._batch = (t0, time.perf_counter(), self.polish.timing, "polish")
                return x[None], True
        if self.converged:  # and the polish (if any) has ended
            return None, False
        self.cycle += 1
        rng = np.random.default_rng([self.seed, len(s)])
        size, first = self._infill.batch(s)
        n = size if n is None else n
        if s.success.sum() < 3:  # too few to fit: random points, as many as a batch
            pts = lay.lower + rng.random((n, lay.n_var)) * (lay.upper - lay.lower)
            return pts[: self._left()], True
        if lay.n_obj > 1 and self.ref_point is None:
            self.ref_point = s.reference_point(*self._feasible_args())
        if n != opts["batch_size"] or first != opts["first_point"]:
            self._infill.options = dict(opts, batch_size=int(n), first_point=first)
        try:
            self.front, self.surrogate = self._infill.run(s, rng, self.ref_point)
        finally:
            self._infill.options = opts
        batch = self.front.x[: self._left()]
        if batch.shape[0] == 0:
            self._log.info("%s: no new infill point found; stopping", self.label)
            return None, False
        self._batch = (t0, time.perf_counter(), dict(self._infill.timing), "infill")
        return batch, True

    def _initial_design(self):
        opts, lay = self.options, self.space
        if self._initial is not None:
            return self._initial.copy()
        return latin_hypercube(lay.lower, lay.upper, opts["n_initial"], opts["doe_criterion"],
                               self.seed, n_default=0 if np.any(self.samples.source == "prior")
                               else 10 * lay.n_var)

    def _close_batch(self):
        """History entry and convergence test of a completed infill batch."""
        if self._batch is None:
            return
        (t0, t1, timing, phase), self._batch = self._batch, None
        opts, s, front = self.options, self.samples, self.front
        n, now = self.budget_used, time.perf_counter()
        max_ei = front.max_ei if phase == "infill" else np.nan
        entry = {"cycle": self.cycle, "phase": phase, "n_evaluations": n, "max_ei": max_ei,
                 "time": now - t0, "infill_time": 0.0, **timing,
                 "evaluation_time": now - t1 - (self.polish.answer_fit_time
                                                if phase == "polish" else 0.0)}
        if self.space.n_obj == 1:
            entry["best"] = self.best()
            what = f"best feasible {entry['best']:.10g}, " + (
                f"max EI {max_ei:.3g}" if phase == "infill" else "gradient polish")
        else:
            entry["hypervolume"], entry["n_pareto"] = self.best(), int(self.pareto().size)
            what = (f"hypervolume {entry['hypervolume']:.6g} ({entry['n_pareto']} on the "
                    f"front), max EHVI {front.max_ei:.3g}")
        self._log.info("%s cycle %d: %d/%d evaluations, %s (%.1f s)", self.label, self.cycle,
                       n, opts["max_evaluations"], what, entry["time"])
        self.history.append(entry)
        if phase == "polish":
            return
        self.polish.infill_done()
        # converged: the largest EI (EHVI) is small against the range (volume) sampled
        scale = max(float(np.prod(np.ptp(s.f[s.success], axis=0))), 1e-300)
        self.n_converged = self.n_converged + 1 if front.max_ei < opts["ei_tol"] * scale else 0
        if self.n_converged >= opts["n_converged"]:
            self.converged = True  # the polish (gradient_polish) may still run
            if not self.polish.enabled:
                self._finish()

    def result(self, layout=None, note="", n_gradients=None):
        """Return the result of the run, with the Sobol analysis of the last objective model.

        Parameters
        ----------
        layout : DriverLayout, optional
            An adapter's scaling and names of the values (default: this space, unscaled).
        note : str
            Appended to the message (e.g. what the model holds at the end).
        n_gradients : int, optional
            Gradient evaluations (default: the told and prior samples that have one).

        Returns
        -------
        SurrogateResult
        """
        lay, s = layout or self.space, self.samples
        sobol = self._infill.significance(s, self.surrogate)
        for name, sob in zip(lay.obj_names, sobol or []):
            self._log.info("%s significance of the design variables for %s (Sobol):\n%s",
                         self.label, name, sob.table())
        sobol = sobol[0] if sobol and lay.n_obj == 1 else sobol
        return SurrogateResult.from_samples(
            s, lay, self.front, self.ref_point, note=note, history=list(self.history),
            sobol=sobol, converged=self.converged,
            n_evaluations=int(np.sum(s.source == "evaluated")),
            n_gradients=int(np.sum(s.has_gradient & (s.source != "restart"))
                            if n_gradients is None else n_gradients),
            feasibility_tol=self.options["feasibility_tol"], seed=self.seed)
