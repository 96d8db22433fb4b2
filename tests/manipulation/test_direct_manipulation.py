import numpy as np
import pytest

import omffd
from omffd.cases.airfoil import section3_airfoil
from omffd.manipulation.constraints import LinearConstraint
from omffd.mesh.naca import naca4


def affine_field(points, matrix, shift):
    return points @ np.asarray(matrix).T + shift


def skew(dim, rng, size=1e-3):
    a = rng.standard_normal((dim, dim)) * size
    return a - a.T


# ---------------------------------------------------------------- Section III (the paper's case)
@pytest.fixture(scope="module")
def section3():
    return {r.name: r for r in section3_airfoil()}


def test_section3_every_method_meets_the_pilots(section3):
    for r in section3.values():
        assert r.pilot_rmse <= 1e-10, r.name


def test_section3_box_energy_is_a_rigid_rotation_up_to_linearization(section3):
    box = section3["physics, box energy (Eq. 34)"]
    ref = section3["reference: infinitesimal rotation"]
    linear = section3["direct linear (Eq. 18)"]
    np.testing.assert_allclose(box.deformed, ref.deformed, atol=1e-10)
    assert box.rigid_deviation <= ref.rigid_deviation + 1e-10
    assert linear.rigid_deviation >= 3 * box.rigid_deviation


def test_section3_damping_keeps_the_rotation_where_omega_is_one(section3):
    damped = section3["physics, box energy, damping (Eq. 35)"]
    ref = section3["reference: infinitesimal rotation"]
    np.testing.assert_allclose(damped.deformed, ref.deformed, atol=1e-10)


def test_section3_frozen_border_distorts_the_rotation(section3):
    frozen = section3["physics, box energy, frozen border, B-spline"]
    box = section3["physics, box energy (Eq. 34)"]
    assert frozen.rigid_deviation > 2 * box.rigid_deviation


# ---------------------------------------------------------------- properties
ENERGIES = ["box", "points"]


def _dm(lat, pilots, method, energy, **kw):
    if energy == "points":
        pts = lat.evaluate(np.random.default_rng(3).random((400, lat.dim)))
        energy = omffd.EnergyDomain.points(pts, np.full(len(pts), 1.0 / len(pts)))
    return omffd.DirectManipulation(lat, pilots, method=method, energy=energy, **kw)


@pytest.mark.parametrize("method", ["linear", "physics"])
def test_zero_pilot_displacement_gives_zero_lattice_displacement(any_lattice, method, rng):
    pilots = any_lattice.evaluate(rng.uniform(0.2, 0.8, (4, any_lattice.dim)))
    dm = omffd.DirectManipulation(any_lattice, pilots, method=method)
    np.testing.assert_array_equal(dm.solve(np.zeros((4, any_lattice.dim))), 0.0)


@pytest.mark.parametrize("energy", ENERGIES)
def test_affine_strain_free_motion_is_reproduced_exactly(any_lattice, energy, rng):
    dim = any_lattice.dim
    npil = 3 if dim == 2 else 4
    pilots = any_lattice.evaluate(rng.uniform(0.2, 0.8, (npil, dim)))
    dm = _dm(any_lattice, pilots, "physics", energy)
    mat, shift = skew(dim, rng), rng.standard_normal(dim) * 1e-3
    dP = dm.solve(affine_field(pilots, mat, shift))
    cps = any_lattice.control_points.reshape(-1, dim)
    np.testing.assert_allclose(dP, affine_field(cps, mat, shift), atol=1e-13)
    x = any_lattice.evaluate(rng.random((50, dim)))
    emb = any_lattice.embed(x)
    np.testing.assert_allclose(emb.displacement(dP), affine_field(x, mat, shift), atol=1e-13)


def test_direct_linear_is_not_strain_free():
    """The property above is the physics method's: the minimum-norm answer is not affine."""
    lat = omffd.Lattice.box([0, 0], [2, 1], (8, 6))
    pilots = np.array([[0.5, 0.5], [1.5, 0.5], [1.0, 0.8]])
    dm = omffd.DirectManipulation(lat, pilots, method="linear")
    dP = dm.solve(pilots @ np.array([[0, -1e-3], [1e-3, 0]]).T)
    cps = lat.control_points.reshape(-1, 2)
    assert np.abs(dP - cps @ np.array([[0, -1e-3], [1e-3, 0]]).T).max() > 1e-4


@pytest.mark.parametrize("method", ["linear", "physics"])
def test_result_does_not_depend_on_length_unit(method, rng, wavy_net):
    cp = wavy_net((6, 5, 4), [0, 0, 0], [2, 1, 1])
    pilots = omffd.Lattice(cp).evaluate(rng.uniform(0.2, 0.8, (5, 3)))
    dX = rng.standard_normal((5, 3)) * 0.01
    dp1 = omffd.DirectManipulation(omffd.Lattice(cp), pilots, method=method,
                                   freeze=["i-"]).solve(dX)
    dp2 = omffd.DirectManipulation(omffd.Lattice(cp * 1000.0), pilots * 1000.0, method=method,
                                   freeze=["i-"]).solve(dX * 1000.0)
    np.testing.assert_allclose(dp2, dp1 * 1000.0, rtol=1e-8, atol=1e-10 * np.abs(dp2).max())


