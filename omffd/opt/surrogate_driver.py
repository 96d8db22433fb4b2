"""Kriging-based OpenMDAO driver with multi-objective infill (Sec. V.A, Fig. 18, seed paper).

The algorithm is :class:`~omffd.opt.surrogate_optimizer.SurrogateOptimizer`'s (ask and tell,
no OpenMDAO); this driver adapts it to an OpenMDAO model: it asks for each batch, evaluates
its points (in parallel over models, see
:class:`~omffd.opt.parallel_evaluation.ParallelEvaluation`) and tells the responses
back. The optimizer samples the design space by Latin hypercube, fits one kriging model to each
objective and to each constraint, and adds batches of points found by NSGA-II over (minimize
the predicted objective, maximize the expected improvement) -- for two or three objectives
(minimize the predicted objectives, maximize the expected hypervolume improvement) -- until an
evaluation budget or a convergence criterion. Every evaluation is an ordinary OpenMDAO case:
it goes through the driver's recorders with a success flag. Evaluations that raise
:class:`openmdao.core.analysis_error.AnalysisError` or return NaN are recorded as failed,
excluded from the models, and a ball around them is excluded from the infill search.

Restart: ``restart_from`` names the recorder file(s) of earlier runs of the same problem; their
driver cases are read back and never re-evaluated, the run replays the earlier one (with the
same seed and options it proposes, fits and records exactly what an uninterrupted run would)
and records into its own recorder file. OpenMDAO truncates a recorder file when a new problem
opens it, so the recorder of the restarted run must be a *different* file -- the driver refuses
to run otherwise.

At the end the model is left at the best design (option ``final_state``): the inputs and
outputs copied when it was evaluated are put back, so ``prob.get_val(...)`` gives the optimum
without a new evaluation. A run that finds no feasible design reports failure.
"""

import logging
import traceback

import numpy as np
from openmdao.core.analysis_error import AnalysisError
from openmdao.core.driver import Driver, RecordingDebugging
from openmdao.utils.record_util import create_local_meta

import omffd._openmdao  # noqa: F401  (OpenMDAO serial, with a warning, if mpi4py is broken)
from omffd.opt._openmdao import driver_metadata, recorder_paths
from omffd.opt.driver_layout import DriverLayout
from omffd.opt.driver_options import OPTIMIZER_OPTIONS, declare_driver_options
from omffd.opt.gradient_evaluation import GradientEvaluation
from omffd.opt.initial_samples import add_prior_samples, add_restart_samples, initial_case_points
from omffd.opt.model_state import ModelState
from omffd.opt.parallel_evaluation import ParallelEvaluation
from omffd.opt.progress_bar import ProgressBar
from omffd.opt.sample_set import INTERRUPTED, SampleSet
from omffd.opt.surrogate_optimizer import SurrogateOptimizer

__all__ = ["SurrogateDriver"]

_logger = logging.getLogger(__name__)

_STATE_BUDGET = 256 * 2**20  # bytes of model-state copies kept for final_state="restore"


class _Run:
    """The state of one ``run``: the layout, the optimizer, the model copies, the bar."""

    def __init__(self, layout, optimizer, bar):
        self.layout, self.optimizer, self.bar = layout, optimizer, bar
        self.states = {}  # sample index -> ModelState, for final_state="restore"
        self.n_gradients = 0  # gradients of this run: evaluated (by any rank) and prior


