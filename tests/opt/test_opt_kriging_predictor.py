import numpy as np
import pytest
from smt.surrogate_models import KPLS, KPLSK, KRG
from smt.surrogate_models.krg_based.krg_sampling import covariance_matrix

from omffd.opt.kriging_predictor import KrigingPredictor
from omffd.opt.surrogate import KrigingSurrogate


def _trained(cls=KRG, n=60, d=4, **kwargs):
    rng = np.random.default_rng(3)
    x = rng.random((n, d))
    y = np.sin(3 * x).sum(axis=1) + x[:, 0] ** 2
    mdl = cls(print_global=False, n_start=1, seed=0, **kwargs)
    mdl.set_training_values(x, (y - y.mean()) / y.std())
    mdl.train()
    return mdl, x


@pytest.mark.parametrize("cls, corr, kwargs", [
    (KRG, "squar_exp", {}), (KRG, "abs_exp", {}), (KRG, "pow_exp", {"pow_exp_power": 1.5}),
    (KRG, "matern52", {}), (KRG, "matern32", {}), (KPLS, "squar_exp", {"n_comp": 2}),
    (KPLS, "abs_exp", {"n_comp": 2}), (KPLS, "pow_exp", {"n_comp": 3, "pow_exp_power": 1.5})])
def test_predictor_equals_smt_mean_variance_and_covariance(cls, corr, kwargs):
    mdl, x = _trained(cls, corr=corr, **kwargs)
    pred = KrigingPredictor.from_smt(mdl)
    assert pred is not None
    xt = np.vstack([np.random.default_rng(7).random((40, x.shape[1])), x[:3]])
    mean, var = pred.predict(xt)
    # the variance is sigma2 (1 - r' R^-1 r + ...): its rounding error scales with sigma2
    scale = float(mdl.optimal_par["sigma2"][0])
    np.testing.assert_allclose(mean, mdl.predict_values(xt).ravel(), rtol=0, atol=1e-10)
    np.testing.assert_allclose(var, mdl.predict_variances(xt).ravel(), rtol=0,
                               atol=1e-10 * scale)
    np.testing.assert_allclose(pred.covariance(xt[:10]), covariance_matrix(mdl, xt[:10]),
                               rtol=0, atol=1e-10 * scale)
    assert np.all(var[-3:] < 1e-6 * scale) and np.all(var[:-3] > 0)  # samples known


def test_predictor_declines_the_models_it_does_not_reproduce():
    assert KrigingPredictor.from_smt(_trained(KPLSK, n_comp=2)[0]) is None
    assert KrigingPredictor.from_smt(_trained(KPLS, eval_n_comp=True)[0]) is None
    assert KrigingPredictor.from_smt(_trained(poly="linear")[0]) is None
    assert KrigingPredictor.from_smt(_trained(corr="squar_sin_exp")[0]) is None


@pytest.mark.parametrize("model", ["KRG", "KPLS"])
def test_surrogate_predicts_krg_and_kpls_in_numpy_as_smt_does(model):
    rng = np.random.default_rng(0)
    x = rng.random((30, 3))
    y = np.c_[np.sum(x**2, 1), np.sin(4 * x[:, 0]) + x[:, 1]]
    sur = KrigingSurrogate([0] * 3, [1] * 3, model=model, n_comp=2, seed=0).fit(x, y)
    assert all(p is not None for p in sur._predictors)
    xt = rng.random((25, 3))
    mean, std = sur.predict(xt)
    ref_mean = np.column_stack([m.predict_values(xt).ravel() for m in sur._models])
    ref_var = np.column_stack([m.predict_variances(xt).ravel() for m in sur._models])
    scale = np.ptp(y, axis=0)
    # the mean is beta + r' gamma: its rounding error is a few eps |r|' |gamma|, which a
    # nearly singular correlation matrix (large gamma, as KPLS's small thetas give) makes
    # larger than 1e-10 of the range
    rounding = np.array([np.max(np.abs(p._correlation(xt)) @ np.abs(p.gamma)) * p.y_std
                         for p in sur._predictors]) * sur._y_std * 1e-15
    assert np.all(np.abs(mean - (ref_mean * sur._y_std + sur._y_mean))
                  <= np.maximum(1e-10 * scale, rounding))
    assert np.all(np.abs(std**2 - np.maximum(ref_var, 0) * sur._y_std**2) <= 1e-10 * scale**2)
