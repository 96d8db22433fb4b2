"""The OpenMDAO mesh component on an RBF space (explicit and matrix-free partials)."""

import numpy as np
import pytest

om = pytest.importorskip("openmdao.api")

from omffd.om.lattice_to_mesh_comp import LatticeToMeshComp  # noqa: E402
from omffd.rbf import RBFSpace  # noqa: E402


@pytest.mark.parametrize("max_explicit_size", [30_000, 10])
def test_lattice_to_mesh_comp_partials_on_rbf_centres(max_explicit_size):
    from openmdao.utils.assert_utils import assert_check_partials

    g = np.linspace(0.0, 1.0, 5)
    space = RBFSpace(np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2))
    pts = np.random.default_rng(0).random((50, 2)) * 1.4 - 0.2
    prob = om.Problem()
    prob.model.add_subsystem("c", LatticeToMeshComp(space=space, points={"mesh": pts},
                                                    max_explicit_size=max_explicit_size),
                             promotes=["*"])
    prob.setup(force_alloc_complex=True)
    dP = np.random.default_rng(1).standard_normal((25, 2)) * 0.01
    prob.set_val("lattice_disp", dP)
    prob.run_model()
    np.testing.assert_allclose(prob.get_val("mesh"), space.embed(pts).deform(dP), atol=1e-14)
    data = prob.check_partials(out_stream=None, method="cs")
    assert_check_partials(data, atol=1e-8, rtol=1e-8)
