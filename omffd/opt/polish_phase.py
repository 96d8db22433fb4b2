"""When the surrogate optimization polishes its incumbent on the true model, and from where.

With the model's derivatives (option ``gradients``) and one objective, the option
``gradient_polish`` reserves the end of the infill budget for a gradient-based local
optimization of the model itself (:class:`~omffd.opt.gradient_polish.GradientPolish`: SLSQP
with the total derivatives, bounds and constraints exact) from the best feasible sample. The
rule, decided from the samples and the cycle history alone (a run that replays its samples
replays it):

- the polish starts once the evaluations left are at most ``gradient_polish`` times the infill
  budget (``max_evaluations`` less the initial design), or -- option ``polish_stall`` -- as
  soon as the best feasible value has not improved over that many consecutive infill cycles;
  it also starts when the infill search has converged (options ``ei_tol``, ``n_converged``),
  before the run ends;
- it starts from the best feasible sample, if that sample has derivatives and no polish has
  started from it before;
- it asks one point at a time until SLSQP ends (converged, or a line search it cannot
  continue), an evaluation fails, or the budget is spent; each point is a sample (one
  function and one gradient evaluation);
- after it has ended, at least one infill cycle runs before another polish may start (from a
  new best sample, e.g. one the infill found, or the polish's own end point with a fresh
  SLSQP Hessian).
"""

import logging

import numpy as np

from omffd.opt.gradient_polish import GradientPolish

__all__ = ["PolishPhase"]

_logger = logging.getLogger(__name__)


class PolishPhase:
    """The polish rule of one run and its current SLSQP.

    Parameters
    ----------
    space : OptimizerSpace
        Bounds and constraint intervals (the optimizer's space).
    options : dict
        The optimizer's options (``gradient_polish``, ``polish_stall``, ``gradients``,
        ``feasibility_tol``, ``max_evaluations``).

    Raises
    ------
    ValueError
        If ``gradient_polish`` is on without ``gradients`` or with several objectives.
    label : str
        Text in front of the log lines.
    logger : logging.Logger, optional
        Where the log lines go.

    Attributes
    ----------
    starts : list of int
        The sample index each polish started from, in order.
    polish : GradientPolish or None
        The polish running (None between two).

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

    def __init__(self, space, options, label="SurrogateOptimizer", logger=None):
        if options["gradient_polish"] > 0 and not (options.get("gradients")
                                                   and space.n_obj == 1):
            raise ValueError("Option `gradient_polish` needs `gradients=True` and one "
                             f"objective, got gradients={options.get('gradients')} and "
                             f"{space.n_obj} objectives.")
        self.space, self.options, self.label = space, options, label
        self._log = logger or _logger
        self.starts, self.polish = [], None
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
        """Return the best feasible sample if it has every derivative and is no start yet."""
        lay = self.space
        i = s.incumbent(lay.con_lower, lay.con_upper, self.options["feasibility_tol"])
        if i is None or i in self.starts or not (np.all(np.isfinite(s.df[i]))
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
            self.polish = GradientPolish(s.x[i], (s.f[i, 0], s.c[i], s.df[i, 0], s.dc[i]),
                                         lay.lower, lay.upper, lay.con_lower, lay.con_upper,
                                         f_scale=scale,
                                         feasibility_tol=self.options["feasibility_tol"])
            self.starts.append(i)
            self._log.info("%s: gradient polish (SLSQP on the model) from sample %d, "
                           "f = %.8g", self.label, i, s.f[i, 0])
        x = self.polish.request()
        if x is None:
            self._end()
        return x

    def answer(self, f, c, ok, df, dc):
        """Hand the evaluation of the last point to the polish (see GradientPolish.answer).

        Parameters
        ----------
        f : (1,) array_like
            The objective.
        c : (n_con,) array_like
            The constraints.
        ok : bool
            Whether the evaluation succeeded.
        df : (1, n_var) array_like
            The objective's derivatives (NaN: none).
        dc : (n_con, n_var) array_like
            The constraints' derivatives.
        """
        self.polish.answer(np.ravel(f)[0], c, np.asarray(df).reshape(-1), dc, ok)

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
        self.polish, self._wait = None, True