def test_linear_method_is_the_pseudo_inverse(rng):
    lat = omffd.Lattice.box([0, 0], [1, 1], (6, 6))
    pilots = rng.uniform(0.1, 0.9, (5, 2))
    dX = rng.standard_normal((5, 2)) * 0.01
    dm = omffd.DirectManipulation(lat, pilots, method="linear")
    b = lat.embed(pilots).blending.toarray()
    np.testing.assert_allclose(dm.solve(dX), np.linalg.pinv(b) @ dX, atol=1e-14)


def test_as_many_pilots_as_control_points_interpolates_exactly(rng):
    lat = omffd.Lattice.box([0, 0], [1, 1], (4, 4), degree=2)
    g = (np.arange(4) + 0.5) / 4
    pilots = np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2)
    dX = rng.standard_normal((16, 2)) * 0.01
    for method in ("linear", "physics"):
        dm = omffd.DirectManipulation(lat, pilots, method=method)
        dP = dm.solve(dX)
        assert dm.pilot_rmse(dX, dP) < 1e-13
        assert not dm.least_squares


def test_more_pilots_than_control_points_is_least_squares(rng):
    lat = omffd.Lattice.box([0, 0], [1, 1], (3, 3), degree=2)
    pilots = rng.uniform(0.05, 0.95, (20, 2))
    dX = rng.standard_normal((20, 2)) * 0.01
    b = lat.embed(pilots).blending.toarray()
    for method in ("linear", "physics"):
        dm = omffd.DirectManipulation(lat, pilots, method=method)
        assert dm.least_squares
        np.testing.assert_allclose(dm.solve(dX), np.linalg.pinv(b) @ dX, atol=1e-13)


def test_more_pilots_than_free_points_keeps_frozen_border(rng):
    lat = omffd.Lattice.box([0, 0], [1, 1], (5, 5), degree=2)
    pilots = rng.uniform(0.3, 0.7, (15, 2))
    dX = rng.standard_normal((15, 2)) * 0.01
    dm = omffd.DirectManipulation(lat, pilots, method="linear", freeze="all")
    dP = dm.solve(dX)
    border = lat.border_indices("all")
    np.testing.assert_array_equal(dP[border], 0.0)
    inner = np.setdiff1d(np.arange(lat.n), border)
    b = lat.embed(pilots).blending.toarray()[:, inner]
    np.testing.assert_allclose(dP[inner], np.linalg.pinv(b) @ dX, atol=1e-13)


@pytest.mark.parametrize("method", ["linear", "physics"])
def test_frozen_border_does_not_move(method, rng):
    lat = omffd.Lattice.box([0, 0, 0], [1, 1, 1], (6, 6, 5))
    pilots = rng.uniform(0.3, 0.7, (3, 3))
    dP = omffd.DirectManipulation(lat, pilots, method=method, freeze="all").solve(
        rng.standard_normal((3, 3)) * 0.01)
    np.testing.assert_array_equal(dP[lat.border_indices("all")], 0.0)
    faces = omffd.DirectManipulation(lat, pilots, method=method, freeze=["i-", "k+"]).solve(
        rng.standard_normal((3, 3)) * 0.01)
    np.testing.assert_array_equal(faces[lat.border_indices(["i-", "k+"])], 0.0)
    if method == "physics":  # the energy moves control points far from the pilots too
        assert np.abs(faces[lat.border_indices(["i+"])]).max() > 0


def test_symmetry_plane_keeps_zero_normal_displacement(rng):
    lat = omffd.Lattice.box([0, 0, 0], [2, 1.5, 1], (6, 6, 5))
    pilots = np.array([[0.3, 0.0, 0.5], [1.7, 0.0, 0.5], [1.0, 1.2, 0.6]])
    dX = np.array([[0.0, 0.0, 0.05], [0.0, 0.0, 0.0], [0.02, 0.0, 0.03]])
    for method in ("linear", "physics"):
        dm = omffd.DirectManipulation(lat, pilots, method=method, symmetry=("y", 0.0))
        dP = dm.solve(dX)
        on_plane = np.flatnonzero(lat.control_points.reshape(-1, 3)[:, 1] == 0.0)
        assert on_plane.size == 30
        assert np.abs(dP[on_plane, 1]).max() <= 1e-12
        assert np.abs(dP[on_plane][:, [0, 2]]).max() > 1e-3  # they still move in-plane
        x = np.c_[rng.random((100, 1)) * 2, np.zeros(100), rng.random((100, 1))]
        assert np.abs(lat.embed(x).deform(dP)[:, 1]).max() <= 1e-12


