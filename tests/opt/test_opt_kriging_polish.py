"""The gradient polish without the model's derivatives: SLSQP with the kriging means'."""

import numpy as np
import pytest
from scipy.optimize import minimize

from omffd.opt.kriging_gradients import KrigingGradients
from omffd.opt.kriging_trust_polish import KrigingTrustPolish
from omffd.opt.sample_set import SampleSet
from omffd.opt.surrogate import KrigingSurrogate
from omffd.opt.surrogate_optimizer import SurrogateOptimizer

LOWER, UPPER = np.zeros(3), np.ones(3)
C_MIN = 1.1


def _model(x):
    """Smooth 3-D objective; its optimum under ``x1 + x2 >= 1.1`` has x0 on its upper bound."""
    x = np.atleast_2d(x)
    f = ((x[:, 0] - 1.3) ** 2 + (x[:, 1] - 0.3) ** 2 + (x[:, 2] - 0.6) ** 2
         + 0.5 * x[:, 0] * x[:, 1] + 0.1 * np.sin(3.0 * x[:, 2]))
    return f, (x[:, 1] + x[:, 2])[:, None]


def _reference():
    r = minimize(lambda x: _model(x)[0][0], np.full(3, 0.5), method="SLSQP",
                 bounds=list(zip(LOWER, UPPER)),
                 constraints=[{"type": "ineq", "fun": lambda x: _model(x)[1][0] - C_MIN}],
                 options={"ftol": 1e-15, "maxiter": 500})
    assert r.success
    return r.x, r.fun


def _optimizer(seed, polish, **options):
    return SurrogateOptimizer(LOWER, UPPER, 1, [C_MIN], [np.inf], n_initial=15,
                              max_evaluations=40, batch_size=1, infill_pop_size=20,
                              infill_generations=20, sobol_samples=0, feasibility_tol=1e-6,
                              gradient_polish=polish, seed=seed, ei_tol=0.0, **options)


def _run(opt):
    while True:
        X = opt.ask()
        if X.shape[0] == 0:
            return opt
        opt.tell(X, *_model(X))


def test_reference_optimum_is_on_the_bound_and_the_constraint():
    x, _ = _reference()
    assert x[0] == pytest.approx(1.0, abs=1e-12)
    assert x[1] + x[2] == pytest.approx(C_MIN, abs=1e-10)
    assert 0.05 < x[1] < 0.95 and 0.05 < x[2] < 0.95


METHODS = [{"polish_method": "slsqp"}, {"polish_method": "trust_region"},
           {"polish_method": "trust_region", "polish_neighbours": 20}]


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_kriging_polish_reaches_the_optimum_the_infill_alone_does_not(seed, method):
    x_ref, f_ref = _reference()
    gaps = {}
    for polish in (0.0, 0.5):
        res = _run(_optimizer(seed, polish, **method)).result()
        assert res.n_evaluations == 40 and res.n_gradients == 0
        gaps[polish] = res.best_f - f_ref
        if polish:
            assert res.x[res.best_index][0] == 1.0  # on the bound exactly
            np.testing.assert_allclose(res.x[res.best_index], x_ref, atol=1e-3)
    # within 1e-7 of the optimum (below it by at most the feasibility tolerance's worth)
    assert -1e-6 < gaps[0.5] < 1e-7, gaps
    assert gaps[0.0] > 1e-6, gaps


@pytest.mark.parametrize("method", METHODS)
def test_kriging_polish_points_are_samples_and_a_resumed_run_replays_them(method):
    full = _run(_optimizer(0, 0.5, **method))
    s = full.samples
    polish = [h for h in full.history if h["phase"] == "polish"]
    assert polish and all(np.sum(s.cycle == h["cycle"]) == 1 for h in polish)
    assert not s.has_gradient.any() and full.polish.polish is None
    first = int(np.flatnonzero(np.isin(s.cycle, [h["cycle"] for h in polish]))[0])
    k = first + 1  # the resumed run replays the first polish point, then evaluates the rest
    assert k < 40
    again = _optimizer(0, 0.5, **method)
    again.resume(s.x[:k], s.f[:k], s.c[:k], s.success[:k])
    _run(again)
    np.testing.assert_array_equal(again.samples.x, s.x)
    assert again.samples.source.tolist() == ["restart"] * k + ["evaluated"] * (40 - k)
    assert again.polish.starts == full.polish.starts


class _ThroughSMT:
    """A fitted KrigingSurrogate seen as one without NumPy derivatives (as KPLS is)."""

    has_derivatives = False

    def __init__(self, sur):
        self._sur, self.lower, self.upper = sur, sur.lower, sur.upper

    def predict(self, x):
        return self._sur.predict(x)


def test_differences_of_the_mean_match_the_exact_kriging_derivatives():
    rng = np.random.default_rng(0)
    x = rng.random((20, 3))
    y = np.c_[_model(x)[0], np.sin(4.0 * x[:, 1]) * x[:, 2]]
    sur = KrigingSurrogate(LOWER, UPPER, seed=0).fit(x, y)
    for p in (np.array([0.3, 0.6, 0.2]), np.array([1.0, 0.4, 0.0])):  # inside; on bounds
        exact = sur.predict_derivatives(p[None])[2][0]
        diff = KrigingGradients.gradient(_ThroughSMT(sur), p)
        np.testing.assert_allclose(diff, exact, rtol=1e-6, atol=1e-6 * np.abs(exact).max())


