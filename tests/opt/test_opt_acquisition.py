import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.stats import norm

from omffd.opt.acquisition import (
    expected_improvement,
    log_expected_improvement,
    log_probability_of_feasibility,
    probability_of_feasibility,
)


def test_expected_improvement_matches_closed_form_for_moderate_z():
    mean = np.linspace(-3, 3, 41)
    std = np.full_like(mean, 0.7)
    z = (0.2 - mean) / std
    ref = std * (z * norm.cdf(z) + norm.pdf(z))
    np.testing.assert_allclose(expected_improvement(mean, std, 0.2), ref, rtol=1e-10)


def test_expected_improvement_matches_monte_carlo():
    rng = np.random.default_rng(0)
    y = 1.0 + 0.5 * rng.standard_normal(2_000_000)
    mc = np.mean(np.maximum(0.8 - y, 0.0))
    assert expected_improvement(1.0, 0.5, 0.8) == pytest.approx(mc, rel=5e-3)


@settings(max_examples=100, deadline=None)
@given(st.floats(-1e6, 1e6), st.floats(1e-6, 1e3))
def test_log_expected_improvement_is_finite_for_any_positive_std(mean, std):
    assert np.isfinite(log_expected_improvement(mean, std, 0.0))


def test_log_expected_improvement_decreases_monotonically_deep_in_the_tail():
    mean = np.logspace(0, 9, 400)
    lei = log_expected_improvement(mean, 1.0, 0.0)
    assert np.all(np.isfinite(lei))
    assert np.all(np.diff(lei) < 0)


def test_log_expected_improvement_agrees_with_asymptotic_expansion_for_large_negative_z():
    z = -40.0
    # h(z) ~ phi(z) / z^2 (1 - 3 / z^2 + ...)
    expected = -0.5 * z**2 - 0.5 * np.log(2 * np.pi) - 2 * np.log(-z) + np.log1p(-3 / z**2)
    assert log_expected_improvement(-z, 1.0, 0.0) == pytest.approx(expected, rel=1e-6)


def test_expected_improvement_with_zero_std_is_the_plain_improvement():
    np.testing.assert_allclose(expected_improvement([0.0, 2.0], [0.0, 0.0], 1.0), [1.0, 0.0])


def test_probability_of_feasibility_matches_normal_cdf_one_and_two_sided():
    np.testing.assert_allclose(probability_of_feasibility([0.0, 1.0, -1.0], 1.0),
                               norm.cdf([0.0, -1.0, 1.0]))
    np.testing.assert_allclose(probability_of_feasibility(0.5, 2.0, -1.0, 1.0),
                               norm.cdf(0.25) - norm.cdf(-0.75))
    assert log_probability_of_feasibility(60.0, 1.0) == pytest.approx(norm.logcdf(-60.0))


def test_negative_std_is_rejected():
    with pytest.raises(ValueError, match="`std` must be non-negative"):
        expected_improvement(0.0, -1.0, 0.0)


def test_log_ei_is_finite_and_exact_over_the_whole_tail():
    mpmath = pytest.importorskip("mpmath")
    mpmath.mp.dps = 50
    z = -np.logspace(0, 9, 20001)  # standardized improvements down to -1e9
    got = log_expected_improvement(0.0, 1.0, z)
    assert np.all(np.isfinite(got)) and np.all(np.diff(got) < 0)
    for zi in (-1.5, -7.0, -40.0, -999.0, -1001.0, -3e4, -5.2e7, -1e9):
        x = mpmath.mpf(zi)
        ref = float(mpmath.log(x * mpmath.ncdf(x) + mpmath.npdf(x)))
        assert log_expected_improvement(0.0, 1.0, zi) == pytest.approx(ref, rel=1e-14)


def test_log_ei_broadcasts_an_array_of_thresholds_and_minus_inf_gives_minus_inf():
    got = log_expected_improvement(np.zeros((3, 1)), 1.0, np.array([[-np.inf, 0.0, 1.0]]))
    assert got.shape == (3, 3) and np.all(np.isneginf(got[:, 0]))
    np.testing.assert_allclose(got[:, 1], np.log(norm.pdf(0.0)), rtol=1e-15)
