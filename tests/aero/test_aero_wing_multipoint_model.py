import numpy as np
import openmdao.api as om
import pytest

pytest.importorskip("openaerostruct")

from omffd.aero.wing_geometry import WingGeometry  # noqa: E402
from omffd.aero.wing_model import WingModel  # noqa: E402
from omffd.aero.wing_multipoint_model import WingMultiPointModel  # noqa: E402
from omffd.aero.wing_parameterization import WingParameterization  # noqa: E402

POINTS = {"m075": 0.75, "m080": 0.80}
OUTPUTS = ("CL", "CD", "CD_counts", "CDw_counts", "CDv_counts", "CDi_counts")


@pytest.fixture(scope="module")
def coarse():
    return WingParameterization.coarse(WingGeometry.dlr_f4())


def _two_point(par):
    prob = om.Problem(WingMultiPointModel(parameterization=par, points=POINTS), reports=False)
    model = prob.model
    model.add_design_var("pilot_disp", lower=par.lower, upper=par.upper)
    for name in POINTS:
        model.add_design_var(f"alpha_{name}", lower=-3.0, upper=2.0)
        model.add_constraint(f"{name}.CL", lower=0.5)
    model.add_objective("m075.CD_counts")
    model.add_constraint("m080.CD_counts", upper=1e3)
    prob.setup()
    return prob


def _design(par, rng):
    return par.lower + rng.uniform(0.2, 0.8, par.n_dv) * (par.upper - par.lower)


def test_each_point_equals_the_one_point_model_at_its_mach(coarse, rng):
    x = _design(coarse, rng)
    alphas = {"m075": -0.3, "m080": -1.1}
    prob = _two_point(coarse)
    prob.set_val("pilot_disp", x)
    for name, a in alphas.items():
        prob.set_val(f"alpha_{name}", a)
    prob.run_model()
    assert float(prob.get_val("volume_ratio")[0]) == pytest.approx(1.0, abs=1e-12)
    for name, mach in POINTS.items():
        one = om.Problem(WingModel(parameterization=coarse, mach=mach), reports=False)
        one.setup()
        one.set_val("pilot_disp", x)
        one.set_val("alpha", alphas[name])
        one.run_model()
        for out in OUTPUTS:
            assert prob.get_val(f"{name}.{out}") == pytest.approx(one.get_val(out), rel=1e-12)
    # the two Mach numbers differ where they should: more wave drag at 0.80
    assert prob.get_val("m080.CDw_counts")[0] > prob.get_val("m075.CDw_counts")[0]


def test_totals_of_both_points_match_finite_differences(coarse, rng):
    prob = _two_point(coarse)
    prob.set_val("pilot_disp", _design(coarse, rng))
    prob.set_val("alpha_m075", 0.4)
    prob.set_val("alpha_m080", -0.6)
    prob.run_model()
    data = prob.check_totals(method="fd", step=1e-6, form="central", out_stream=None)
    assert len(data) == 4 * 3       # (2 CD + 2 CL) x (pilot_disp, alpha_m075, alpha_m080)
    for (of, wrt), d in data.items():
        analytic, fd = d["J_rev"], d["J_fd"]
        point = of.split(".")[0]
        if wrt.startswith("alpha_") and wrt != f"alpha_{point}":
            # one point's angle of attack does not reach the other point
            assert np.all(analytic == 0.0) and np.abs(fd).max() < 1e-9, (of, wrt)
            continue
        err = np.abs(analytic - fd).max() / np.abs(fd).max()
        assert err <= 1e-5, (of, wrt, err)


@pytest.mark.parametrize("points, match", [
    ({}, "at least one flight condition"),
    ({"0.75": 0.75}, "letters and digits"),
    ({"vlm": 0.75}, "not 'ffd' or 'vlm'"),
    ({"m075": 1.2}, r"points\['m075'\]: the Mach number must be a number in \(0, 1\), got 1.2"),
    ({"m075": np.float64(-0.1)}, r"got -0.1$"),
    ({"m075": "0.75"}, "must be a number"),
])
def test_bad_points_are_named(coarse, points, match):
    with pytest.raises(ValueError, match=match):
        WingMultiPointModel(parameterization=coarse, points=points)
