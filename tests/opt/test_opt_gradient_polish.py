"""Option ``gradient_polish``: SLSQP on the true model, asked and told point by point."""

import numpy as np
import openmdao.api as om
import pytest
from scipy.optimize import minimize

from omffd.opt.analytic_problems import branin, branin_constraint
from omffd.opt.gradient_polish import GradientPolish
from omffd.opt.surrogate_driver import SurrogateDriver
from omffd.opt.surrogate_optimizer import SurrogateOptimizer

LOWER, UPPER = np.array([-5.0, 0.0]), np.array([10.0, 15.0])
_B, _C, _S, _T = 5.1 / (4 * np.pi**2), 5 / np.pi, 10.0, 1 / (8 * np.pi)
FAST = dict(n_initial=10, batch_size=1, infill_pop_size=20, infill_generations=20,
            sobol_samples=0, feasibility_tol=1e-10, gradients=True)


def _model(x):
    """Branin with the constraint ``0.2 - u v <= 0``: values and analytic derivatives."""
    x = np.atleast_2d(x)
    h = x[:, 1] - _B * x[:, 0] ** 2 + _C * x[:, 0] - 6.0
    df = np.c_[2 * h * (-2 * _B * x[:, 0] + _C) - _S * (1 - _T) * np.sin(x[:, 0]), 2 * h]
    u, v = (x[:, 0] + 5) / 15, x[:, 1] / 15
    return (branin(x), branin_constraint(x)[:, None], df[:, None, :],
            np.c_[-v / 15, -u / 15][:, None, :])


def _fd(x, h=1e-6):
    """Central differences of the objective and the constraint of `_model` at `x` (2,)."""
    def values(y):
        f, c, _, _ = _model(y)
        return np.r_[f.ravel(), c.ravel()]

    cols = [(values(x + h * e) - values(x - h * e)) / (2 * h) for e in np.eye(2)]
    return np.array(cols).T


def test_model_derivatives_match_finite_differences():
    for x in ([1.0, 2.0], [9.5, 3.1], [-4.0, 14.0]):
        _, _, df, dc = _model(np.array(x))
        np.testing.assert_allclose(np.r_[df[0], dc[0]], _fd(np.array(x)), rtol=1e-6, atol=1e-6)


def _reference():
    """The constrained global minimum, by SLSQP from 50 starts on the analytic functions."""
    best = None
    for x0 in np.random.default_rng(0).uniform(LOWER, UPPER, (50, 2)):
        r = minimize(lambda x: _model(x)[0][0], x0, jac=lambda x: _model(x)[2][0, 0],
                     method="SLSQP", bounds=list(zip(LOWER, UPPER)),
                     constraints=[{"type": "ineq", "fun": lambda x: -_model(x)[1][0],
                                   "jac": lambda x: -_model(x)[3][0]}],
                     options={"ftol": 1e-15, "maxiter": 500})
        if r.success and (best is None or r.fun < best.fun):
            best = r
    return best.x


def _run(opt, model=_model, stop=None):
    """Ask and tell until the end; return the number of points evaluated."""
    n = 0
    while True:
        X = opt.ask()
        if X.shape[0] == 0 or (stop is not None and n >= stop):
            return n
        f, c, df, dc = model(X)
        opt.tell(X, f, c, df=df, dc=dc)
        n += X.shape[0]


def _optimizer(seed, polish=0.3, **options):
    return SurrogateOptimizer(LOWER, UPPER, 1, [-np.inf], [0.0], max_evaluations=30, seed=seed,
                              gradient_polish=polish, **{**FAST, **options})


def test_polish_reaches_the_constrained_optimum_where_the_kriging_alone_does_not():
    ref = _reference()
    np.testing.assert_allclose(ref, [9.542388, 3.094402], atol=1e-6)
    for seed in range(3):
        errors = {}
        for polish in (0.0, 0.3):
            opt = _optimizer(seed, polish)
            _run(opt)
            res = opt.result()
            errors[polish] = np.abs(res.x[res.best_index] - ref).max()
            assert res.n_evaluations <= 30
        assert errors[0.3] < 1e-6, (seed, errors)
        assert errors[0.0] > 1e-4, (seed, errors)


