"""Kriging-based OpenMDAO driver with multi-objective infill (Sec. V.A, Fig. 18, seed paper).

The driver samples the design space by Latin hypercube, fits one kriging model to the
objective and to each constraint, and adds batches of points found by NSGA-II over (minimize
the predicted objective, maximize the expected improvement), until an evaluation budget or a
convergence criterion. Every evaluation is an ordinary OpenMDAO case: it goes through the
driver's recorders with a success flag. Evaluations that raise
:class:`openmdao.core.analysis_error.AnalysisError` or return NaN are recorded as failed,
excluded from the models, and a ball around them is excluded from the infill search.

Restart: ``restart_from`` names the recorder file(s) of earlier runs of the same problem; their
driver cases are read back and never re-evaluated, and the run records into its own recorder
file. OpenMDAO truncates a recorder file when a new problem opens it, so the recorder of the
restarted run must be a *different* file -- the driver refuses to run otherwise.

At the end the model is left at the best design (option ``final_state``): the inputs and
outputs copied when it was evaluated are put back, so ``prob.get_val(...)`` gives the optimum
without a new evaluation. A run that finds no feasible design reports failure.
"""

import logging
import time
import traceback

import numpy as np
from openmdao.core.analysis_error import AnalysisError
from openmdao.core.driver import Driver, RecordingDebugging
from openmdao.utils.record_util import create_local_meta

from omffd.opt.driver_layout import DriverLayout
from omffd.opt.driver_options import declare_driver_options
from omffd.opt.infill import infill_search
from omffd.opt.initial_samples import add_prior_samples, add_restart_samples, initial_design
from omffd.opt.model_state import ModelState
from omffd.opt.progress_bar import ProgressBar
from omffd.opt.result import SurrogateResult
from omffd.opt.sample_set import SampleSet
from omffd.opt.sobol import sobol_indices
from omffd.opt.surrogate import KrigingSurrogate

__all__ = ["SurrogateDriver"]

_logger = logging.getLogger(__name__)


