"""SurrogateDriver with two and three objectives (Pareto fronts, EHVI infill)."""

import numpy as np
import openmdao.api as om
import pytest
from openmdao.core.analysis_error import AnalysisError

from omffd.opt.analytic_problems import bnh
from omffd.opt.dominance import compromise_index, non_dominated
from omffd.opt.hierarchical import HierarchicalOptimization
from omffd.opt.hypervolume_indicator import hypervolume
from omffd.opt.surrogate_driver import SurrogateDriver

FAST = dict(infill_pop_size=40, infill_generations=30, sobol_samples=0, progress=False)


class _BNH(om.ExplicitComponent):
    """Binh and Korn: two objectives, two constraints; counts its runs."""

    def setup(self):
        self.add_input("x", np.zeros(2))
        self.add_output("f1", 0.0)
        self.add_output("f2", 0.0)
        self.add_output("g", np.zeros(2))
        self.n_runs = 0

    def compute(self, inputs, outputs):
        self.n_runs += 1
        f, g = bnh(inputs["x"][None])
        outputs["f1"], outputs["f2"] = f[0]
        outputs["g"] = g[0]


def _bnh_problem(path=None, **options):
    prob = om.Problem(reports=False)
    comp = prob.model.add_subsystem("a", _BNH(), promotes=["*"])
    prob.model.add_design_var("x", lower=[0.0, 0.0], upper=[5.0, 3.0])
    prob.model.add_objective("f1", ref=100.0)
    prob.model.add_objective("f2", ref=10.0)
    prob.model.add_constraint("g", upper=0.0)
    prob.driver = SurrogateDriver(**{**FAST, **options})
    if path is not None:
        prob.driver.add_recorder(om.SqliteRecorder(str(path)))
    prob.setup()
    return prob, comp


def test_two_objectives_give_a_feasible_non_dominated_front_and_a_growing_hypervolume(tmp_path):
    prob, comp = _bnh_problem(tmp_path / "bnh.sql", n_initial=12, max_evaluations=24, seed=0,
                              batch_size=4)
    outcome = prob.run_driver()
    res = prob.driver.optimization_result
    assert outcome.success and res.n_obj == 2 and res.f.shape == (24, 2)
    assert comp.n_runs == 24 == len(om.CaseReader(str(tmp_path / "bnh.sql")).get_cases(
        "driver", recurse=False))
    idx = res.pareto_index
    assert idx.size >= 4 and np.all(res.feasible[idx])
    assert np.all(non_dominated(res.f[idx]))
    dominated = np.setdiff1d(np.flatnonzero(res.feasible), idx)
    for i in dominated:  # every other feasible sample is dominated by (or equal to) the front
        assert np.any(np.all(res.f[idx] <= res.f[i], axis=1))
    np.testing.assert_array_equal(res.pareto_x, res.x[idx])
    np.testing.assert_array_equal(np.diff(res.pareto_f[:, 0]) >= 0, True)
    np.testing.assert_allclose(res.pareto_design(0)["x"], res.x_model[idx[0]])
    np.testing.assert_allclose(res.f_model, bnh(res.x_model)[0], rtol=1e-12)
    np.testing.assert_allclose(res.f, res.f_model / [100.0, 10.0], rtol=1e-12)
    # reference point from the initial design: worst feasible value + 10 % of the range
    f0 = res.f[:12][res.feasible[:12]]
    np.testing.assert_allclose(res.ref_point, f0.max(0) + 0.1 * np.ptp(f0, axis=0))
    hv = [h["hypervolume"] for h in res.history]
    assert len(hv) == 3 and np.all(np.diff(hv) >= 0) and hv[-1] > hv[0]
    assert hv[-1] == pytest.approx(hypervolume(res.pareto_f, res.ref_point), rel=1e-14)
    assert res.hypervolume() == pytest.approx(hv[-1], rel=1e-14)
    np.testing.assert_allclose(res.best_history()[-1], hv[-1], rtol=1e-14)
    # the last predicted front: non-dominated predicted objectives, predicted feasible
    assert res.front_mean.shape[1] == 2 and res.front_x.shape[0] == res.front_mean.shape[0]
    assert np.all(non_dominated(res.front_mean))
    # no duplicate among the evaluated points
    u = res.x / [5.0, 3.0]
    d = np.linalg.norm(u[:, None] - u[None], axis=2) + np.eye(len(u))
    assert d.min() > 1e-3
    # the model is left at the compromise design, from its copy
    i = res.best_index
    assert i in idx and "restored" in res.message
    np.testing.assert_allclose(prob.get_val("x"), res.x_model[i], rtol=1e-15)
    np.testing.assert_allclose([prob.get_val("f1")[0], prob.get_val("f2")[0]],
                               res.f_model[i], rtol=1e-15)


def test_given_reference_point_is_used_unscaled_and_validated():
    prob, _ = _bnh_problem(n_initial=10, max_evaluations=14, seed=1, ref_point=[140.0, 55.0])
    prob.run_driver()
    res = prob.driver.optimization_result
    np.testing.assert_allclose(res.ref_point_model, [140.0, 55.0])
    np.testing.assert_allclose(res.ref_point, [1.4, 5.5])
    bad, _ = _bnh_problem(n_initial=10, max_evaluations=14, ref_point=[140.0])
    with pytest.raises(ValueError, match=r"`ref_point` must hold one finite value per "
                                         r"objective \(2\)"):
        bad.run_driver()


class _Sphere3(om.ExplicitComponent):
    """Three objectives on [0, 1]^3 (DTLZ2-like, front on the unit sphere octant)."""

    def setup(self):
        self.add_input("x", np.zeros(3))
        self.add_output("f", np.zeros(3))

    def compute(self, inputs, outputs):
        t, p, r = inputs["x"] * [np.pi / 2, np.pi / 2, 1.0]
        g = 1.0 + (r - 0.5) ** 2
        outputs["f"] = g * np.array([np.cos(t) * np.cos(p), np.cos(t) * np.sin(p), np.sin(t)])


