"""Batch sizes by the infill budget used (``batch_schedule``) and the first point's criterion."""

import numpy as np
import openmdao.api as om
import pytest

from omffd.opt.batch_schedule import scheduled_batch
from omffd.opt.driver_options import optimizer_options
from omffd.opt.infill import infill_search
from omffd.opt.surrogate_driver import SurrogateDriver
from omffd.opt.surrogate_optimizer import SurrogateOptimizer


def _optimizer(**options):
    base = dict(n_initial=6, max_evaluations=18, batch_size=3, infill_pop_size=12,
                infill_generations=5, sobol_samples=0, seed=0)
    return SurrogateOptimizer([0.0, 0.0], [1.0, 1.0], **{**base, **options})


def _run(opt):
    """Run to the end on a shifted sphere; return the sizes of the batches asked."""
    sizes = []
    while not opt.finished:
        X = opt.ask()
        if X.shape[0]:
            sizes.append(X.shape[0])
        opt.tell(X, np.sum((X - 0.3) ** 2, axis=1))
    return sizes


def test_batches_follow_the_schedule_of_the_infill_budget():
    # 12 infill evaluations: single points up to half of them, then batches of 3
    sizes = _run(_optimizer(batch_schedule=[[0.0, 1], [0.5, 3]]))
    assert sizes == [6] + [1] * 6 + [3, 3]
    # before the first fraction: batch_size
    assert _run(_optimizer(batch_schedule=[[0.75, 1]])) == [6, 3, 3, 3, 1, 1, 1]


def test_a_fraction_switches_at_its_whole_evaluation_despite_rounding():
    # 0.07 * 100 is 7.000000000000001 and 0.55 * 100 is 55.00000000000001 in floating point
    assert scheduled_batch([[0.07, 1]], 4, "mean", 7, 100) == (1, "mean")
    assert scheduled_batch([[0.07, 1]], 4, "mean", 6, 100) == (4, "mean")
    assert scheduled_batch([[0.55, 1, "ei"]], 4, "mean", 55, 100) == (1, "ei")
    # schedule sizes may be NumPy integers, schedules tuples
    optimizer_options(batch_schedule=((0.0, np.int64(2)), (np.float64(0.5), 1)))


def test_the_random_points_of_a_run_with_too_few_successes_follow_the_schedule():
    # two of the three initial samples fail: no kriging yet, the next points are random
    opt = _optimizer(n_initial=3, batch_schedule=[[0.0, 1]])
    X = opt.ask()
    opt.tell(X, np.sum((X - 0.3) ** 2, axis=1), ok=[True, False, False])
    assert opt.ask().shape == (1, 2)


def test_a_schedule_entry_sets_the_first_point_from_its_fraction_on(monkeypatch):
    import omffd.opt.infill_cycle as infill_cycle

    seen = []

    def spy(*args, first_point="mean", **kwargs):
        seen.append((args[5], first_point))  # batch size, the first point's criterion
        return infill_search(*args, first_point=first_point, **kwargs)

    monkeypatch.setattr(infill_cycle, "infill_search", spy)
    _run(_optimizer(batch_schedule=[[0.0, 1, "ei"], [0.25, 3, "mean"], [0.5, 1]]))
    assert seen == [(1, "ei")] * 3 + [(3, "mean")] + [(1, "mean")] * 6


def test_a_resumed_scheduled_run_replays_the_earlier_one():
    options = dict(batch_schedule=[[0.0, 1], [0.5, 3]], first_point="ei", polish_after=0.0)
    full = _optimizer(**options)
    _run(full)
    s = full.samples
    again = _optimizer(**options)
    again.resume(s.x[:10], s.f[:10])
    sizes = _run(again)
    assert sizes == [1, 1, 3, 3]  # 6 initial + 4 single points replayed, the rest asked
    np.testing.assert_array_equal(again.samples.x, s.x)
    assert again.samples.source.tolist() == ["restart"] * 10 + ["evaluated"] * 8