class SurrogateDriver(Driver):
    """Surrogate-based (kriging + EI) optimizer of one objective under constraints.

    Parameters
    ----------
    **kwargs : dict
        Options of the driver (see ``options``).

    Attributes
    ----------
    optimization_result : SurrogateResult or None
        The result of the last ``run_driver``: best feasible design, all samples, last front.
    """

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        for key in ("optimization", "inequality_constraints", "equality_constraints",
                    "two_sided_constraints"):
            self.supports[key] = True
        for key in ("multiple_objectives", "integer_design_vars", "linear_constraints",
                    "gradients", "simultaneous_derivatives", "active_set",
                    "distributed_design_vars"):
            self.supports[key] = False
        self.supports._read_only = True
        self.optimization_result = None
        self._case_meta = {"success": 1, "msg": ""}

    def _declare_options(self):
        declare_driver_options(self.options)

    def _get_name(self):
        return "SurrogateDriver"

    def _get_recorder_metadata(self, case_name):
        meta = create_local_meta(case_name)
        meta.update(self._case_meta)
        return meta

    # ------------------------------------------------------------------ evaluation
    def _evaluate(self, xs):
        """Run the model at scaled point `xs`; return scaled ``(f, c, success)``."""
        lay = self._lay
        vec = self._vectors["design_var"]
        vec.set_data(np.asarray(xs, dtype=float), driver_scaling=True)
        self._set_design_vars(driver_scaling=True)
        self._case_meta = {"success": 1, "msg": ""}
        with RecordingDebugging(self._get_name(), self.iter_count, self):
            try:
                self._run_solve_nonlinear()
                ok, msg = True, ""
            except AnalysisError:
                ok, msg = False, traceback.format_exc()
            f, c = np.full(lay.n_obj, np.nan), np.full(lay.n_con, np.nan)
            if ok:
                objs = self.get_objective_values()
                f = np.array([np.ravel(objs[n])[0] for n in lay.obj_names], dtype=float)
                cons = self.get_constraint_values()
                c = (np.concatenate([np.ravel(cons[n]) for n in lay.con_names])
                     if lay.n_con else np.zeros(0))
                if not (np.all(np.isfinite(f)) and np.all(np.isfinite(c))):
                    ok, msg = False, "non-finite objective or constraint"
            self._case_meta = {"success": int(ok), "msg": msg}
        self.iter_count += 1
        if not ok:
            _logger.warning("%s: evaluation %d failed (%s)", self.msginfo, self.iter_count,
                            msg.strip().splitlines()[-1] if msg else "")
        return f, c, ok

    def _add_evaluated(self, xs, cycle):
        f, c, ok = self._evaluate(xs)
        self._samples.add(xs, f, c, ok, "evaluated", cycle)
        i = len(self._samples) - 1
        if ok and self.options["final_state"] == "restore" and self._incumbent_index() == i:
            self._best_state = (i, ModelState(self._problem().model))
        self._bar.update(1, self._postfix())

    def _violation(self):
        return self._samples.violation(self._lay.con_lower, self._lay.con_upper)

    def _incumbent_index(self):
        """Index of the best sample: feasible by objective, else least violating; or None."""
        s = self._samples
        if not s.success.any():
            return None
        viol = self._violation()
        feas = viol <= self.options["feasibility_tol"]
        key = np.where(feas, s.f[:, 0], np.inf) if feas.any() else viol
        return int(np.argmin(np.where(s.success, key, np.inf)))

    def _best(self):
        s = self._samples
        feas = self._violation() <= self.options["feasibility_tol"]
        return float(s.f[feas, 0].min()) if feas.any() else np.inf

    def _postfix(self):
        best = self._best()
        if not np.isfinite(best):
            return "no feasible design yet"
        value = float(self._lay.to_model("objective", best)[0])
        return f"best {self._lay.obj_names[0]}={value:.6g}"

    def _budget_used(self):
        return int(np.sum(self._samples.source != "prior"))

    def _label(self):
        return self.options["progress_label"] or self._get_name()

    # ------------------------------------------------------------------ run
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
        self._lay = lay = DriverLayout(self, opts["equality_tol"], max_objectives=1)
        self._samples = SampleSet(lay.n_var, lay.n_con, lay.n_obj)
        self._best_state = None
        if opts["prior_samples"] is not None:
            add_prior_samples(self._samples, lay, opts["prior_samples"], self.msginfo)
        if opts["restart_from"] is not None:
            own = [getattr(r, "_filepath", "") or "" for r in self._rec_mgr]
            add_restart_samples(self._samples, lay, opts["restart_from"], own, self.msginfo)
        n_run = len(self._samples)
        self._bar = ProgressBar(opts["max_evaluations"], initial=self._budget_used(),
                                label=self._label(), mode=opts["progress"])
        with self._bar:
            history, front, converged, sur = self._iterate()
        res = self._make_result(history, front, converged, len(self._samples) - n_run, sur)
        self.optimization_result = res
        self._message = res.message
        if res.failed:
            _logger.warning("%s: %s", self.msginfo, res.message)
        return res.failed

    def get_exit_status(self):
        """Return ``"SUCCESS"``, or ``"FAIL: "`` followed by the reason (str)."""
        if self.result.success:
            return "SUCCESS"
        return f"FAIL: {getattr(self, '_message', '') or 'the driver has not run'}"

    def _iterate(self):
        """Run the initial design and the infill cycles; return what the result needs."""
        opts, lay = self.options, self._lay
        tol = 1e-9 * (lay.upper - lay.lower)
        doe = initial_design(lay, opts, self.msginfo)
        # a restart skips the design points it already has; without a seed the design is not
        # reproducible, so it only tops the restarted samples up to the design size
        n_doe = max(0, doe.shape[0] - int(np.sum(self._samples.source == "restart")))
        for xs in doe:
            if self._budget_used() >= opts["max_evaluations"] or n_doe == 0:
                break
            if not self._samples.contains(xs, tol)[0]:
                self._add_evaluated(xs, 0)
                n_doe -= 1
        history, front, converged, n_conv, cycle, sur = [], None, False, 0, 0, None
        seed = 0 if opts["seed"] is None else opts["seed"]
        while self._budget_used() < opts["max_evaluations"]:
            if opts["max_cycles"] is not None and cycle >= opts["max_cycles"]:
                break
            cycle += 1
            t0 = time.perf_counter()
            s = self._samples
            rng = np.random.default_rng([seed, len(s)])
            if s.success.sum() < 3:
                pts = lay.lower + rng.random((opts["batch_size"], lay.n_var)) * (
                    lay.upper - lay.lower)
                for xs in pts[: opts["max_evaluations"] - self._budget_used()]:
                    self._add_evaluated(xs, cycle)
                continue
            sur, sur_c, f_min = self._fit()
            viol = self._violation()
            order = np.lexsort((np.where(s.success, s.f[:, 0], np.inf), viol))[:10]

            def predict(x, sur=sur, sur_c=sur_c):
                fm, fs = sur.predict(x)
                if sur_c is None:
                    return fm[:, 0], fs[:, 0], np.zeros((x.shape[0], 0)), np.zeros((x.shape[0], 0))
                cm, cs = sur_c.predict(x)
                return fm[:, 0], fs[:, 0], cm, cs

            front = infill_search(
                predict, lay.lower, lay.upper, f_min, s.x, opts["batch_size"],
                con_lower=lay.con_lower, con_upper=lay.con_upper,
                constraint_mode=opts["constraint_mode"], pof_min=opts["pof_min"],
                x_failed=s.x[~s.success], failure_radius=opts["failure_radius"],
                min_distance=opts["min_distance"], pop_size=opts["infill_pop_size"],
                n_generations=opts["infill_generations"], seed=rng,
                initial_population=s.x[order])
            batch = front.x[: opts["max_evaluations"] - self._budget_used()]
            if batch.shape[0] == 0:
                _logger.info("%s: no new infill point found; stopping", self.msginfo)
                break
            for xs in batch:
                self._add_evaluated(xs, cycle)
            best = self._best()
            history.append({"cycle": cycle, "n_evaluations": self._budget_used(), "best": best,
                            "max_ei": front.max_ei, "time": time.perf_counter() - t0})
            _logger.info("%s cycle %d: %d/%d evaluations, best feasible %.6g, max EI %.3g "
                         "(%.1f s)", self._label(), cycle, self._budget_used(),
                         opts["max_evaluations"], best, front.max_ei, history[-1]["time"])
            ok_f = s.f[s.success, 0]
            scale = max(float(np.ptp(ok_f)), 1e-300)
            n_conv = n_conv + 1 if front.max_ei < opts["ei_tol"] * scale else 0
            if n_conv >= opts["n_converged"]:
                converged = True
                break
        return history, front, converged, sur

    def _fit(self):
        s, lay = self._samples, self._lay
        sur = self._fit_objective()
        sur_c = None
        if lay.n_con:
            sur_c = self._new_surrogate().fit(s.x[s.success], s.c[s.success])
        viol = self._violation()
        feas = viol <= self.options["feasibility_tol"]
        if feas.any():
            f_min = float(s.f[feas, 0].min())
        else:  # no feasible sample: the objective of the least violating one
            f_min = float(s.f[np.argmin(viol), 0])
        return sur, sur_c, f_min

    def _new_surrogate(self):
        opts, lay = self.options, self._lay
        return KrigingSurrogate(lay.lower, lay.upper, model=opts["surrogate"],
                                n_start=opts["n_start"], n_comp=opts["n_comp"],
                                corr=opts["corr"], seed=opts["seed"])

    def _fit_objective(self):
        s = self._samples
        return self._new_surrogate().fit(s.x[s.success], s.f[s.success])

    # ------------------------------------------------------------------ outcome
    def _make_result(self, history, front, converged, n_evaluations, sur):
        s, opts, lay = self._samples, self.options, self._lay
        sobol = None
        if opts["sobol_samples"] and s.success.sum() >= 3:
            # the model of the last cycle (all samples but its batch); fit only if none ran
            sur = self._fit_objective() if sur is None else sur
            sobol = sobol_indices(lambda x: sur.predict(x)[0][:, 0], lay.lower, lay.upper,
                                  n_base=opts["sobol_samples"], seed=opts["seed"],
                                  names=lay.variable_names())
            _logger.info("%s significance of the design variables (Sobol):\n%s",
                         self._label(), sobol.table())
        failed, message = self._outcome()
        message = f"{message} {self._finish_state()}"
        empty = np.zeros((0, lay.n_var))
        return SurrogateResult(
            x=s.x.copy(), f=s.f[:, 0].copy(), c=s.c.copy(),
            x_model=lay.to_model("design_var", s.x),
            f_model=lay.to_model("objective", s.f)[:, 0],
            c_model=lay.to_model("constraint", s.c),
            violation=self._violation(), success=s.success.copy(),
            source=s.source.copy(), cycle=s.cycle.copy(),
            front_x=empty if front is None else front.front_x,
            front_mean=np.zeros(0) if front is None else front.front_mean,
            front_ei=np.zeros(0) if front is None else front.front_ei,
            desvar_slices=dict(lay.slices), history=history, sobol=sobol,
            converged=converged, n_evaluations=n_evaluations,
            feasibility_tol=opts["feasibility_tol"], failed=failed, message=message)

    def _outcome(self):
        """Return ``(failed, message)`` of the run."""
        s, tol = self._samples, self.options["feasibility_tol"]
        i = self._incumbent_index()
        if i is None:
            return True, (f"Every one of the {len(s)} samples failed (AnalysisError or "
                          "non-finite responses): no feasible design.")
        viol = self._violation()
        if viol[i] > tol:
            return True, (f"No feasible design among {len(s)} samples: the least violating is "
                          f"sample {i} (total constraint violation {viol[i]:.3g}, scaled; "
                          f"feasibility_tol {tol:.3g}).")
        f = float(self._lay.to_model("objective", s.f[i])[0])
        return False, f"Best feasible design: sample {i}, {self._lay.obj_names[0]} = {f:.6g}."

    def _finish_state(self):
        """Leave the model at the best sample as ``final_state`` says; describe what holds."""
        mode, i = self.options["final_state"], self._incumbent_index()
        if mode == "last" or i is None:
            return "The model holds the values of the last evaluation."
        kept = self._best_state
        if mode == "restore" and kept is not None and kept[0] == i:
            kept[1].restore(self._problem().model)
            return f"The model holds the inputs and outputs of sample {i} (restored)."
        self._vectors["design_var"].set_data(self._samples.x[i].copy(), driver_scaling=True)
        self._set_design_vars(driver_scaling=True)
        if mode == "run":
            try:
                self._run_solve_nonlinear()
            except AnalysisError:
                _logger.warning("%s: the final run at sample %d failed", self.msginfo, i)
                return (f"The final run of the model at sample {i} raised an AnalysisError: "
                        "its outputs are not valid.")
            return f"The model was run once more at sample {i} (final_state='run')."
        return (f"Sample {i} is a {self._samples.source[i]} sample: the design variables are "
                "set to it, the other model values are those of the last evaluation (use "
                "final_state='run' to run the model there).")
