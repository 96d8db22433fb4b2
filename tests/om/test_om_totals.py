"""Total derivatives through pilot -> lattice -> mesh -> function, and large-N reverse mode."""

import tracemalloc

import numpy as np
import openmdao.api as om
import pytest
from openmdao.utils.assert_utils import assert_check_partials, assert_check_totals

import omffd
from omffd.mesh.naca import naca4
from omffd.om import FFDGroup

TOL = dict(atol=1e-6, rtol=1e-6)


class PanelNormalComp(om.ExplicitComponent):
    """An aerodynamic-like function of a closed 2-D curve.

    ``f = sum_j w_j (n_j . u)^2 / c`` with ``n_j`` the (unnormalized) outward normal of panel
    ``j`` (vertex ``j`` to ``j + 1``), ``u`` a free-stream direction and ``w_j`` weights: a
    quadratic, panel-wise "pressure" functional with analytic partials.
    """

    def initialize(self):
        self.options.declare("n", types=int)
        self.options.declare("alpha", default=0.05, types=float)

    def setup(self):
        n = self.options["n"]
        self.add_input("airfoil", shape=(n, 2))
        self.add_output("f")
        self.declare_partials("f", "airfoil")
        self._w = 1.0 + 0.5 * np.sin(np.arange(n))
        a = self.options["alpha"]
        self._u = np.array([np.cos(a), np.sin(a)])

    def _s(self, x):
        d = np.roll(x, -1, axis=0) - x
        return d[:, 1] * self._u[0] - d[:, 0] * self._u[1]

    def compute(self, inputs, outputs):
        outputs["f"] = np.sum(self._w * self._s(inputs["airfoil"]) ** 2)

    def compute_partials(self, inputs, partials):
        g = 2.0 * self._w * self._s(inputs["airfoil"])
        gd = np.stack([-g * self._u[1], g * self._u[0]], axis=1)  # df / d(panel vector)
        partials["f", "airfoil"] = (np.roll(gd, 1, axis=0) - gd).reshape(1, -1)


class WeightedSumComp(om.ExplicitComponent):
    """``f = sum w * x`` over a large point set, with one sparse constant row of partials."""

    def initialize(self):
        self.options.declare("weights", types=np.ndarray)

    def setup(self):
        w = self.options["weights"]
        self.add_input("mesh", shape=w.shape)
        self.add_output("f")
        self.declare_partials("f", "mesh", rows=np.zeros(w.size, int), cols=np.arange(w.size),
                              val=w.ravel())

    def compute(self, inputs, outputs):
        outputs["f"] = np.sum(self.options["weights"] * inputs["mesh"])


def airfoil_problem(max_explicit_size, mode):
    foil = naca4("0012", 61)[:-1]
    lat = omffd.Lattice.box([-0.2, -0.3], [1.2, 0.3], (10, 8), degree=3)
    pilots = np.array([[0.0, 0.0], [1.0, 0.0], [0.25, 0.06], [0.6, -0.05], [0.6, 0.05]])
    prob = om.Problem()
    prob.model.add_subsystem("ffd", FFDGroup(space=lat, pilots=pilots, points={"airfoil": foil},
                                             max_explicit_size=max_explicit_size),
                             promotes=["*"])
    prob.model.add_subsystem("aero", PanelNormalComp(n=foil.shape[0]), promotes=["*"])
    prob.model.add_design_var("pilot_disp", lower=-0.1, upper=0.1)
    prob.model.add_objective("f")
    prob.setup(mode=mode, force_alloc_complex=True)
    rng = np.random.default_rng(7)
    prob.set_val("pilot_disp", rng.normal(0, 0.01, pilots.shape))
    prob.run_model()
    return prob


@pytest.mark.filterwarnings("ignore:Inefficient choice of derivative mode")
@pytest.mark.parametrize("mode", ["fwd", "rev"])
@pytest.mark.parametrize("max_explicit_size", [0, 100_000], ids=["matrix-free", "explicit"])
def test_totals_pilot_to_lattice_to_airfoil_to_function_match_fd(max_explicit_size, mode):
    prob = airfoil_problem(max_explicit_size, mode)
    assert prob.model.ffd.lattice_to_airfoil.matrix_free is (max_explicit_size == 0)
    data = prob.check_totals(method="fd", form="central", step=1e-6, out_stream=None)
    assert_check_totals(data, **TOL)


def test_panel_normal_function_partials_match_complex_step():
    prob = airfoil_problem(100_000, "rev")
    data = prob.check_partials(method="cs", includes=["aero"], out_stream=None)
    assert_check_partials(data, **TOL)


def test_rev_totals_at_1e5_points_do_not_form_a_dense_mesh_jacobian():
    n_points, q = 100_000, 10
    rng = np.random.default_rng(0)
    lat = omffd.Lattice.box([0, 0, 0], [4.0, 2.0, 1.0], (10, 10, 10), degree=3)
    pts = rng.random((n_points, 3)) * [4.0, 2.0, 1.0]
    pilots = rng.random((q, 3)) * [3.0, 1.5, 0.8] + [0.5, 0.25, 0.1]
    weights = rng.random((n_points, 3))
    prob = om.Problem()
    prob.model.add_subsystem("ffd", FFDGroup(space=lat, pilots=pilots, points={"mesh": pts}),
                             promotes=["*"])
    prob.model.add_subsystem("obj", WeightedSumComp(weights=weights), promotes=["*"])
    prob.model.add_design_var("pilot_disp")
    prob.model.add_objective("f")
    prob.setup(mode="rev")
    prob.set_val("pilot_disp", rng.normal(0, 0.01, (q, 3)))
    prob.run_model()
    mesh_comp = prob.model.ffd.lattice_to_mesh
    assert mesh_comp.matrix_free
    assert mesh_comp._jacobian is None  # no partials stored for the mesh component

    tracemalloc.start()
    totals = prob.compute_totals()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    dense_bytes = n_points * 3 * q * 3 * 8  # a dense (N*dim) x (q*dim) Jacobian: 72 MB
    print(f"compute_totals peak allocation {peak / 1e6:.2f} MB (dense: {dense_bytes / 1e6:.0f} MB)")
    assert peak < dense_bytes / 4, f"compute_totals allocated {peak / 1e6:.1f} MB"

    emb = mesh_comp.embeddings["mesh"]
    dm = prob.model.ffd.manipulation
    expected = (emb.rmatvec(weights).ravel() @ dm.operator).reshape(1, -1)
    np.testing.assert_allclose(totals["f", "pilot_disp"], expected, rtol=1e-12, atol=1e-12)