def test_polish_points_are_samples_counted_with_a_gradient_each():
    opt = _optimizer(1)
    _run(opt)
    res, s = opt.result(), opt.samples
    phases = [h["phase"] for h in opt.history]
    polish = [h for h in opt.history if h["phase"] == "polish"]
    assert "infill" in phases and len(polish) >= 3
    assert res.n_evaluations == 30 and res.n_gradients == 30 == len(s)
    # one sample per polish entry, in the cycle of its entry, with its derivatives
    for h in polish:
        i = np.flatnonzero(s.cycle == h["cycle"])
        assert i.size == 1 and s.has_gradient[i[0]]
    assert opt.polish.starts and all(s.source[i] == "evaluated" for i in opt.polish.starts)
    assert not opt.polish.polish  # the SLSQP thread ended with the run


@pytest.mark.parametrize("k", [22, 26])
def test_resumed_run_replays_the_polish_and_evaluates_the_same_points(k):
    full = _optimizer(2)
    _run(full)
    s = full.samples
    assert np.sum(s.cycle > s.cycle[k - 1]) > 0  # the polish runs past sample k
    again = _optimizer(2)
    again.resume(s.x[:k], s.f[:k], s.c[:k], s.success[:k], s.df[:k], s.dc[:k])
    n = _run(again)
    assert n == 30 - k
    np.testing.assert_array_equal(again.samples.x, s.x)
    assert again.samples.source.tolist() == ["restart"] * k + ["evaluated"] * (30 - k)
    assert again.polish.starts == full.polish.starts


def test_a_failed_polish_evaluation_ends_the_polish_and_the_run_goes_on():
    opt = _optimizer(1, polish=0.5, ei_tol=0.0)  # ei_tol 0: no convergence, the whole budget
    failed = []

    def failing(X):  # the second point of the first polish fails
        f, c, df, dc = _model(X)
        run = opt.polish.polish
        if run is not None and run.n_requested == 2 and not failed:
            failed.append(len(opt.samples))
            f = np.full_like(f, np.nan)
        return f, c, df, dc

    _run(opt, failing)
    res = opt.result()
    assert res.n_evaluations == 30 and not res.failed
    assert failed and np.flatnonzero(~opt.samples.success).tolist() == failed
    # the failure ended the polish: an infill cycle follows it
    after = [h["phase"] for h in opt.history if h["n_evaluations"] > failed[0] + 1]
    assert after and after[0] == "infill"
    assert len(opt.polish.starts) >= 1 and opt.polish.polish is None


def test_polish_without_a_gradient_ends_and_the_budget_is_spent():
    def no_gradient(X):
        f, c, df, dc = _model(X)
        return f, c, np.full_like(df, np.nan), dc

    opt = _optimizer(0, polish=0.5, ei_tol=0.0)
    assert _run(opt, no_gradient) == 30  # no sample has a gradient: no polish starts
    assert opt.polish.starts == []


def test_gradient_polish_options_are_checked():
    with pytest.raises(ValueError, match="`polish_derivatives='model'` needs `gradients=True`"):
        _optimizer(0, gradients=False, polish_derivatives="model")
    with pytest.raises(ValueError, match="Option `polish_derivatives` must be one of"):
        _optimizer(0, polish_derivatives="exact")
    with pytest.raises(ValueError, match="Option `gradient_polish` must lie in"):
        _optimizer(0, polish=1.5)
    with pytest.raises(ValueError, match="`gradient_polish` needs one objective, got 2"):
        SurrogateOptimizer(LOWER, UPPER, 2, gradient_polish=0.3, seed=0)
    # without the model's derivatives the polish takes the kriging's ("auto")
    assert _optimizer(0, gradients=False).polish.kriging is not None
    assert _optimizer(0).polish.kriging is None
    assert _optimizer(0, polish_derivatives="kriging").polish.kriging is not None
    assert _optimizer(0, polish=0.0, gradients=False).polish.kriging is None  # no polish


