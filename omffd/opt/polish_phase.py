"""When the surrogate optimization polishes its incumbent on the true model, and from where.

With one objective, the option ``gradient_polish`` reserves the end of the infill budget for
a gradient-based local optimization of the model itself
(:class:`~omffd.opt.gradient_polish.GradientPolish`: SLSQP on the model's values, bounds and
constraints exact) from the best feasible sample. Its derivatives (option
``polish_derivatives``) are the model's total derivatives (``"model"``, with the option
``gradients``) or those of the kriging means of the objective and the constraints, refitted
after every polish sample (``"kriging"``, :class:`~omffd.opt.kriging_gradients.KrigingGradients`:
no derivative of the model needed); ``"auto"`` takes the model's with ``gradients``, the
kriging's without. The rule, decided from the samples and the cycle history alone (a run that
replays its samples replays it):

- the polish starts once the evaluations left are at most ``gradient_polish`` times the infill
  budget (``max_evaluations`` less the initial design), or -- option ``polish_stall`` -- as
  soon as the best feasible value has not improved over that many consecutive infill cycles;
  it also starts when the infill search has converged (options ``ei_tol``, ``n_converged``),
  before the run ends;
- it starts from the best feasible sample, if no polish has started from it before (and, with
  the model's derivatives, if that sample has them);
- it asks one point at a time until SLSQP ends (converged, or a line search it cannot
  continue), an evaluation fails, or the budget is spent; each point is a sample (one
  function evaluation, and one gradient evaluation with the model's derivatives);
- after it has ended, at least one infill cycle runs before another polish may start (from a
  new best sample, e.g. one the infill found, or the polish's own end point with a fresh
  SLSQP Hessian); with the kriging's derivatives a polish that found a better sample is
  followed at once by a new one from it (SLSQP restarted with the refitted derivatives),
  and SLSQP also ends when it asks for a point within ``KRIGING_STEP_TOL`` (unit cube) of
  one it evaluated (its line search shrinking towards the last iterate: the derivatives
  are not accurate enough there).
"""

import logging
import time

import numpy as np

from omffd.opt.gradient_polish import GradientPolish
from omffd.opt.kriging_gradients import KrigingGradients
from omffd.opt.kriging_trust_polish import KrigingTrustPolish

__all__ = ["PolishPhase"]

_logger = logging.getLogger(__name__)

#: With the kriging's derivatives: SLSQP ends when it asks for a point this close (unit cube)
#: to one it has evaluated (see GradientPolish's ``step_tol``).
KRIGING_STEP_TOL = 1e-6


