"""Error messages of omffd.opt write numpy values as plain Python numbers."""

import numpy as np
import openmdao.api as om
import pytest

from omffd.opt.analytic_comp import AnalyticComp
from omffd.opt.analytic_problems import branin
from omffd.opt.genetic_algorithm import nsga2
from omffd.opt.hierarchical import select_by_significance
from omffd.opt.sample_set import SampleSet
from omffd.opt.sobol import SobolIndices, sobol_indices
from omffd.opt.surrogate import KrigingSurrogate
from omffd.opt.surrogate_driver import SurrogateDriver


def _sphere(x):
    return np.sum(x**2, axis=1, keepdims=True)


@pytest.mark.parametrize("call, text", [
    (lambda: nsga2(_sphere, [0.0], [1.0], pop_size=np.int64(1)),
     "`pop_size` must be an integer >= 2, got 1."),
    (lambda: nsga2(_sphere, [0.0], [1.0], n_generations=np.float64(2.5)),
     "`n_generations` must be an integer >= 0, got 2.5."),
    (lambda: SampleSet(np.int64(0), 0), "`n_var` must be an integer >= 1, got 0."),
    (lambda: sobol_indices(_sphere, [0.0], [1.0], n_base=np.int64(4)),
     "`n_base` must be an integer >= 8, got 4."),
    (lambda: KrigingSurrogate([0.0], [1.0], n_start=np.int64(0)),
     "`n_start` must be an integer >= 1, got 0."),
    (lambda: select_by_significance(SobolIndices(np.ones(2), np.ones(2), 1.0, ("a", "b")),
                                    {"p": [0]}, np.float64(1.0)),
     "`n_select` must be an integer in [1, 1], got 1.0."),
])
def test_messages_show_numpy_arguments_as_the_user_typed_them(call, text):
    with pytest.raises(ValueError) as err:
        call()
    assert str(err.value) == text and "np." not in str(err.value)


def test_driver_reference_point_message_shows_the_array_as_a_list():
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("a", AnalyticComp(func=branin, n_var=2), promotes=["*"])
    prob.model.add_subsystem("b", om.ExecComp("h = 2 * f"), promotes=["*"])
    prob.model.add_design_var("x", lower=[-5, 0], upper=[10, 15])
    prob.model.add_objective("f")
    prob.model.add_objective("h")
    prob.driver = SurrogateDriver(ref_point=np.array([140.0, np.inf]), progress=False)
    prob.setup()
    with pytest.raises(ValueError, match=r"per objective \(2\) of a run with 2 or 3 objectives, "
                                         r"got \[140\.0, inf\]\.$"):
        prob.run_driver()
