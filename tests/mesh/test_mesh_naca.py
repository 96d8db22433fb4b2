import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from omffd.mesh.naca import Airfoil, naca4, naca4_airfoil, naca4_camber, naca4_thickness

# Integral over [0, 1] of the powers in the thickness formula: sqrt(x), x, x^2, x^3, x^4.
POWER_INTEGRALS = np.array([2.0 / 3.0, 1.0 / 2.0, 1.0 / 3.0, 1.0 / 4.0, 1.0 / 5.0])


def thickness_area(t, a4):
    """Exact integral of the full thickness 2 y_t over the chord."""
    coefficients = np.array([0.2969, -0.1260, -0.3516, 0.2843, a4])
    return 2.0 * 5.0 * t * float(coefficients @ POWER_INTEGRALS)


def shoelace(curve):
    x, y = curve.T
    return 0.5 * float(x @ np.roll(y, -1) - y @ np.roll(x, -1))


def test_naca0012_max_thickness_is_012_at_30_percent_chord():
    foil = naca4_airfoil("0012", 2001, spacing="uniform")
    np.testing.assert_array_equal(foil.upper[:, 0], foil.lower[:, 0])
    thickness = foil.upper[:, 1] - foil.lower[:, 1]
    i = int(np.argmax(thickness))
    assert abs(thickness[i] - 0.12) < 1e-3
    assert abs(foil.x[i] - 0.3) < 1e-3


@pytest.mark.parametrize("closed_te", [True, False])
def test_naca0012_is_symmetric(closed_te):
    foil = naca4_airfoil("0012", 81, closed_te=closed_te)
    np.testing.assert_array_equal(foil.lower[:, 0], foil.upper[:, 0])
    np.testing.assert_array_equal(foil.lower[:, 1], -foil.upper[:, 1])
    np.testing.assert_array_equal(foil.camber[:, 1], 0.0)
    curve = foil.curve
    np.testing.assert_array_equal(curve[::-1] * [1, -1], curve)  # mirror image of itself


def test_naca2412_camber_line_peaks_at_002_at_40_percent_chord():
    x = np.linspace(0.0, 1.0, 1001)
    yc, slope = naca4_camber(x, 0.02, 0.4)
    i = int(np.argmax(yc))
    assert x[i] == pytest.approx(0.4, abs=1e-12)
    assert yc[i] == pytest.approx(0.02, rel=1e-12)
    assert slope[i] == pytest.approx(0.0, abs=1e-12)
    assert yc[0] == 0.0 and yc[-1] == 0.0
    foil = naca4_airfoil("2412", 101)
    assert foil.camber[:, 1].max() <= 0.02
    assert np.all(foil.upper[1:-1, 1] > foil.lower[1:-1, 1])


def test_camber_line_is_continuous_with_continuous_slope_at_p():
    p = 0.4
    eps = 1e-9
    yc, slope = naca4_camber([p - eps, p, p + eps], 0.06, p)
    assert np.ptp(yc) < 1e-12
    # the slope is zero at p from both sides and varies like 2 m (p - x) / p^2 next to it
    assert np.abs(slope).max() <= 2.0 * 0.06 * eps / min(p, 1.0 - p) ** 2 * 1.001


@pytest.mark.parametrize("code", ["0012", "2412", "4415", "6409"])
def test_closed_trailing_edge_and_leading_edge(code):
    foil = naca4_airfoil(code, 61, chord=2.5)
    curve = foil.curve
    assert curve.shape == (2 * 61 - 1, 2)
    assert foil.le_index == 60 and foil.te_index == (0, 120)
    np.testing.assert_array_equal(curve[0], curve[-1])
    np.testing.assert_array_equal(curve[0], [2.5, 0.0])
    np.testing.assert_array_equal(curve[foil.le_index], [0.0, 0.0])
    assert naca4_thickness([1.0], 0.12)[0] == 0.0


def test_open_trailing_edge_has_the_original_thickness():
    foil = naca4_airfoil("0012", 41, closed_te=False)
    te_thickness = foil.upper[-1, 1] - foil.lower[-1, 1]
    # 2 * 5 t (0.2969 - 0.1260 - 0.3516 + 0.2843 - 0.1015) = 0.021 t
    assert te_thickness == pytest.approx(0.021 * 0.12, rel=1e-9)