class PolishPhase:
    """The polish rule of one run and its current polish (SLSQP or trust region).

    Parameters
    ----------
    space : OptimizerSpace
        Bounds and constraint intervals (the optimizer's space).
    options : dict
        The optimizer's options (``gradient_polish``, ``polish_stall``, ``gradients``,
        ``polish_derivatives``, ``theta_growth``, ``feasibility_tol``, ``max_evaluations``).
    label : str
        Text in front of the log lines.
    logger : logging.Logger, optional
        Where the log lines go.
    new_surrogate : callable, optional
        ``new_surrogate() -> KrigingSurrogate`` (unfitted), the models of the kriging
        derivatives; needed when they are used.

    Raises
    ------
    ValueError
        If ``gradient_polish`` is on with several objectives, ``polish_derivatives`` is
        ``"model"`` without ``gradients``, or the kriging is needed without `new_surrogate`.

    Attributes
    ----------
    starts : list of int
        The sample index each polish started from, in order.
    polish : GradientPolish or KrigingTrustPolish or None
        The polish running (None between two).
    kriging : KrigingGradients or None
        The kriging models of the polish when it uses them (None: the model's derivatives,
        or no polish).
    timing : dict
        ``fit_time``: seconds the last polish point spent fitting the kriging models.
    answer_fit_time : float
        The part of it spent in the last :meth:`answer` (after the evaluation).

    Examples
    --------
    >>> from omffd.opt.optimizer_space import OptimizerSpace
    >>> from omffd.opt.sample_set import SampleSet
    >>> space = OptimizerSpace([0.0], [1.0], 1, [], [])
    >>> phase = PolishPhase(space, {"gradient_polish": 0.5, "polish_stall": None,
    ...                             "gradients": True, "feasibility_tol": 1e-6,
    ...                             "max_evaluations": 6})
    >>> s = SampleSet(1, 0)
    >>> for x in (0.1, 0.5, 0.9):
    ...     s.add([x], (x - 0.3) ** 2, [], True, "evaluated", 0, df=[2.0 * (x - 0.3)])
    >>> phase.due(s, [], n_left=3), phase.due(s, [], n_left=1)  # 3 infill evaluations
    (False, True)
    """

    def __init__(self, space, options, label="SurrogateOptimizer", logger=None,
                 new_surrogate=None):
        derivatives = options.get("polish_derivatives", "auto")
        if options["gradient_polish"] > 0 and space.n_obj != 1:
            raise ValueError("Option `gradient_polish` needs one objective, got "
                             f"{space.n_obj} objectives.")
        if derivatives == "model" and not options.get("gradients"):
            raise ValueError("Option `polish_derivatives='model'` needs `gradients=True`; "
                             "'kriging' or 'auto' polishes without the model's derivatives.")
        self.space, self.options, self.label = space, options, label
        self._log = logger or _logger
        self.starts, self.polish, self.timing = [], None, {"fit_time": 0.0}
        self.answer_fit_time = 0.0
        self.kriging, self.method = None, options.get("polish_method", "slsqp")
        if options["gradient_polish"] > 0 and (self.method == "trust_region" or (
                derivatives == "kriging" or (derivatives == "auto"
                                             and not options.get("gradients")))):
            if new_surrogate is None:
                raise ValueError("`new_surrogate` is needed for the kriging derivatives.")
            self.kriging = KrigingGradients(new_surrogate, options.get("theta_growth", 0.1),
                                            options.get("polish_neighbours"))
        self._wait = False  # a polish has ended: an infill cycle first

    @property
    def enabled(self):
        """Whether the option ``gradient_polish`` is on (bool)."""
        return self.options["gradient_polish"] > 0.0

    def infill_done(self):
        """Note that an infill cycle has completed (a new polish may start)."""
        self._wait = False

    def due(self, samples, history, n_left, now=False):
        """Whether the next point is a polish point (running, or a start is due).

        Parameters
        ----------
        samples : SampleSet
            The run's samples.
        history : list of dict
            The cycle history (entries with ``"phase": "polish"`` are the polish's).
        n_left : int
            Evaluations left in the budget.
        now : bool
            Start a polish whatever the budget left and the history (the infill search has
            converged).

        Returns
        -------
        bool
        """
        if self.polish is not None:
            return True
        if not self.enabled or self._wait or n_left <= 0:
            return False
        s, opts = samples, self.options
        i = self._start_index(s)
        if i is None:
            return False
        initial = int(np.sum((s.cycle == 0) & (s.source != "prior")))
        budget = max(opts["max_evaluations"] - initial, 1)
        if now or n_left <= opts["gradient_polish"] * budget:
            return True
        k = opts["polish_stall"]
        best = [h["best"] for h in history if h.get("phase") != "polish"]
        return k is not None and len(best) > k and not best[-1] < best[-k - 1]

    def _start_index(self, s):
        """Return the best feasible sample if it is no start yet (and has what is needed)."""
        lay = self.space
        i = s.incumbent(lay.con_lower, lay.con_upper, self.options["feasibility_tol"])
        if i is None or i in self.starts:
            return None
        if self.kriging is None and not (np.all(np.isfinite(s.df[i]))
                                         and np.all(np.isfinite(s.dc[i]))):
            return None
        if s.violation(lay.con_lower, lay.con_upper)[i] > self.options["feasibility_tol"]:
            return None
        return int(i)

    def next_point(self, samples):
        """Return the polish's next point, starting a polish if none runs; None: it ended.

        Parameters
        ----------
        samples : SampleSet
            The run's samples (the start and the objective scale come from them).

        Returns
        -------
        (n_var,) ndarray or None
        """
        s, lay = samples, self.space
        if self.polish is None:
            i = self._start_index(s)
            f = s.f[s.success, 0]
            scale = float(np.ptp(f)) if f.size > 1 and np.ptp(f) > 0 else 1.0
            if self.method == "trust_region":
                return self._start_trust_region(s, i, scale)
            self.polish = GradientPolish(s.x[i], (s.f[i, 0], s.c[i], *self._derivatives(s, i)),
                                         lay.lower, lay.upper, lay.con_lower, lay.con_upper,
                                         f_scale=scale,
                                         feasibility_tol=self.options["feasibility_tol"],
                                         step_tol=0.0 if self.kriging is None
                                         else KRIGING_STEP_TOL)
            self.starts.append(i)
            self._log.info("%s: gradient polish (SLSQP on the model, %s derivatives) from "
                           "sample %d, f = %.8g", self.label,
                           "the model's" if self.kriging is None else "kriging", i, s.f[i, 0])
        self.timing = {"fit_time": 0.0}
        x = self.polish.request()
        if x is None:
            self._end()
        return x

    def _start_trust_region(self, s, i, scale):
        lay = self.space

        def fit():  # the models at the current centre
            return self._timed(self.kriging.models, s, self.polish.best_x)

        self.polish = KrigingTrustPolish(
            s.x[i], s.f[i, 0], s.c[i], fit, lay.lower, lay.upper, lay.con_lower, lay.con_upper,
            f_scale=scale, delta0=self.options.get("polish_delta", 0.1),
            feasibility_tol=self.options["feasibility_tol"])
        self.starts.append(i)
        self._log.info("%s: trust-region polish (kriging means) from sample %d, f = %.8g",
                       self.label, i, s.f[i, 0])
        self.timing = {"fit_time": 0.0}
        x = self.polish.request()
        if x is None:
            self._end()
        return x

    def _timed(self, fn, *args):
        t0 = time.perf_counter()
        try:
            return fn(*args)
        finally:
            self.timing["fit_time"] += time.perf_counter() - t0

    def answer(self, samples):
        """Hand the last sample (the evaluation of the last point) to the polish.

        Parameters
        ----------
        samples : SampleSet
            The run's samples, the point asked last at the end (its derivatives, or those of
            the kriging refitted with it: see ``polish_derivatives``).
        """
        s, ok = samples, bool(samples.success[-1])
        self.answer_fit_time = 0.0
        if self.method == "trust_region":
            self.polish.answer(s.f[-1, 0], s.c[-1], ok)
            return
        t0 = time.perf_counter()
        df, dc = self._derivatives(s, len(s) - 1) if ok else (s.df[-1, 0], s.dc[-1])
        self.answer_fit_time = time.perf_counter() - t0 if self.kriging is not None else 0.0
        self.polish.answer(s.f[-1, 0], s.c[-1], df, dc, ok)

    def _derivatives(self, s, i):
        """Return the derivatives of sample `i` for the polish: df (n_var,), dc (n_con, n_var)."""
        if self.kriging is None:
            return s.df[i, 0], s.dc[i]
        t0 = time.perf_counter()
        try:
            return self.kriging.at(s, i)
        except (ValueError, np.linalg.LinAlgError) as exc:  # e.g. a singular correlation
            self._log.warning("%s: kriging derivatives failed at sample %d (%s); the polish "
                              "ends", self.label, i, exc)
            return None, None
        finally:
            self.timing["fit_time"] += time.perf_counter() - t0

    def stop(self):
        """End a running polish (the run has ended)."""
        if self.polish is not None:
            self.polish.stop()
            self._end()

    def _end(self):
        p = self.polish
        self._log.info("%s: gradient polish ended after %d evaluations (%s), best feasible "
                       "f = %.10g",
                       self.label, p.n_requested, p.message, p.best_f)
        # the model's derivatives: an infill cycle first; the kriging's: a new polish may
        # start at once from a better sample (fresh SLSQP, the derivatives refitted)
        self.polish, self._wait = None, self.kriging is None
