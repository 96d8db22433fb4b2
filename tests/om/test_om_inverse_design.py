"""Inverse design by an OpenMDAO optimizer: NACA 0012 pilots moved to match the RAE 2822.

The seed paper deforms a NACA 0012 toward an RAE 2822 with 23 pilot points (Sec. IV.G,
Fig. 17). Here 24 pilots (leading and trailing edge fixed, 11 on each surface moving in y
only) are the design variables of SLSQP (``ScipyOptimizeDriver``) with analytic reverse-mode
totals, minimizing the sum of squared y differences to the RAE 2822 over the 200 surface
points of the NACA 0012 (target interpolated at the original x stations).
"""

import numpy as np
import openmdao.api as om
import pytest

import omffd
from omffd.data import rae2822
from omffd.mesh.naca import naca4, naca4_thickness
from omffd.om import FFDGroup

STATIONS = np.array([0.02, 0.06, 0.12, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9])


def rae2822_surfaces():
    """Upper and lower surfaces, leading edge to trailing edge (Selig-ordered file)."""
    xy = rae2822()
    le = int(np.argmin(xy[:, 0]))
    return xy[: le + 1][::-1], xy[le:]


class SquaredYErrorComp(om.ExplicitComponent):
    """``err = sum_i (y_i - y_target,i)^2`` with sparse analytic partials."""

    def initialize(self):
        self.options.declare("target", types=np.ndarray)

    def setup(self):
        n = self.options["target"].size
        self.add_input("airfoil", shape=(n, 2))
        self.add_output("err")
        self.declare_partials("err", "airfoil", rows=np.zeros(n, int), cols=2 * np.arange(n) + 1)

    def compute(self, inputs, outputs):
        outputs["err"] = np.sum((inputs["airfoil"][:, 1] - self.options["target"]) ** 2)

    def compute_partials(self, inputs, partials):
        partials["err", "airfoil"] = 2.0 * (inputs["airfoil"][:, 1] - self.options["target"])


@pytest.fixture(scope="module")
def inverse_design():
    foil = naca4("0012", 101)[:-1]  # 200 points, trailing edge once
    upper = np.arange(foil.shape[0]) <= 100  # rows 0..100: trailing edge -> leading edge
    up, lo = rae2822_surfaces()
    target = np.where(upper, np.interp(foil[:, 0], up[:, 0], up[:, 1]),
                      np.interp(foil[:, 0], lo[:, 0], lo[:, 1]))
    yt = naca4_thickness(STATIONS, 0.12)
    pilots = np.vstack([[0.0, 0.0], [1.0, 0.0], np.c_[STATIONS, yt], np.c_[STATIONS, -yt]])
    dv_mask = np.zeros(pilots.shape, dtype=bool)
    dv_mask[2:, 1] = True  # leading and trailing edge fixed, the others move in y only
    lat = omffd.Lattice.box([-0.05, -0.1], [1.05, 0.1], (10, 5), degree=3)

    prob = om.Problem()
    prob.model.add_subsystem("ffd", FFDGroup(space=lat, pilots=pilots,
                                             points={"airfoil": foil}, dv_mask=dv_mask),
                             promotes=["*"])
    prob.model.add_subsystem("shape_error", SquaredYErrorComp(target=target), promotes=["*"])
    prob.model.add_design_var("pilot_disp", lower=-0.05, upper=0.05)
    prob.model.add_objective("err", ref=1e-4)
    prob.driver = om.ScipyOptimizeDriver(optimizer="SLSQP", tol=1e-12, maxiter=200, disp=False)
    prob.setup(mode="rev")
    result = prob.run_driver()
    y = prob.get_val("airfoil")[:, 1]

    # the exact optimum: the objective is linear least squares in the design variables
    ffd = prob.model.ffd
    sel = np.flatnonzero(dv_mask.ravel())
    lin = ffd.lattice_to_airfoil.embeddings["airfoil"].blending
    dP_dv = ffd.manipulation.operator[:, sel].reshape(lat.n, 2, sel.size)[:, 1]
    best, *_ = np.linalg.lstsq(lin @ dP_dv, target - foil[:, 1], rcond=None)
    best_y = foil[:, 1] + lin @ dP_dv @ best
    return dict(prob=prob, result=result, rms=np.sqrt(np.mean((y - target) ** 2)),
                initial_rms=np.sqrt(np.mean((foil[:, 1] - target) ** 2)),
                best_rms=np.sqrt(np.mean((best_y - target) ** 2)), max=np.abs(y - target).max())


def test_inverse_design_slsqp_converges_to_the_least_squares_optimum(inverse_design):
    res = inverse_design["result"]
    nit = inverse_design["prob"].driver._scipy_optimize_result.nit
    print(f"\nNACA 0012 -> RAE 2822, 22 design variables: SLSQP {nit} iterations, "
          f"{res.deriv_evals} gradients, {res.model_evals} model runs; RMS shape error "
          f"{inverse_design['rms']:.3e} (initial {inverse_design['initial_rms']:.3e}, "
          f"least-squares optimum {inverse_design['best_rms']:.3e}), max "
          f"{inverse_design['max']:.3e} chords")
    assert res.success
    # converged: the optimizer reaches the exact linear least-squares optimum
    assert inverse_design["rms"] <= inverse_design["best_rms"] * (1 + 1e-6) + 1e-12


def test_inverse_design_removes_nearly_all_of_the_shape_difference(inverse_design):
    # measured 1.10e-4 chords (from 7.62e-3): the residual is the part of the RAE 2822 that
    # 22 pilots on a 10 x 5 cubic lattice cannot represent, mostly near the leading edge
    assert inverse_design["rms"] < 0.02 * inverse_design["initial_rms"]
    assert inverse_design["rms"] < 2e-4