@pytest.mark.parametrize(("closed_te", "a4"), [(True, -0.1036), (False, -0.1015)])
def test_naca0012_area_matches_integral_of_thickness(closed_te, a4):
    exact = thickness_area(0.12, a4)
    # closed: 0.081706, open: 0.08221 (the often-quoted 0.0822 is the open trailing edge)
    assert exact == pytest.approx(0.0817 if closed_te else 0.0822, abs=1e-4)
    areas = [shoelace(naca4("0012", n, closed_te=closed_te)) for n in (201, 401, 801)]
    assert areas[-1] == pytest.approx(exact, rel=1e-5)
    errors = np.abs(np.array(areas) - exact)
    assert errors[0] > errors[1] > errors[2]  # the polygon converges to the integral


@given(
    chord=st.floats(1e-3, 1e3),
    code=st.sampled_from(["0012", "2412", "4415", "0006", "9940"]),
)
@settings(max_examples=25, deadline=None)
def test_area_is_positive_counter_clockwise_and_scales_with_chord_squared(chord, code):
    unit = naca4_airfoil(code, 51)
    scaled = naca4_airfoil(code, 51, chord=chord)
    assert unit.area > 0.0
    assert scaled.area == pytest.approx(unit.area * chord**2, rel=1e-12)
    np.testing.assert_allclose(scaled.curve, unit.curve * chord, rtol=1e-15, atol=0.0)


def test_curve_ordering_upper_then_lower():
    foil = naca4_airfoil("2412", 31)
    curve = naca4("2412", 31)
    np.testing.assert_array_equal(curve, foil.curve)
    le = foil.le_index
    np.testing.assert_array_equal(curve[: le + 1], foil.upper[::-1])
    np.testing.assert_array_equal(curve[le:], foil.lower)
    assert np.all(np.diff(foil.x) > 0)
    assert isinstance(foil, Airfoil) and foil.code == "2412"


@pytest.mark.parametrize("spacing", ["cosine", "uniform"])
def test_spacing_stations(spacing):
    x = naca4_airfoil("0012", 11, spacing=spacing).x
    assert x[0] == 0.0 and x[-1] == 1.0
    if spacing == "uniform":
        np.testing.assert_allclose(np.diff(x), 0.1)
    else:
        np.testing.assert_allclose(x, 0.5 * (1 - np.cos(np.linspace(0, np.pi, 11))), atol=1e-15)


def test_code_accepts_naca_prefix():
    np.testing.assert_array_equal(naca4("NACA 2412", 21), naca4("2412", 21))
    np.testing.assert_array_equal(naca4("naca0012", 21), naca4("0012", 21))


@pytest.mark.parametrize("code", ["012", "00123", "00a2", "NACA 23012", ""])
def test_code_must_be_four_digits(code):
    with pytest.raises(ValueError, match=r"code must be a 4-digit string such as '0012', got"):
        naca4(code)


def test_code_must_be_a_string():
    with pytest.raises(TypeError, match=r"code must be a 4-digit string such as '0012', got int"):
        naca4(12)


def test_code_semantic_errors():
    with pytest.raises(ValueError, match=r"code '0000' has zero thickness"):
        naca4("0000")
    with pytest.raises(ValueError, match=r"code '2012' is cambered but has its maximum camber"):
        naca4("2012")


def test_argument_errors():
    with pytest.raises(ValueError, match=r"n must be at least 3 points per surface, got 2"):
        naca4("0012", 2)
    with pytest.raises(TypeError, match=r"n must be an integer number of points per surface"):
        naca4("0012", 10.0)
    with pytest.raises(ValueError, match=r"chord must be a positive length, got -1.0"):
        naca4("0012", chord=-1.0)
    with pytest.raises(ValueError, match=r"spacing must be one of \('cosine', 'uniform'\)"):
        naca4("0012", spacing="sine")
    with pytest.raises(ValueError, match=r"x must lie within \[0, 1\] chords"):
        naca4_thickness([1.5], 0.12)
    with pytest.raises(ValueError, match=r"p must lie strictly between 0 and 1 when m > 0"):
        naca4_camber([0.5], 0.02, 0.0)
