"""Exact derivatives of the infill polish's criteria, checked against central differences."""

import numpy as np
import pytest
from smt.surrogate_models import KRG

from omffd.opt.acquisition import (
    log_expected_improvement,
    log_expected_improvement_gradient,
    log_probability_of_feasibility,
    log_probability_of_feasibility_gradient,
)
from omffd.opt.gradient_kriging import GradientKriging
from omffd.opt.infill import _criterion_derivatives, _objectives
from omffd.opt.infill_cycle import _derivatives
from omffd.opt.kriging_predictor import KrigingPredictor
from omffd.opt.local_search import local_minimize
from omffd.opt.surrogate import KrigingSurrogate

RNG = np.random.default_rng(0)
X = RNG.random((15, 3))
Y = np.sin(8 * X[:, 0]) * np.cos(5 * X[:, 1]) + np.sin(4 * X[:, 2])


def _central(func, x, h=1e-6):
    """Central differences of ``func`` (returns (n, ...)) by each coordinate of `x` (n, d)."""
    cols = [(func(x + h * e) - func(x - h * e)) / (2 * h) for e in np.eye(x.shape[1])]
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("corr", ["squar_exp", "abs_exp", "pow_exp", "matern52", "matern32"])
def test_predictor_mean_and_variance_derivatives_match_central_differences(corr):
    mdl = KRG(print_global=False, corr=corr, seed=0)
    mdl.set_training_values(X, Y)
    mdl.train()
    pred = KrigingPredictor.from_smt(mdl)
    x = np.random.default_rng(1).random((4, 3))
    mean, var, dmean, dvar = pred.predict_derivatives(x)
    ref_mean, ref_var = pred.predict(x)
    np.testing.assert_allclose(mean, ref_mean, rtol=1e-13)
    np.testing.assert_allclose(var, ref_var, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(dmean, _central(lambda u: pred.predict(u)[0], x), rtol=1e-6,
                               atol=1e-8)
    np.testing.assert_allclose(dvar, _central(lambda u: pred.predict(u)[1], x), rtol=1e-6,
                               atol=1e-8)


def _surrogate(model="KRG", corr="squar_exp"):
    lower, upper = np.array([-1.0, 0.0, 2.0]), np.array([1.0, 5.0, 3.0])
    x = lower + X * (upper - lower)
    y = np.c_[Y, np.cos(3 * X[:, 0] + 4 * X[:, 1] - 5 * X[:, 2]) * 4.0]
    sur = KrigingSurrogate(lower, upper, model=model, n_start=1, n_comp=2, corr=corr, seed=0)
    return sur.fit(x, y), lower, upper


@pytest.mark.parametrize("model", ["KRG", "KPLS"])
def test_surrogate_derivatives_are_in_the_design_space_and_its_units(model):
    sur, lower, upper = _surrogate(model)
    assert sur.has_derivatives
    x = lower + np.random.default_rng(2).random((5, 3)) * (upper - lower)
    mean, std, dmean, dstd = sur.predict_derivatives(x)
    ref_mean, ref_std = sur.predict(x)
    np.testing.assert_allclose(mean, ref_mean, rtol=1e-12)
    np.testing.assert_allclose(std, ref_std, rtol=1e-9)
    np.testing.assert_allclose(dmean, _central(lambda u: sur.predict(u)[0], x), rtol=1e-6,
                               atol=1e-7)
    np.testing.assert_allclose(dstd, _central(lambda u: sur.predict(u)[1], x), rtol=1e-6,
                               atol=1e-7)


def test_surrogate_predicted_by_smt_has_no_derivatives():
    sur, lower, _ = _surrogate(corr="squar_sin_exp")
    assert not sur.has_derivatives
    with pytest.raises(ValueError, match="`predict_derivatives` needs every response"):
        sur.predict_derivatives(lower[None])


@pytest.mark.parametrize("z", [-2000.0, -50.0, -5.0, -1.2, -0.5, 0.0, 3.0, 20.0])
def test_log_ei_derivatives_match_central_differences_in_every_regime(z):
    s, f_min = 2.0, 0.3
    m = np.array([f_min - z * s])
    dm, ds = log_expected_improvement_gradient(m, s, f_min)
    h = 1e-6 * max(1.0, abs(m[0]))
    fd_m = (log_expected_improvement(m + h, s, f_min) - log_expected_improvement(m - h, s,
                                                                                 f_min)) / (2 * h)
    fd_s = (log_expected_improvement(m, s + 1e-6, f_min)
            - log_expected_improvement(m, s - 1e-6, f_min)) / 2e-6
    np.testing.assert_allclose(dm, fd_m, rtol=1e-6)
    # atol: the differences' rounding, eps |log EI| / 1e-6 (|log EI| is 200 at z = 20)
    np.testing.assert_allclose(ds, fd_s, rtol=1e-5, atol=1e-7)


def test_log_ei_derivatives_are_zero_without_spread():
    dm, ds = log_expected_improvement_gradient([1.0, 0.0], [0.0, 1.0], -np.inf)
    assert dm.tolist() == [0.0, 0.0] and ds.tolist() == [0.0, 0.0]


def _settings(lower, upper, u_failed, mode="mean"):
    # con_lower, con_upper, mode, pof_min, lower, span, u_failed, failure_radius
    return (np.array([-1.0]), np.array([0.5]), mode, 0.1, lower, upper - lower, u_failed,
            0.3)


def _predictions(sur):
    """The polish's ``predict`` and ``predict_derivatives``: response 0, response 1 / 4."""
    def predict(x):
        m, s = sur.predict(x)
        return m[:, 0], s[:, 0], m[:, 1:] / 4.0, s[:, 1:] / 4.0

    def predict_derivatives(x):
        m, s, dm, ds = sur.predict_derivatives(x)
        return (m[:, 0], s[:, 0], m[:, 1:] / 4.0, s[:, 1:] / 4.0, dm[:, 0], ds[:, 0],
                dm[:, 1:] / 4.0, ds[:, 1:] / 4.0)

    return predict, predict_derivatives


@pytest.mark.parametrize("mode", ["mean", "pof"])
@pytest.mark.parametrize("j", [0, 1])
def test_polish_criteria_derivatives_match_central_differences(j, mode):
    sur, lower, upper = _surrogate()
    predict, predict_derivatives = _predictions(sur)
    u_failed = np.array([[0.5, 0.5, 0.5]])
    settings = _settings(lower, upper, u_failed, mode)
    f_min = float(np.min(sur.predict(lower + X * (upper - lower))[0][:, 0]))
    crit = _objectives(predict, f_min, *settings, margin=1.0)
    grad = _criterion_derivatives(predict_derivatives, f_min, *settings, margin=1.0)(j)
    x = lower + np.random.default_rng(3).random((6, 3)) * (upper - lower)
    obj, g, dobj, dg = grad(x)
    ref_f, ref_g = crit(x)
    assert g.shape == (6, 2)  # the constraint (interval side or log PoF) and the failure ball
    np.testing.assert_allclose(obj, ref_f[:, j], rtol=1e-12)
    np.testing.assert_allclose(g, ref_g, rtol=1e-12)
    np.testing.assert_allclose(dobj, _central(lambda u: crit(u)[0][:, j], x), rtol=1e-5,
                               atol=1e-6)
    np.testing.assert_allclose(dg, _central(lambda u: crit(u)[1], x), rtol=1e-5, atol=1e-6)


@pytest.mark.parametrize("m, s, lo, hi", [(0.3, 0.5, -np.inf, 0.0), (5.0, 0.5, -np.inf, 0.0),
                                          (-3.0, 0.2, -1.0, 1.0), (0.2, 2.0, -1.0, 1.0),
                                          (30.0, 1.0, -np.inf, 0.0), (-0.5, 0.3, 0.0, np.inf)])
def test_log_pof_derivatives_match_central_differences(m, s, lo, hi):
    dm, ds = log_probability_of_feasibility_gradient(m, s, lo, hi)
    h = 1e-6
    fd_m = (log_probability_of_feasibility(m + h, s, lo, hi)
            - log_probability_of_feasibility(m - h, s, lo, hi)) / (2 * h)
    fd_s = (log_probability_of_feasibility(m, s + h, lo, hi)
            - log_probability_of_feasibility(m, s - h, lo, hi)) / (2 * h)
    np.testing.assert_allclose(dm, fd_m, rtol=1e-6)
    np.testing.assert_allclose(ds, fd_s, rtol=1e-6)


def test_log_pof_derivatives_are_zero_without_spread():
    dm, ds = log_probability_of_feasibility_gradient([1.0, -1.0], [0.0, 0.0])
    assert dm.tolist() == [0.0, 0.0] and ds.tolist() == [0.0, 0.0]


def test_gek_derivatives_match_central_differences():
    lower, upper = np.array([-1.0, 0.0, 2.0]), np.array([1.0, 5.0, 3.0])
    x = lower + X * (upper - lower)
    y = np.c_[Y, np.cos(3 * X[:, 0] + 4 * X[:, 1] - 5 * X[:, 2])]
    arg = 3 * X[:, 0] + 4 * X[:, 1] - 5 * X[:, 2]
    dy = np.stack([np.c_[8 * np.cos(8 * X[:, 0]) * np.cos(5 * X[:, 1]),
                         -5 * np.sin(8 * X[:, 0]) * np.sin(5 * X[:, 1]), 4 * np.cos(4 * X[:, 2])],
                   -np.sin(arg)[:, None] * [3.0, 4.0, -5.0]], axis=1) / (upper - lower)
    dy[::2] = np.nan  # every other sample without its derivatives
    sur = GradientKriging(lower, upper, seed=0).fit(x, y, dy)
    assert sur.has_derivatives
    xt = lower + np.random.default_rng(2).random((5, 3)) * (upper - lower)
    mean, std, dmean, dstd = sur.predict_derivatives(xt)
    ref_mean, ref_std = sur.predict(xt)
    np.testing.assert_allclose(mean, ref_mean, rtol=1e-12)
    np.testing.assert_allclose(std, ref_std, rtol=1e-12)
    np.testing.assert_allclose(dmean, _central(lambda u: sur.predict(u)[0], xt), rtol=1e-6,
                               atol=1e-7)
    np.testing.assert_allclose(dstd, _central(lambda u: sur.predict(u)[1], xt), rtol=1e-6,
                               atol=1e-7)


def test_local_minimize_with_exact_derivatives_reaches_the_same_optimum_in_one_point_calls():
    def f(x):
        return np.sum((x - 2.0) ** 2, axis=1), x[:, :1] + x[:, 1:] - 3.0

    def grad(x):
        return (np.sum((x - 2.0) ** 2, axis=1), x[:, :1] + x[:, 1:] - 3.0, 2.0 * (x - 2.0),
                np.ones((x.shape[0], 1, 2)))

    calls = []
    x, obj, g, n = local_minimize(f, [[0.0, 0.0]], [0.0, 0.0], [1.8, 1.8],
                                  gradient=lambda x: calls.append(x.shape[0]) or grad(x))
    np.testing.assert_allclose(x, [[1.5, 1.5]], atol=1e-10)
    assert n == len(calls) and set(calls) == {1}
    x_fd, _, _, _ = local_minimize(f, [[0.0, 0.0]], [0.0, 0.0], [1.8, 1.8])
    np.testing.assert_allclose(x_fd, x, atol=1e-6)


def test_infill_cycle_gives_exact_derivatives_for_every_model_predicted_in_numpy():
    sur, lower, upper = _surrogate()
    assert _derivatives(sur, sur) is not None and _derivatives(sur, None) is not None
    kpls, _, _ = _surrogate("KPLS")
    assert _derivatives(kpls, kpls) is not None
    by_smt, _, _ = _surrogate(corr="squar_sin_exp")
    assert _derivatives(sur, by_smt) is None
    gek = GradientKriging(lower, upper)
    assert _derivatives(gek, None) is None  # not fitted
    gek.fit(lower + X * (upper - lower), Y)
    assert _derivatives(gek, None) is not None
    x = lower + np.random.default_rng(4).random((3, 3)) * (upper - lower)
    out = _derivatives(sur, None)(x)
    assert [a.shape for a in out] == [(3,), (3,), (3, 0), (3, 0), (3, 3), (3, 3), (3, 0, 3),
                                      (3, 0, 3)]
