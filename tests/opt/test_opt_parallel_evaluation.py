"""The parallel-batch options of SurrogateDriver on one process (runs under MPI: tests/mpi)."""

import numpy as np
import openmdao.api as om
import pytest

from omffd.opt.analytic_comp import AnalyticComp
from omffd.opt.analytic_problems import branin
from omffd.opt.surrogate_driver import SurrogateDriver


def _problem(**options):
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("a", AnalyticComp(func=branin, n_var=2, n_con=0), promotes=["*"])
    prob.model.add_design_var("x", lower=[-5, 0], upper=[10, 15])
    prob.model.add_objective("f")
    prob.driver = SurrogateDriver(seed=1, n_initial=6, max_evaluations=10, batch_size=2,
                                  infill_pop_size=20, infill_generations=10, sobol_samples=0,
                                  **options)
    prob.setup()
    return prob


def test_options_are_declared_with_serial_defaults():
    drv = SurrogateDriver()
    assert drv.options["procs_per_model"] is None and drv.options["evaluation_comm"] is None
    with pytest.raises(ValueError, match="procs_per_model"):
        drv.options["procs_per_model"] = 0


def test_one_process_with_procs_per_model_runs_the_samples_of_the_default_run():
    ref = _problem()
    ref.run_driver()
    par = _problem(procs_per_model=1)
    par.run_driver()
    a, b = ref.driver.optimization_result, par.driver.optimization_result
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.f, b.f)
    assert b.n_evaluations == 10


def test_evaluation_comm_must_be_a_communicator():
    with pytest.raises(TypeError, match="evaluation_comm must be an mpi4py communicator"):
        _problem(evaluation_comm="world")
