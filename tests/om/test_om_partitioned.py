"""partitioned=True on one process: the same values and derivatives as the serial model."""

import numpy as np
import openmdao.api as om
import pytest
from openmdao.utils.assert_utils import assert_check_totals

import omffd
from omffd.om import FFDGroup, LatticeToMeshComp

pytestmark = [pytest.mark.filterwarnings("ignore:.*no distributed vector implementation"),
              pytest.mark.filterwarnings("ignore:Inefficient choice of derivative mode")]


def model(partitioned, mode="rev"):
    rng = np.random.default_rng(1)
    lat = omffd.Lattice.box([0.0, 0.0], [2.0, 1.0], (6, 5))
    nodes = rng.random((300, 2)) * [2.0, 1.0]
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("ffd", FFDGroup(
        space=lat, pilots=[[0.5, 0.5], [1.5, 0.5]], freeze="all", points={"mesh": nodes},
        energy=omffd.EnergyDomain.points(nodes), partitioned=partitioned), promotes=["*"])
    prob.model.add_subsystem("f", om.ExecComp("f = sum(x**2)", x=np.zeros((300, 2))))
    prob.model.connect("mesh", "f.x")
    prob.model.add_design_var("pilot_disp")
    prob.model.add_objective("f.f")
    prob.setup(mode=mode, force_alloc_complex=True)
    prob.set_val("pilot_disp", [[0.01, 0.02], [-0.02, 0.01]])
    prob.run_model()
    return prob


@pytest.mark.parametrize("mode", ["fwd", "rev"])
def test_partitioned_group_on_one_process_equals_the_serial_one(mode):
    part, ser = model(True, mode), model(False, mode)
    np.testing.assert_array_equal(part.get_val("mesh"), ser.get_val("mesh"))
    comp = part.model.ffd.lattice_to_mesh
    assert comp.matrix_free
    a = part.compute_totals(["f.f"], ["pilot_disp"])["f.f", "pilot_disp"]
    b = ser.compute_totals(["f.f"], ["pilot_disp"])["f.f", "pilot_disp"]
    np.testing.assert_allclose(a, b, rtol=1e-13)
    assert_check_totals(part.check_totals(method="cs", out_stream=None), atol=1e-8, rtol=1e-8)


def test_partitioned_leaves_openmdaos_distributed_flag_and_the_input_serial():
    lat = omffd.Lattice.box([0.0, 0.0], [1.0, 1.0], (4, 4))
    comp = LatticeToMeshComp(space=lat, points={"p": [[0.5, 0.5]]}, partitioned=True)
    assert not comp.options["distributed"]  # True would make every variable distributed
    prob = om.Problem(reports=False)
    prob.model.add_subsystem("c", comp)
    prob.setup()
    assert not comp._var_rel2meta["lattice_disp"]["distributed"]