class SurrogateDriver(GradientEvaluation, ParallelEvaluation, Driver):
    """Surrogate-based (kriging + EI/EHVI) optimizer of 1 to 3 objectives under constraints.

    Parameters
    ----------
    **kwargs : dict
        Options of the driver (see ``options``).

    Attributes
    ----------
    optimization_result : SurrogateResult or None
        The result of the last ``run_driver``: best feasible design or Pareto front, all
        samples, last predicted front.

    Examples
    --------
    >>> import openmdao.api as om
    >>> from omffd.opt.analytic_comp import AnalyticComp
    >>> prob = om.Problem(reports=False)
    >>> comp = AnalyticComp(func=lambda x: np.sum((x - 0.3) ** 2, axis=1), n_var=2)
    >>> _ = prob.model.add_subsystem("c", comp, promotes=["*"])
    >>> prob.model.add_design_var("x", lower=0.0, upper=1.0)
    >>> prob.model.add_objective("f")
    >>> prob.driver = SurrogateDriver(n_initial=6, max_evaluations=10, infill_pop_size=8,
    ...                               infill_generations=4, sobol_samples=0, seed=0,
    ...                               progress=False)
    >>> _ = prob.setup()
    >>> prob.run_driver().success, prob.driver.optimization_result.n_evaluations
    (True, 10)
    >>> bool(prob.get_val("f")[0] < 0.01)  # the minimum 0 at x = (0.3, 0.3)
    True
    """

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for key in ("optimization", "inequality_constraints", "equality_constraints",
                    "two_sided_constraints", "multiple_objectives"):
            self.supports[key] = True
        for key in ("integer_design_vars", "linear_constraints", "gradients",
                    "simultaneous_derivatives", "active_set", "distributed_design_vars"):
            self.supports[key] = False
        self.supports._read_only = True
        self.optimization_result = None
        self._run_state = None
        self._case_meta = {"success": 1, "msg": ""}

    def _declare_options(self):
        super()._declare_options()  # procs_per_model, evaluation_comm (parallel batches)
        declare_driver_options(self.options)

    def _get_name(self):
        return "SurrogateDriver"

    def _get_recorder_metadata(self, case_name):
        meta = create_local_meta(case_name)
        meta.update(self._case_meta)
        return meta

    # ------------------------------------------------------------------ evaluation
    def _set_design(self, xs):
        """Set the scaled design point `xs` into the model (the driver's own unscaling)."""
        lay = self._run_state.layout
        x = lay.to_model("design_var", np.asarray(xs, dtype=float))
        for name, meta in driver_metadata(self, "design_var").items():
            self._set_design_var(name, x[lay.slices[name]], units=meta.get("units"))

    def _evaluate(self, xs):
        """Run the model at scaled point `xs`; return scaled ``(f, c, success, gradient)``.

        ``gradient`` is ``(df, dc)``, the scaled total derivatives (option ``gradients``), or
        None: not asked for, the run failed, or the derivatives raised an AnalysisError.
        """
        lay = self._run_state.layout
        self._set_design(xs)
        self._case_meta = {"success": 1, "msg": ""}
        grad = None
        with RecordingDebugging(self._get_name(), self.iter_count, self):
            try:
                self._run_solve_nonlinear()
                ok, msg = True, ""
            except AnalysisError:
                ok, msg = False, traceback.format_exc()
            except BaseException as exc:  # KeyboardInterrupt, ...: recorded as no result
                self._case_meta = {"success": 0, "msg": f"{INTERRUPTED} ({type(exc).__name__})"}
                raise
            f, c = np.full(lay.n_obj, np.nan), np.full(lay.n_con, np.nan)
            if ok:
                objs = self.get_objective_values()
                f = np.array([np.ravel(objs[n])[0] for n in lay.obj_names], dtype=float)
                cons = self.get_constraint_values()
                c = (np.concatenate([np.ravel(cons[n]) for n in lay.con_names])
                     if lay.n_con else np.zeros(0))
                if not (np.all(np.isfinite(f)) and np.all(np.isfinite(c))):
                    ok, msg = False, "non-finite objective or constraint"
            if ok and self.options["gradients"]:
                grad = self._totals()
            self._case_meta = {"success": int(ok), "msg": msg}
        if grad is not None and not self.recording_options["record_derivatives"]:
            self.record_derivatives()  # with the case's iteration coordinate: case.derivatives
        self.iter_count += 1
        if not ok:
            _logger.warning("%s: evaluation %d failed (%s)", self.msginfo, self.iter_count,
                            msg.strip().splitlines()[-1] if msg else "")
        return f, c, ok, grad

    def _add_result(self, xs, f, c, ok, grad=None):
        """Tell the optimizer one evaluated sample (with its gradient); return its index."""
        run = self._run_state
        df, dc = (None, None) if grad is None else (grad[0][None], grad[1][None])
        run.n_gradients += grad is not None
        i = int(run.optimizer.tell(xs[None], f[None], c[None], [ok], df=df, dc=dc)[0])
        if ok and self.options["final_state"] == "restore":
            self._keep_state(i)
        run.bar.update(1, self._postfix())
        return i

    def _keep_state(self, i):
        """Copy the model state of sample `i` if it is on the front; drop dominated copies.

        One objective: one copy, of the best design. Several: a copy per Pareto design while
        they fit in ``_STATE_BUDGET`` bytes, else only the compromise's.
        """
        run = self._run_state
        front = set(run.optimizer.pareto().tolist())
        run.states = {j: st for j, st in run.states.items() if j in front}
        if i not in front:
            return
        state = ModelState(self._problem().model)
        used = sum(st.nbytes for st in run.states.values()) + state.nbytes
        if used > _STATE_BUDGET:
            if run.optimizer.incumbent() != i:
                return
            run.states = {}
        run.states[i] = state

    def _incumbent_index(self):
        return self._run_state.optimizer.incumbent()

    def _postfix(self):
        grads = (f", {self._run_state.n_gradients} gradients" if self.options["gradients"]
                 else "")
        return self._best_text() + grads

    def _best_text(self):
        opt, lay = self._run_state.optimizer, self._run_state.layout
        best = opt.best()
        if lay.n_obj > 1:
            n = opt.pareto().size
            return f"HV={best:.6g}, {n} on the front" if opt.ref_point is not None else (
                f"{n} on the front")
        if not np.isfinite(best):
            return "no feasible design yet"
        value = float(lay.to_model("objective", best)[0])
        return f"best {lay.obj_names[0]}={value:.6g}"

    def _label(self):
        return self.options["progress_label"] or self._get_name()

    # ------------------------------------------------------------------ run
    def _optimizer(self, lay):
        """Return a new SurrogateOptimizer for this run, with the prior and restarted samples."""
        opts = self.options
        core = {k: opts[k] for k in OPTIMIZER_OPTIONS}
        core["ref_point"] = lay.scaled_ref_point(opts["ref_point"])
        core["seed"] = self._run_seed(opts["seed"])
        initial = (None if opts["initial_cases"] is None else
                   initial_case_points(lay, opts["initial_cases"], self.msginfo))
        if initial is None and opts["n_initial"] is None and opts["prior_samples"] is not None:
            core["n_initial"] = 0
        opt = SurrogateOptimizer(lay.lower, lay.upper, lay.n_obj, lay.con_lower, lay.con_upper,
                                 initial_points=initial, variable_names=lay.variable_names(),
                                 objective_names=lay.obj_names, label=self._label(),
                                 logger=_logger, **core)
        for key, add in (("prior_samples", add_prior_samples),
                         ("restart_from", add_restart_samples)):
            if opts[key] is None:
                continue
            s = SampleSet(lay.n_var, lay.n_con, lay.n_obj)
            if key == "prior_samples":
                add(s, lay, opts[key], self.msginfo)
                if opts["gradients"]:
                    self._prior_gradients(s)
                opt.add_prior(s.x, s.f, s.c, s.success, s.df, s.dc)
            else:
                add(s, lay, opts[key], recorder_paths(self), self.msginfo)
                opt.resume(s.x, s.f, s.c, s.success, s.df, s.dc)
        return opt

    def run(self):
        """Run the surrogate-based optimization; the result is in ``optimization_result``.

        Returns
        -------
        bool
            Failure flag: True when no evaluated, restarted or prior sample is feasible (the
            reason is in ``optimization_result.message`` and in ``get_exit_status()``).
            Failed evaluations are handled, not fatal.
        """
        self.result.reset()
        self.iter_count = 0
        self._check_for_missing_objective()
        opts = self.options
        lay = DriverLayout(self, opts["equality_tol"], max_objectives=3)
        self._run_state = run = _Run(lay, None, None)
        run.optimizer = opt = self._optimizer(lay)
        run.bar = ProgressBar(opts["max_evaluations"], initial=opt.n_resumed, label=self._label(),
                              mode=opts["progress"] if self._shows_progress() else False)
        with run.bar:
            while True:  # ask -> evaluate (the replayed points are not asked) -> tell
                points = opt.ask()
                if points.shape[0] == 0:
                    break
                self._evaluate_batch(points)
        res = opt.result(lay, note=self._finish_state(), n_gradients=run.n_gradients)
        self.optimization_result = res
        self._message = res.message
        if res.failed:
            _logger.warning("%s: %s", self.msginfo, res.message)
        return res.failed

    def get_exit_status(self):
        """Return the outcome of the last run.

        Returns
        -------
        str
            ``"SUCCESS"``, or ``"FAIL: "`` followed by the reason.
        """
        if self.result.success:
            return "SUCCESS"
        return f"FAIL: {getattr(self, '_message', '') or 'the driver has not run'}"

    # ------------------------------------------------------------------ outcome
    def _finish_state(self):
        """Leave the model at the best sample as ``final_state`` says; describe what holds."""
        run = self._run_state
        mode, i, s = self.options["final_state"], run.optimizer.incumbent(), run.optimizer.samples
        if mode == "last" or i is None:
            return "The model holds the values of the last evaluation."
        if mode == "restore" and i in run.states:
            run.states[i].restore(self._problem().model)
            return f"The model holds the inputs and outputs of sample {i} (restored)."
        self._set_design(s.x[i])
        if mode == "run":
            try:
                self._run_solve_nonlinear()
            except AnalysisError:
                _logger.warning("%s: the final run at sample %d failed", self.msginfo, i)
                return (f"The final run of the model at sample {i} raised an AnalysisError: "
                        "its outputs are not valid.")
            return f"The model was run once more at sample {i} (final_state='run')."
        return (f"No copy of the model state of sample {i} ({s.source[i]}) was "
                "kept: the design variables are set to it, the other model values are those "
                "of the last evaluation (use final_state='run' to run the model there).")
