"""Total derivatives of a surrogate driver's samples: evaluated ones and prior ones.

:class:`GradientEvaluation` is a mixin of :class:`~omffd.opt.surrogate_driver.SurrogateDriver`
(option ``gradients``): it asks the model for the total derivatives of the objectives and
constraints with respect to the design variables through the driver's ``_compute_totals`` --
as OpenMDAO's ``ScipyOptimizeDriver`` does, in the driver's scaled space, the space of the
samples -- and gives the prior samples (e.g. the coarse samples of a hierarchical run mapped
into the fine design space) their derivatives from one model run each.
"""

import logging
import time

import numpy as np
from openmdao.core.analysis_error import AnalysisError

__all__ = ["GradientEvaluation"]

_logger = logging.getLogger(__name__)


class GradientEvaluation:
    """Mixin of an OpenMDAO driver: total derivatives at the model's current point.

    The driver provides ``_run_state`` (with ``layout``, its
    :class:`~omffd.opt.driver_layout.DriverLayout`, and ``n_gradients``, a counter),
    ``_set_design(xs)`` and ``_label()``; OpenMDAO's ``Driver`` provides the rest. The
    driver counts the gradients of its evaluated samples as it adds them (in a parallel run
    every rank adds every sample, so each counts those the other ranks computed too).

    Examples
    --------
    >>> from omffd.opt.surrogate_driver import SurrogateDriver
    >>> issubclass(SurrogateDriver, GradientEvaluation)
    True
    """

    def _totals(self):
        """Return the scaled total derivatives ``(df, dc)`` at the model's point, or None.

        The objectives and constraints with respect to the design variables, in the driver's
        scaled space (as ``ScipyOptimizeDriver`` asks for them); None if they raise an
        AnalysisError.
        """
        lay = self._run_state.layout
        try:
            jac = self._compute_totals(of=lay.obj_names + lay.con_names,
                                       wrt=list(lay.slices), return_format="array")
        except AnalysisError:
            _logger.warning("%s: the total derivatives of evaluation %d raised an "
                            "AnalysisError; the sample has no gradient", self.msginfo,
                            self.iter_count + 1)
            return None
        jac = np.asarray(jac, dtype=float).reshape(lay.n_obj + lay.n_con, lay.n_var)
        return jac[:lay.n_obj].copy(), jac[lay.n_obj:].copy()

    def _prior_gradients(self, s):
        """Give every successful prior sample of `s` the model's total derivatives there.

        One model run and one ``compute_totals`` per sample, not recorded (the prior samples
        are not this run's evaluations) and not in the budget: ``n_gradients`` counts them.
        A run or derivative that raises an AnalysisError leaves the sample without gradient.
        For mapped coarse samples these are the fine-space gradients: the fine models learn
        the directions the coarse level did not have.
        """
        t0 = time.perf_counter()
        todo = np.flatnonzero(s.success & ~s.has_gradient)
        for i in todo:
            self._set_design(s.x[i])
            try:
                self._run_solve_nonlinear()
            except AnalysisError:
                _logger.warning("%s: the model run at prior sample %d raised an AnalysisError; "
                                "it has no gradient", self.msginfo, i)
                continue
            grad = self._totals()
            if grad is not None:
                self._run_state.n_gradients += 1
                s.set_derivatives(i, *grad)
        if todo.size:
            _logger.info("%s: gradients of %d prior samples (%.1f s)", self._label(), todo.size,
                         time.perf_counter() - t0)