def test_slsqp_worker_reaches_the_kkt_point_and_asks_each_point_once():
    def model(x):
        return np.sum((x - 2.0) ** 2), [x.sum()], 2.0 * (x - 2.0), [[1.0, 1.0]]

    x0 = np.zeros(2)
    polish = GradientPolish(x0, model(x0), [0.0, 0.0], [1.8, 1.8], [-np.inf], [3.0], 8.0)
    asked = []
    while (x := polish.request()) is not None:
        asked.append(x)
        polish.answer(*model(x))
    np.testing.assert_allclose(polish.best_x, [1.5, 1.5], atol=1e-10)
    assert len({a.tobytes() for a in asked}) == len(asked) == polish.n_requested
    assert not polish.running


def test_slsqp_worker_stops_with_a_request_pending_and_on_a_failure():
    def model(x):
        return float(np.sum(x**2)), [], 2.0 * x, np.zeros((0, 2))

    x0 = np.array([0.9, 0.7])
    polish = GradientPolish(x0, model(x0), [-1.0, -1.0], [1.0, 1.0])
    assert polish.request() is not None
    polish.stop()
    assert not polish.running and polish.message == "stopped" and polish.request() is None
    polish = GradientPolish(x0, model(x0), [-1.0, -1.0], [1.0, 1.0])
    polish.request()
    polish.answer(np.nan, [], [0.0, 0.0], np.zeros((0, 2)))
    assert polish.request() is None and polish.message == "failed evaluation"
    with pytest.raises(RuntimeError, match="`answer` without a pending `request`"):
        polish.answer(1.0)


class _Branin(om.ExplicitComponent):
    def setup(self):
        self.add_input("x", np.zeros(2))
        self.add_output("f", 0.0)
        self.add_output("g", 0.0)
        self.declare_partials("*", "x")

    def compute(self, inputs, outputs):
        f, g, _, _ = _model(inputs["x"])
        outputs["f"], outputs["g"] = f[0], g[0, 0]

    def compute_partials(self, inputs, partials):
        _, _, df, dc = _model(inputs["x"])
        partials["f", "x"], partials["g", "x"] = df[0], dc[0]


def _driver_problem(path, **options):
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("m", _Branin(), promotes=["*"])
    prob.model.add_design_var("x", lower=LOWER, upper=UPPER, ref=10.0)
    prob.model.add_objective("f", ref=2.0)
    prob.model.add_constraint("g", upper=0.0)
    prob.driver = SurrogateDriver(**{**FAST, "max_evaluations": 30, "seed": 1,
                                     "gradient_polish": 0.3, "progress": False, **options})
    prob.driver.add_recorder(om.SqliteRecorder(str(path)))
    prob.setup()
    return prob


def test_driver_polish_reaches_the_optimum_and_a_restart_replays_it(tmp_path):
    prob = _driver_problem(tmp_path / "a.sql")
    prob.run_driver()
    prob.cleanup()
    res = prob.driver.optimization_result
    assert res.n_evaluations == 30 and res.n_gradients == 30
    np.testing.assert_allclose(res.x_model[res.best_index], _reference(), atol=1e-6)
    again = _driver_problem(tmp_path / "b.sql", restart_from=str(tmp_path / "a.sql"))
    again.run_driver()
    res2 = again.driver.optimization_result
    assert res2.n_evaluations == 0 and res2.source.tolist() == ["restart"] * 30
    np.testing.assert_allclose(res2.x, res.x, rtol=0, atol=1e-12)



def test_polish_phase_judges_feasibility_with_the_run_tolerance():
    from omffd.opt.optimizer_space import OptimizerSpace
    from omffd.opt.polish_phase import PolishPhase
    from omffd.opt.sample_set import SampleSet

    space = OptimizerSpace([0.0], [1.0], 1, [0.5], [np.inf])  # one constraint c >= 0.5
    phase = PolishPhase(space, {"gradient_polish": 0.5, "polish_stall": None,
                                "feasibility_tol": 1e-3, "max_evaluations": 6,
                                "gradients": True})
    s = SampleSet(1, 1)
    for x in (0.6, 0.8, 0.9):
        s.add([x], (x - 0.3) ** 2, [x], True, "evaluated", 0, df=[2.0 * (x - 0.3)],
              dc=[[1.0]])
    assert phase.next_point(s) is not None
    # SLSQP's points on an active constraint miss it by round-off: the polish's best
    # feasible point is judged as the run judges its samples (not by a tighter default)
    assert phase.polish.feasibility_tol == 1e-3
    phase.stop()
