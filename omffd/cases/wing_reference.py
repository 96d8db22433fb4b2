"""The gradient-based reference of the ``omffd wing`` run: SLSQP with a progress bar.

:class:`ReferenceDriver` is OpenMDAO's ``ScipyOptimizeDriver`` (SLSQP, the analytic totals)
that counts its iterations on a tqdm bar, ``iterations / maxiter`` with the current drag and
lift, like the bars of the surrogate levels; :func:`ReferenceDriver.verdict` says how it
ended in one sentence; :func:`run_reference` runs it on a problem and returns
:func:`reference_outcome`.
"""

import contextlib
import io
import os
import time

import numpy as np

from omffd._openmdao import om

__all__ = ["ReferenceDriver", "reference_outcome", "run_reference"]

#: SciPy's SLSQP exit status of "Iteration limit reached".
SLSQP_ITERATION_LIMIT = 9


class ReferenceDriver(om.ScipyOptimizeDriver):
    """``ScipyOptimizeDriver`` (SLSQP by default) showing its iterations as a progress bar.

    One step of the bar per gradient evaluation after the first (SLSQP evaluates the
    gradient at the start point, then once per iteration), out of ``maxiter``; after the
    bar the objective and the constraints of the last model run, as ``CD 196.6 CL 0.4997``
    (their names, model units).

    Parameters
    ----------
    **kwargs
        Options of ``ScipyOptimizeDriver`` and ``progress`` (True: a bar when the standard
        error stream is a terminal, ``"always"``, or False), ``progress_label`` (text in
        front of the bar, default ``"gradient"``).

    Examples
    --------
    >>> driver = ReferenceDriver(optimizer="SLSQP", maxiter=5, progress=False)
    >>> driver.options["progress_label"]
    'gradient'
    """

    def _declare_options(self):
        super()._declare_options()
        self.options.declare("progress", default=True, values=(True, False, "always"),
                             desc="tqdm bar of the iterations: True when stderr is a "
                                  "terminal, 'always', or False")
        self.options.declare("progress_label", default="gradient", types=str,
                             desc="Text in front of the progress bar")
        self._bar, self._n_grad = None, 0

    def run(self):
        """Run the optimizer with the bar shown; return the failure flag.

        Returns
        -------
        bool
            True when the optimizer did not converge (as ``ScipyOptimizeDriver.run``).
        """
        import contextlib
        import sys

        mode, stream = self.options["progress"], sys.stderr
        self._n_grad = 0
        if not (mode == "always" or (mode is True and stream.isatty())):
            return super().run()
        from tqdm.auto import tqdm
        from tqdm.contrib.logging import logging_redirect_tqdm

        with contextlib.ExitStack() as stack:
            self._bar = stack.enter_context(tqdm(
                total=self.options["maxiter"], desc=self.options["progress_label"] or None,
                unit="it", file=stream, dynamic_ncols=True, leave=True))
            stack.enter_context(logging_redirect_tqdm())
            try:
                return super().run()
            finally:
                self._bar = None

    def _gradfunc(self, x_new):
        grad = super()._gradfunc(x_new)
        self._n_grad += 1
        if self._bar is not None and self._n_grad > 1:  # the first is at the start point
            self._bar.set_postfix_str(self.current_values(), refresh=False)
            self._bar.update(1)
        return grad

    def current_values(self):
        """Return the objective and constraints of the last model run as short text.

        Returns
        -------
        str
            ``"<name> <value> ..."``, objective first, model units, promoted names without
            a ``_counts`` suffix (``"CD 223.1 CL 0.5"``).
        """
        values = {**self.get_objective_values(driver_scaling=False),
                  **self.get_constraint_values(driver_scaling=False)}
        return " ".join(f"{name.split('.')[-1].removesuffix('_counts')} "
                        f"{float(np.ravel(v)[0]):.4g}" for name, v in values.items())

    def verdict(self):
        """Return how the last run ended, as one sentence without the final values.

        Returns
        -------
        str
            ``"converged in 23 iterations"``, ``"stopped at its iteration limit (4) before
            converging"`` or ``"stopped without converging (<SciPy's message>)"``.
        """
        res = getattr(self, "_scipy_optimize_result", None)
        if res is None:
            return "did not run"
        status, n = int(getattr(res, "status", -1)), int(getattr(res, "nit", 0))
        if res.success:
            return f"converged in {n} iteration{'s' * (n != 1)}"
        if status == SLSQP_ITERATION_LIMIT:
            return f"stopped at its iteration limit ({self.options['maxiter']}) before converging"
        message = " ".join(str(res.message).split()).rstrip(".")
        return f"stopped without converging ({message[:1].lower() + message[1:]})"