def test_kriging_gradients_keep_the_hyperparameters_until_the_samples_grow():
    s = SampleSet(3, 1)
    grads = KrigingGradients(lambda: KrigingSurrogate(LOWER, UPPER, seed=0), 0.5)
    for x in np.random.default_rng(1).random((10, 3)):
        f, c = _model(x)
        s.add(x, f[0], c[0], True, "evaluated", 0)
    grads.at(s, 0)
    assert grads.n_optimized == 10
    for x in np.random.default_rng(2).random((6, 3)):
        f, c = _model(x)
        s.add(x, f[0], c[0], True, "evaluated", 0)
        grads.at(s, -1)
    assert grads.n_optimized == 15  # kept through 14 samples (< 1.5 x 10), optimized at 15


def test_kriging_gradients_of_the_nearest_samples_fit_those_only():
    s = SampleSet(3, 1)
    for x in np.random.default_rng(3).random((30, 3)):
        f, c = _model(x)
        s.add(x, f[0], c[0], True, "evaluated", 0)
    grads = KrigingGradients(lambda: KrigingSurrogate(LOWER, UPPER, seed=0), 0.1, neighbours=12)
    sur, sur_c = grads.models(s, s.x[5])
    near = np.argsort(np.linalg.norm(s.x - s.x[5], axis=1))[:12]
    np.testing.assert_allclose(sur.predict(s.x[near])[0][:, 0], s.f[near, 0], atol=1e-6)
    far = np.setdiff1d(np.arange(30), near)
    assert np.abs(sur.predict(s.x[far])[0][:, 0] - s.f[far, 0]).max() > 1e-3  # not fitted


def test_options_of_the_trust_region_polish_are_checked():
    with pytest.raises(ValueError, match="Option `polish_method` must be one of"):
        _optimizer(0, 0.5, polish_method="cobyla")
    with pytest.raises(ValueError, match=r"Option `polish_neighbours` must lie in \[2"):
        _optimizer(0, 0.5, polish_neighbours=1)
    with pytest.raises(ValueError, match=r"Option `polish_delta` must lie in"):
        _optimizer(0, 0.5, polish_method="trust_region", polish_delta=2.0)


def test_trust_region_steps_ask_and_answer_in_turn():
    def fit():
        return KrigingSurrogate(LOWER, UPPER, seed=0).fit(x, _model(x)[0]), None

    x = np.random.default_rng(0).random((12, 3))
    with pytest.raises(ValueError, match="`delta_min` must lie in"):
        KrigingTrustPolish(x[0], 1.0, [], fit, LOWER, UPPER, delta0=0.1, delta_min=0.2)
    polish = KrigingTrustPolish(x[0], float(_model(x[0])[0][0]), [], fit, LOWER, UPPER)
    with pytest.raises(RuntimeError, match="`answer` without a pending `request`"):
        polish.answer(1.0)
    p = polish.request()
    assert p is not None and np.all(np.abs(p - x[0]) <= 0.1 + 1e-12)  # inside the box
    with pytest.raises(RuntimeError, match="`request` before the `answer`"):
        polish.request()
    polish.answer(np.inf)  # not usable: the box shrinks to half the step, the centre stays
    assert polish.delta == pytest.approx(0.5 * np.abs(p - x[0]).max(), rel=1e-12)
    assert 0 < polish.delta <= 0.05 and np.array_equal(polish.best_x, x[0])
    polish.stop()
    assert polish.request() is None and polish.message == "stopped"


def _driver_problem(path, **options):
    import openmdao.api as om

    from omffd.opt.surrogate_driver import SurrogateDriver

    prob = om.Problem(reports=False)
    prob.model.add_subsystem("m", om.ExecComp(
        ["f = (x[0] - 1.3)**2 + (x[1] - 0.3)**2 + (x[2] - 0.6)**2 + 0.5 * x[0] * x[1]"
         " + 0.1 * sin(3 * x[2])", "g = x[1] + x[2]"], x=np.zeros(3)), promotes=["*"])
    prob.model.add_design_var("x", lower=0.0, upper=1.0)
    prob.model.add_objective("f")
    prob.model.add_constraint("g", lower=C_MIN)
    prob.driver = SurrogateDriver(n_initial=15, max_evaluations=40, batch_size=1,
                                  infill_pop_size=20, infill_generations=20, sobol_samples=0,
                                  feasibility_tol=1e-6, gradient_polish=0.5, seed=1, ei_tol=0.0,
                                  polish_method="trust_region", polish_neighbours=20,
                                  progress=False, **options)
    prob.driver.add_recorder(om.SqliteRecorder(str(path)))
    prob.setup()
    return prob


def test_driver_kriging_polish_reaches_the_optimum_and_a_restart_replays_it(tmp_path):
    _, f_ref = _reference()
    prob = _driver_problem(tmp_path / "a.sql")
    prob.run_driver()
    prob.cleanup()
    res = prob.driver.optimization_result
    assert res.n_evaluations == 40 and res.n_gradients == 0
    assert any(h["phase"] == "polish" for h in res.history)
    assert -1e-6 < res.best_f - f_ref < 1e-7
    again = _driver_problem(tmp_path / "b.sql", restart_from=str(tmp_path / "a.sql"))
    again.run_driver()
    res2 = again.driver.optimization_result
    assert res2.n_evaluations == 0 and res2.source.tolist() == ["restart"] * 40
    np.testing.assert_allclose(res2.x, res.x, rtol=0, atol=1e-12)