def test_three_objectives_run_and_their_hypervolume_is_the_exact_3d_one():
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("a", _Sphere3(), promotes=["*"])
    prob.model.add_subsystem("s", om.ExecComp(["f1 = f[0]", "f2 = f[1]", "f3 = f[2]"],
                                              f=np.zeros(3)), promotes=["*"])
    prob.model.add_design_var("x", lower=0.0, upper=1.0)
    for name in ("f1", "f2", "f3"):
        prob.model.add_objective(name)
    prob.driver = SurrogateDriver(n_initial=12, max_evaluations=20, seed=0,
                                  ref_point=[1.5, 1.5, 1.5], **FAST)
    prob.setup()
    prob.run_driver()
    res = prob.driver.optimization_result
    assert res.f.shape == (20, 3) and res.pareto_f.shape[1] == 3
    hv = [h["hypervolume"] for h in res.history]
    assert np.all(np.diff(hv) >= 0) and hv[-1] > hv[0]
    assert hv[-1] == pytest.approx(hypervolume(res.pareto_f, [1.5, 1.5, 1.5]), rel=1e-14)
    assert np.all(non_dominated(res.front_mean))


class _FlakyBNH(_BNH):
    def compute(self, inputs, outputs):
        if inputs["x"][0] > 4.0:
            raise AnalysisError("diverged")
        super().compute(inputs, outputs)


def test_failed_evaluations_stay_off_the_front_and_restart_reads_both_objectives(tmp_path):
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("a", _FlakyBNH(), promotes=["*"])
    prob.model.add_design_var("x", lower=[0.0, 0.0], upper=[5.0, 3.0])
    prob.model.add_objective("f1")
    prob.model.add_objective("f2")
    prob.model.add_constraint("g", upper=0.0)
    prob.driver = SurrogateDriver(n_initial=12, max_evaluations=16, seed=2, **FAST)
    prob.driver.add_recorder(om.SqliteRecorder(str(tmp_path / "m1.sql")))
    prob.setup()
    prob.run_driver()
    prob.cleanup()
    first = prob.driver.optimization_result
    failed = first.x_model[:, 0] > 4.0
    assert failed.any() and np.all(~first.success[failed]) and np.all(np.isnan(first.f[failed]))
    assert not np.any(failed[first.pareto_index])
    again, comp = _bnh_problem(tmp_path / "m2.sql", n_initial=12, max_evaluations=20, seed=2,
                               restart_from=str(tmp_path / "m1.sql"))
    again.run_driver()
    res = again.driver.optimization_result
    assert comp.n_runs == 4 and list(res.source[:16]) == ["restart"] * 16
    np.testing.assert_allclose(res.f_model[:16][first.success], first.f_model[first.success])
    np.testing.assert_array_equal(res.success[:16], first.success)


def test_hierarchical_levels_map_every_objective_and_share_the_reference_point():
    def build(n_initial, budget):
        def make():
            prob, _ = _bnh_problem(n_initial=n_initial, max_evaluations=budget, seed=0)
            return prob

        return make

    mapping = lambda x: x  # noqa: E731 - the same design space, as a stand-in for a refinement
    res = HierarchicalOptimization([build(10, 14), (build(0, 6), mapping)]).run()
    coarse, fine = res.levels
    assert np.sum(fine.source == "prior") == 14
    np.testing.assert_allclose(fine.f_model[:14], coarse.f_model, equal_nan=True)
    np.testing.assert_allclose(fine.ref_point_model, coarse.ref_point_model)
    level, hv = res.history()
    assert level.tolist() == [0] * 14 + [1] * 6
    assert np.all(np.diff(hv) >= 0)
    assert hv[-1] == pytest.approx(fine.hypervolume(coarse.ref_point), rel=1e-14)
    # the front, compromise and hypervolume of the whole run are the fine level's
    np.testing.assert_array_equal(res.pareto_f, fine.f[fine.pareto_index])
    k = fine.pareto_index[compromise_index(fine.f[fine.pareto_index])]
    np.testing.assert_array_equal(res.best_f, fine.f[k])
    assert res.best_level == int(k >= 14)
    assert res.hypervolume() == hv[-1]


def test_probability_of_feasibility_mode_and_the_progress_bar_show_the_hypervolume(capsys):
    prob, _ = _bnh_problem(n_initial=10, max_evaluations=14, seed=3, constraint_mode="pof",
                           pof_min=0.2, progress="always", progress_label="pareto")
    prob.run_driver()
    res = prob.driver.optimization_result
    err = capsys.readouterr().err
    hv = res.history[-1]["hypervolume"]
    assert "pareto" in err and "14/14" in err
    assert f"HV={hv:.6g}, {res.pareto_index.size} on the front" in err
    assert not res.failed and res.pareto_index.size >= 2
    assert np.all(res.feasible[res.pareto_index])


def test_pareto_design_and_hypervolume_reject_what_they_cannot_answer():
    prob, _ = _bnh_problem(n_initial=8, max_evaluations=8, seed=0)
    prob.run_driver()
    res = prob.driver.optimization_result
    n = res.pareto_index.size
    np.testing.assert_array_equal(res.pareto_design(-1)["x"],
                                  res.x_model[res.pareto_index[-1]])
    with pytest.raises(IndexError, match=f"`i` must index the {n} Pareto designs, got {n}"):
        res.pareto_design(n)
    res.ref_point = None
    with pytest.raises(ValueError, match="This result has no reference point; pass `ref`"):
        res.hypervolume()
