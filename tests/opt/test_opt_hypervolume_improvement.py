import numpy as np
import pytest

from omffd.opt.hypervolume_improvement import (
    expected_hypervolume_improvement,
    log_expected_hypervolume_improvement,
)
from omffd.opt.hypervolume_indicator import hypervolume, non_dominated_boxes


def _front(rng, n, m):
    d = np.abs(rng.normal(size=(n, m)))
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def _hvi_by_boxes(y, lower, upper):
    """Hypervolume improvement of each row of y from the box decomposition."""
    return np.prod(np.maximum(upper[None] - np.maximum(lower[None], y[:, None]), 0.0),
                   axis=2).sum(axis=1)


@pytest.mark.parametrize("m", [2, 3])
def test_improvement_from_the_boxes_equals_the_hypervolume_difference(m):
    rng = np.random.default_rng(m)
    front, ref = _front(rng, 15, m), np.full(m, 1.2)
    y = rng.random((60, m)) * 1.3 - 0.1
    lower, upper = non_dominated_boxes(front, ref)
    expected = [hypervolume(np.vstack([front, yi]), ref) - hypervolume(front, ref) for yi in y]
    np.testing.assert_allclose(_hvi_by_boxes(y, lower, upper), expected, rtol=1e-12,
                               atol=1e-15)


@pytest.mark.parametrize("m", [2, 3])
def test_ehvi_without_spread_is_the_hypervolume_improvement(m):
    rng = np.random.default_rng(10 + m)
    front, ref = _front(rng, 10, m), np.full(m, 1.1)
    y = rng.random((30, m))
    got = expected_hypervolume_improvement(y, 0.0, front, ref)
    expected = [hypervolume(np.vstack([front, yi]), ref) - hypervolume(front, ref) for yi in y]
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("m", [2, 3])
def test_ehvi_equals_a_monte_carlo_mean_of_the_improvement(m):
    rng = np.random.default_rng(20 + m)
    front, ref = _front(rng, 8, m), np.full(m, 1.2)
    lower, upper = non_dominated_boxes(front, ref)
    mean = rng.random((4, m))
    std = 0.05 + 0.3 * rng.random((4, m))
    got = expected_hypervolume_improvement(mean, std, front, ref)
    for i in range(4):
        y = mean[i] + std[i] * rng.standard_normal((200_000, m))
        hvi = _hvi_by_boxes(y, lower, upper)
        err = 4 * hvi.std() / np.sqrt(hvi.size)
        assert abs(got[i] - hvi.mean()) <= err


def _mp_ehvi_2d(mu, s, front, ref):
    """EHVI of one 2-D prediction in 60-digit arithmetic, from the same box formula."""
    mpmath = pytest.importorskip("mpmath")
    mpmath.mp.dps = 60

    def ei(t, mu_d, s_d):
        if t == -np.inf:
            return mpmath.mpf(0)
        z = (mpmath.mpf(t) - mu_d) / s_d
        return s_d * (z * mpmath.ncdf(z) + mpmath.npdf(z))

    lower, upper = non_dominated_boxes(front, ref)
    mu = [mpmath.mpf(v) for v in mu]
    s = [mpmath.mpf(v) for v in s]
    total = mpmath.mpf(0)
    for lo, up in zip(lower, upper):
        term = mpmath.mpf(1)
        for d in range(2):
            term *= ei(up[d], mu[d], s[d]) - ei(lo[d], mu[d], s[d])
        total += term
    return float(mpmath.log(total))


@pytest.mark.parametrize("mu, s", [
    ((0.6, 0.6), (0.1, 0.1)),        # near the front
    ((5.0, 5.0), (0.1, 0.1)),        # far behind it: EHVI ~ exp(-1500)
    ((3.0, 0.2), (0.05, 0.02)),      # beyond the reference in one objective only
    ((40.0, 40.0), (0.5, 0.3)),      # log EHVI ~ -1e4
])
def test_log_ehvi_has_no_cancellation_in_the_tails(mu, s):
    front, ref = np.array([[0.2, 0.8], [0.5, 0.5], [0.8, 0.2]]), np.array([1.0, 1.0])
    got = log_expected_hypervolume_improvement(np.array([mu]), np.array([s]), front, ref)[0]
    assert np.isfinite(got)
    assert got == pytest.approx(_mp_ehvi_2d(mu, s, front, ref), rel=1e-9)


def test_log_ehvi_of_an_empty_front_is_the_product_of_the_improvements_below_ref():
    mean, std = np.array([[0.3, 0.4, 0.5]]), np.array([[0.2, 0.1, 0.3]])
    from omffd.opt.acquisition import log_expected_improvement

    expected = sum(log_expected_improvement(mean[0, d], std[0, d], 1.0) for d in range(3))
    got = log_expected_hypervolume_improvement(mean, std, np.zeros((0, 3)), np.ones(3))
    assert got[0] == pytest.approx(float(expected), rel=1e-13)


def test_ehvi_rejects_bad_shapes():
    with pytest.raises(ValueError, match=r"`ref` must have shape \(2,\) or \(3,\)"):
        log_expected_hypervolume_improvement(np.zeros((1, 4)), 1.0, np.zeros((0, 4)), np.ones(4))
    with pytest.raises(ValueError, match=r"`mean` must have shape \(n, 2\), got \(1, 3\)"):
        log_expected_hypervolume_improvement(np.zeros((1, 3)), 1.0, np.zeros((0, 2)), np.ones(2))
    with pytest.raises(ValueError, match="`std` must be non-negative"):
        log_expected_hypervolume_improvement(np.zeros((1, 2)), -1.0, np.zeros((0, 2)), np.ones(2))