def reference_outcome(prob, elapsed, maxiter):
    """Return what a finished :class:`ReferenceDriver` run of the wing problem found.

    Parameters
    ----------
    prob : openmdao.api.Problem
        The wing problem after ``run_driver`` (outputs ``pilot_disp``, ``alpha``, ``CD_counts``
        and ``CL``).
    elapsed : float
        Wall time of the run (s).
    maxiter : int
        The iteration limit it had.

    Returns
    -------
    dict
        ``pilot_disp``, ``alpha`` (deg), ``success``, ``iterations`` (SLSQP's),
        ``model_evaluations``, ``gradient_evaluations``, ``time``, ``maxiter``, ``status`` and
        ``message`` (SciPy's), ``verdict`` (words), ``CD`` (counts) and ``CL``.

    Examples
    --------
    >>> prob = om.Problem(reports=False)
    >>> comp = om.ExecComp(["CD_counts = 200 + (pilot_disp - 1)**2", "CL = 0.1 * alpha"],
    ...                    alpha={"val": 5.0, "units": "deg"})
    >>> _ = prob.model.add_subsystem("m", comp, promotes=["*"])
    >>> prob.model.add_design_var("pilot_disp", lower=0.0, upper=2.0)
    >>> prob.model.add_objective("CD_counts")
    >>> prob.driver = ReferenceDriver(optimizer="SLSQP", maxiter=20, disp=False,
    ...                               progress=False)
    >>> _ = prob.setup()
    >>> _ = prob.run_driver()
    >>> out = reference_outcome(prob, 0.1, 20)
    >>> round(out["CD"], 6), round(out["pilot_disp"][0], 3), out["CL"], out["success"]
    (200.0, 1.0, 0.5, True)
    """
    res, driver = prob.driver.result, prob.driver
    scipy_res = getattr(driver, "_scipy_optimize_result", None)
    return {"pilot_disp": np.array(prob.get_val("pilot_disp")).tolist(),
            "alpha": float(np.ravel(prob.get_val("alpha", units="deg"))[0]),
            "success": bool(res.success),
            "iterations": int(getattr(scipy_res, "nit", res.iter_count)),
            "model_evaluations": int(res.model_evals),
            "gradient_evaluations": int(res.deriv_evals), "time": elapsed,
            "maxiter": maxiter,
            "status": int(getattr(scipy_res, "status", -1)),
            "message": " ".join(str(getattr(scipy_res, "message", "")).split()),
            "verdict": driver.verdict(),
            "CD": float(np.ravel(prob.get_val("CD_counts"))[0]),
            "CL": float(np.ravel(prob.get_val("CL"))[0])}


def run_reference(prob, alpha0, maxiter, path=None, progress=True):
    """Run SLSQP with the analytic totals on the wing problem from `alpha0`.

    Parameters
    ----------
    prob : openmdao.api.Problem
        The wing problem, not set up, without a driver (outputs as for
        :func:`reference_outcome`, input ``alpha``).
    alpha0 : float
        Starting angle of attack, degrees.
    maxiter : int
        SLSQP's iteration limit.
    path : str, optional
        A recorder file for the run. One that exists already (left by an interrupted
        reference, which is deterministic and runs again) is renamed with the suffix
        ``.interrupted.sql`` instead of ``.sql``, not overwritten.
    progress : bool or "always"
        :class:`ReferenceDriver`'s progress bar.

    Returns
    -------
    dict
        :func:`reference_outcome` of the run.

    Examples
    --------
    >>> prob = om.Problem(reports=False)
    >>> comp = om.ExecComp(["CD_counts = 200 + (pilot_disp - 1)**2 + (alpha - 2)**2",
    ...                     "CL = 0.1 * alpha"], alpha={"val": 0.0, "units": "deg"})
    >>> _ = prob.model.add_subsystem("m", comp, promotes=["*"])
    >>> prob.model.add_design_var("pilot_disp", lower=0.0, upper=2.0)
    >>> prob.model.add_design_var("alpha", lower=-5.0, upper=5.0)
    >>> prob.model.add_objective("CD_counts")
    >>> out = run_reference(prob, alpha0=4.0, maxiter=30, progress=False)
    >>> round(out["CD"], 6), round(out["alpha"], 4), out["success"]
    (200.0, 2.0, True)
    """
    prob.driver = ReferenceDriver(optimizer="SLSQP", tol=1e-9, maxiter=maxiter, disp=False,
                                  progress=progress)
    if path is not None:
        if os.path.exists(path):
            os.replace(path, os.path.splitext(path)[0] + ".interrupted.sql")
        prob.driver.add_recorder(om.SqliteRecorder(path, record_viewer_data=False))
    prob.setup()
    prob.set_val("alpha", alpha0, units="deg")
    t0 = time.perf_counter()
    with contextlib.redirect_stdout(io.StringIO()):  # OpenMDAO prints SLSQP's verdict
        prob.run_driver()
    out = reference_outcome(prob, time.perf_counter() - t0, maxiter)
    prob.cleanup()
    return out