def test_pilot_mask_leaves_components_free(rng):
    lat = omffd.Lattice.box([0, 0], [2, 1], (8, 6))
    pilots = np.array([[0.5, 0.5], [1.5, 0.5]])
    mask = np.array([[False, True], [True, True]])
    dm = omffd.DirectManipulation(lat, pilots, pilot_mask=mask)
    dX = np.array([[123.0, 0.05], [0.0, 0.0]])  # the masked-out 123 is ignored
    dP = dm.solve(dX)
    got = lat.embed(pilots).displacement(dP)
    np.testing.assert_allclose(got[0, 1], 0.05, atol=1e-14)
    np.testing.assert_allclose(got[1], 0.0, atol=1e-14)
    assert abs(got[0, 0]) < 1.0
    assert dm.operator[:, 0].max() == 0.0


def test_variable_stiffness_energies_meet_pilots_and_p0_is_uniform(rng):
    lat = omffd.Lattice.box([-0.5, -0.5], [1.5, 0.5], (10, 10))
    nodes = rng.uniform([-0.5, -0.5], [1.5, 0.5], (2000, 2))
    vols = rng.uniform(0.5, 2.0, 2000) * 1e-3
    pilots = np.array([[0.0, 0.0], [1.0, 0.0]])
    dX = np.array([[0.0, 0.1], [0.0, 0.0]])
    e38 = omffd.EnergyDomain.mesh_nodes(nodes, vols, p=1.0)
    e38_p0 = omffd.EnergyDomain.mesh_nodes(nodes, vols, p=0.0)
    e39 = omffd.EnergyDomain.points(nodes, vols)
    foil = naca4("0012", 51)
    e40 = omffd.EnergyDomain.distance(nodes, vols, foil, p=1.0)
    results = {}
    for name, e in dict(e38=e38, e38_p0=e38_p0, e39=e39, e40=e40).items():
        dm = omffd.DirectManipulation(lat, pilots, energy=e, freeze="all")
        dP = dm.solve(dX)
        assert dm.pilot_rmse(dX, dP) < 1e-12
        results[name] = dP
    np.testing.assert_allclose(results["e38_p0"], results["e39"], atol=1e-12)
    assert np.abs(results["e38"] - results["e39"]).max() > 1e-6
    assert np.abs(results["e40"] - results["e39"]).max() > 1e-6


# ---------------------------------------------------------------- sensitivities (Eq. (37))
@pytest.mark.parametrize("method", ["linear", "physics"])
def test_operator_and_mesh_sensitivity_match_finite_differences(any_lattice, method, rng):
    dim = any_lattice.dim
    pilots = any_lattice.evaluate(rng.uniform(0.2, 0.8, (4, dim)))
    dm = omffd.DirectManipulation(any_lattice, pilots, method=method, freeze=["i-"])
    dX = rng.standard_normal((4, dim)) * 0.01
    h = 1e-5
    fd = np.empty((any_lattice.n * dim, 4 * dim))
    for j in range(4 * dim):
        e = np.zeros(4 * dim)
        e[j] = h
        fd[:, j] = (dm.solve(dX + e.reshape(4, dim)) - dm.solve(dX - e.reshape(4, dim))).ravel()
    fd /= 2 * h
    np.testing.assert_allclose(dm.operator, fd, rtol=1e-6, atol=1e-9 * np.abs(fd).max())
    x = any_lattice.evaluate(rng.random((30, dim)))
    emb = any_lattice.embed(x)
    sens = dm.sensitivity(emb, 2, dim - 1)
    e = np.zeros((4, dim))
    e[2, dim - 1] = h
    fdm = (emb.deform(dm.solve(dX + e)) - emb.deform(dm.solve(dX - e))) / (2 * h)
    np.testing.assert_allclose(sens, fdm, rtol=1e-6, atol=1e-9 * np.abs(fdm).max())


# ---------------------------------------------------------------- linear constraints
def test_linear_constraint_holds(rng):
    lat = omffd.Lattice.box([0, 0], [1, 1], (6, 6))
    pilots = np.array([[0.3, 0.5], [0.7, 0.5]])
    w = np.zeros((1, lat.n * 2))
    w[0, 1::2] = 1.0  # the sum of vertical control displacements
    dm = omffd.DirectManipulation(lat, pilots, constraints=[LinearConstraint(w, [0.02])])
    dP = dm.solve(np.array([[0, 0.05], [0, 0.0]]))
    assert dP[:, 1].sum() == pytest.approx(0.02, abs=1e-13)
    dP = dm.solve(np.array([[0, 0.05], [0, 0.0]]), dV=[0.0])
    assert abs(dP[:, 1].sum()) < 1e-13
    np.testing.assert_allclose(dm.constraint_operator[:, 0] * 0.02,
                               (dm.solve(np.zeros((2, 2)), dV=[0.02])).ravel(), atol=1e-14)