@pytest.mark.parametrize("schedule, match", [
    ([[0.5, 4], [0.25, 1]], "entry 1 has fraction 0.25, not above the 0.5 before it"),
    ([[0.0, 0]], "entry 0 has size 0, not an integer >= 1"),
    ([[1.5, 2]], "entry 0 has fraction 1.5, not a number in"),
    ([[0.2]], r"entry 0 must be \[fraction, size\] or \[fraction, size, first\]"),
    ([[0.2, 1, "max"]], "entry 0 has first point 'max', not 'mean' or 'ei'"),
])
def test_a_bad_schedule_is_an_error_naming_the_option(schedule, match):
    with pytest.raises(ValueError, match="Option `batch_schedule`: " + match):
        optimizer_options(batch_schedule=schedule)
    driver = SurrogateDriver()
    with pytest.raises(ValueError, match="Option `batch_schedule`: " + match):
        driver.options["batch_schedule"] = schedule
    with pytest.raises(ValueError, match="Option `first_point` must be one of"):
        optimizer_options(first_point="max")


def _predict(x):
    """Mean least at 0.2 (tiny deviation there), deviation large around 0.8: EI best there."""
    fm = np.sum((x - 0.2) ** 2, axis=1)
    fs = 0.01 + np.exp(-20.0 * np.sum((x - 0.8) ** 2, axis=1))
    none = np.zeros((x.shape[0], 0))
    return fm, fs, none, none


@pytest.mark.parametrize("n_polish", [0, 5])
def test_the_first_point_is_the_least_mean_or_the_largest_ei(n_polish):
    samples = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    kw = dict(pop_size=30, n_generations=20, seed=0, n_polish=n_polish)
    by_mean = infill_search(_predict, [0.0, 0.0], [1.0, 1.0], 0.0, samples, 1, **kw).x
    by_ei = infill_search(_predict, [0.0, 0.0], [1.0, 1.0], 0.0, samples, 1,
                          first_point="ei", **kw).x
    assert by_mean.shape == by_ei.shape == (1, 2)
    assert np.linalg.norm(by_mean[0] - 0.2) < 0.05
    # EI of N(m, s) below 0: largest near 0.8 (s ~ 1) where m is 0.72, tiny at 0.2 (s 0.01)
    assert np.linalg.norm(by_ei[0] - 0.8) < 0.15
    if n_polish:
        assert np.linalg.norm(by_mean[0] - 0.2) < 1e-4  # polished onto the minimum
    with pytest.raises(ValueError, match="`first_point` must be 'mean' or 'ei', got 'max'"):
        infill_search(_predict, [0.0, 0.0], [1.0, 1.0], 0.0, samples, 1, first_point="max",
                      **kw)


def test_the_driver_takes_the_schedule():
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("c", om.ExecComp("f = (x[0] - 0.3)**2 + (x[1] - 0.3)**2",
                                              x=np.zeros(2)), promotes=["*"])
    prob.model.add_design_var("x", lower=0.0, upper=1.0)
    prob.model.add_objective("f")
    prob.driver = SurrogateDriver(n_initial=6, max_evaluations=12, batch_size=3,
                                  batch_schedule=[[0.0, 1], [0.5, 3]], infill_pop_size=12,
                                  infill_generations=5, sobol_samples=0, seed=0,
                                  progress=False)
    prob.setup()
    prob.run_driver()
    cycles = prob.driver.optimization_result.history
    assert [h["n_evaluations"] for h in cycles] == [7, 8, 9, 12]


def _constrained(x):
    """Mean x0 + x1 (least at 0), constraint mean x0 (>= 0.5 feasible), deviations 0.1."""
    n = x.shape[0]
    return x[:, 0] + x[:, 1], np.full(n, 0.1), x[:, :1], np.full((n, 1), 0.1)


@pytest.mark.parametrize("margin", [0.0, 1.0])
def test_the_polished_point_keeps_polish_margin_deviations_inside_the_constraint(margin):
    samples = np.array([[1.0, 1.0], [0.9, 0.9], [1.0, 0.5]])
    x = infill_search(_constrained, [0.0, 0.0], [1.0, 1.0], 1.5, samples, 1, con_lower=[0.5],
                      con_upper=[np.inf], pop_size=30, n_generations=20, seed=0, n_polish=5,
                      polish_margin=margin, initial_population=samples[1:2]).x
    # the least mean on x0 >= 0.5 + margin * 0.1: x0 on that boundary, x1 on its bound 0
    np.testing.assert_allclose(x[0], [0.5 + 0.1 * margin, 0.0], atol=1e-6)
