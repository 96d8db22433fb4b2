import numpy as np
import pytest

import omffd
from omffd.manipulation.constraints import AreaConstraint
from omffd.manipulation.corotational import CorotationalManipulation
from omffd.mesh.naca import naca4


def rotation_2d(theta):
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s], [s, c]])


@pytest.fixture(scope="module")
def section3():
    foil = naca4("0012", 101)[:-1]
    lat = omffd.Lattice.box([-0.5, -0.5], [1.5, 0.5], (10, 10))
    pilots = np.array([[0.0, 0.0], [1.0, 0.0]])
    return foil, lat, pilots


def test_30_degree_rotation_is_rigid(section3):
    """Issue 4's large-deformation case: the linear energy is off by ~0.012 chord."""
    foil, lat, pilots = section3
    rot = rotation_2d(-np.pi / 6)  # about the trailing edge, leading edge up
    te = pilots[1]
    dX = (pilots - te) @ rot.T + te - pilots
    exact = (foil - te) @ rot.T + te
    emb = lat.embed(foil)
    linear = emb.deform(omffd.DirectManipulation(lat, pilots).solve(dX))
    assert 0.01 < np.linalg.norm(linear - exact, axis=1).max() < 0.02
    cm = CorotationalManipulation(lat, pilots)
    dP = cm.solve(dX)
    assert np.linalg.norm(emb.deform(dP) - exact, axis=1).max() <= 1e-4
    assert np.linalg.norm(emb.deform(dP) - exact, axis=1).max() <= 1e-10
    assert cm.pilot_rmse(dX, dP) <= 1e-12
    assert len(cm.history) <= 10


def test_small_displacements_agree_with_the_linear_method(section3):
    _, lat, pilots = section3
    cm = CorotationalManipulation(lat, pilots)
    for eps in (1e-3, 1e-4):
        dX = np.array([[0.0, eps], [0.0, 0.0]])
        lin = cm.linear.solve(dX)
        diff = np.abs(cm.solve(dX) - lin).max()
        assert diff <= 10 * eps**2  # second order in the displacement


def test_zero_and_translation(section3):
    _, lat, pilots = section3
    cm = CorotationalManipulation(lat, pilots)
    np.testing.assert_array_equal(cm.solve(np.zeros((2, 2))), 0.0)
    dP = cm.solve(np.array([[3.0, -2.0], [3.0, -2.0]]))
    np.testing.assert_allclose(dP, np.tile([3.0, -2.0], (lat.n, 1)), atol=1e-12)


def test_finite_rotation_in_3d_is_reproduced(rng):
    lat = omffd.Lattice.box([0, 0, 0], [2, 1, 1], (6, 5, 5))
    pilots = np.array([[0.5, 0.3, 0.5], [1.5, 0.4, 0.5], [1.0, 0.8, 0.3], [1.0, 0.5, 0.8]])
    axis = np.array([1.0, 2.0, 0.5])
    axis /= np.linalg.norm(axis)
    k = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    rot = np.eye(3) + np.sin(0.7) * k + (1 - np.cos(0.7)) * k @ k
    centre = np.array([1.0, 0.5, 0.5])
    dX = (pilots - centre) @ rot.T + centre - pilots
    cm = CorotationalManipulation(lat, pilots)
    dP = cm.solve(dX)
    cps = lat.control_points.reshape(-1, 3)
    np.testing.assert_allclose(dP, (cps - centre) @ rot.T + centre - cps, atol=1e-10)


def test_rejects_geometric_constraints(section3):
    foil, lat, pilots = section3
    with pytest.raises(ValueError, match="linear constraints only"):
        CorotationalManipulation(lat, pilots, constraints=[AreaConstraint(foil)])


def test_frozen_border_is_kept(section3):
    _, lat, pilots = section3
    cm = CorotationalManipulation(lat, pilots, freeze="all")
    dP = cm.solve(np.array([[0.0, 0.2], [0.0, 0.0]]))
    np.testing.assert_array_equal(dP[lat.border_indices("all")], 0.0)
    assert cm.pilot_rmse(np.array([[0.0, 0.2], [0.0, 0.0]]), dP) <= 1e-12
