"""Every documented error of the core API, with its message."""

import numpy as np
import pytest

import omffd
from omffd.manipulation.constraints import LinearConstraint


@pytest.fixture
def lat():
    return omffd.Lattice.box([0, 0], [1, 1], (6, 6))


PILOTS = np.array([[0.3, 0.5], [0.7, 0.5]])


def test_coincident_pilots(lat):
    with pytest.raises(ValueError, match="pilots 0 and 2 coincide"):
        omffd.DirectManipulation(lat, [[0.3, 0.5], [0.7, 0.5], [0.3, 0.5]])


def test_redundant_pilots():
    # degree 1: along the edge y = 0 of a cell the basis is linear in x, so three pilots on
    # that edge give linearly dependent rows
    lat = omffd.Lattice.box([0, 0], [1, 1], (3, 3), degree=1)
    with pytest.raises(ValueError, match="redundant or conflicting: pilot 2 \\(x\\)"):
        omffd.DirectManipulation(lat, [[0.1, 0.0], [0.3, 0.0], [0.2, 0.0]], method="linear")


def test_pilot_outside(lat):
    with pytest.raises(ValueError, match="pilots \\[1\\] lie outside the space"):
        omffd.DirectManipulation(lat, [[0.3, 0.5], [1.7, 0.5]])


def test_pilot_without_support_in_damping_zone():
    lat = omffd.Lattice.box([0, 0], [1, 1], (6, 6), damping=0.2)
    with pytest.raises(ValueError, match="pilot 1 \\(x\\) has no support"):
        omffd.DirectManipulation(lat, [[0.5, 0.5], [0.0, 0.5]])


def test_pilot_on_frozen_face_must_not_move(lat):
    dm = omffd.DirectManipulation(lat, [[0.5, 0.5], [0.0, 0.5]], freeze="all")
    dm.solve(np.array([[0.0, 0.1], [0.0, 0.0]]))  # zero displacement is fine
    with pytest.raises(ValueError, match="pilot 1 cannot move in y"):
        dm.solve(np.array([[0.0, 0.1], [0.0, 0.2]]))


def test_conflicting_linear_constraint(lat):
    row = np.zeros((1, lat.n * 2))
    row[0, 0::2] = lat.embed(PILOTS[:1]).blending.toarray()[0]  # = x-displacement of pilot 0
    with pytest.raises(ValueError, match="redundant or conflicting: .*linear constraint row 0"):
        omffd.DirectManipulation(lat, PILOTS, constraints=[LinearConstraint(row, [0.1])])


def test_linear_constraint_on_fixed_points_only(lat):
    row = np.zeros((1, lat.n * 2))
    row[0, 0] = 1.0  # control point 0 is a corner: frozen
    with pytest.raises(ValueError, match="linear constraint row 0 involves only fixed"):
        omffd.DirectManipulation(lat, PILOTS, freeze="all", constraints=[LinearConstraint(row)])


def test_singular_system_single_pilot(lat):
    with pytest.raises(ValueError, match="singular .* rigid rotation about a single pilot"):
        omffd.DirectManipulation(lat, [[0.5, 0.5]])


def test_single_pilot_with_frozen_border_is_fine(lat):
    dm = omffd.DirectManipulation(lat, [[0.5, 0.5]], freeze="all")
    dP = dm.solve([[0.0, 0.1]])
    assert dm.pilot_rmse([[0.0, 0.1]], dP) < 1e-14


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_displacements(lat, bad):
    dm = omffd.DirectManipulation(lat, PILOTS)
    with pytest.raises(ValueError, match="dX must be finite; pilots \\[1\\]"):
        dm.solve([[0.0, 0.1], [bad, 0.0]])


@pytest.mark.parametrize("make, match", [
    (lambda lat: omffd.DirectManipulation(lat, PILOTS, method="pinv"), "method must be one of"),
    (lambda lat: omffd.DirectManipulation(lat, PILOTS, energy="volume"), "energy must be 'box'"),
    (lambda lat: omffd.DirectManipulation(lat, PILOTS, energy=3), "energy must be 'box'"),
    (lambda lat: omffd.DirectManipulation(lat, [0.3, 0.5]), "pilots must have shape \\(q, 2\\)"),
    (lambda lat: omffd.DirectManipulation(lat, np.zeros((0, 2))), "q >= 1"),
    (lambda lat: omffd.DirectManipulation(lat, [[np.nan, 0.5]]), "pilots \\[0\\] are not"),
    (lambda lat: omffd.DirectManipulation(lat, PILOTS, pilot_mask=[[True, False]]),
     "pilot_mask must be a boolean array of shape \\(2, 2\\)"),
    (lambda lat: omffd.DirectManipulation(lat, PILOTS, pilot_mask=np.zeros((2, 2), bool)),
     "prescribes no pilot component"),
    (lambda lat: omffd.DirectManipulation(lat, PILOTS, fixed=[99]), "fixed must hold control"),
    (lambda lat: omffd.DirectManipulation(lat, PILOTS, freeze=["z+"]), "faces must be 'all'"),
    (lambda lat: omffd.DirectManipulation(lat, PILOTS, symmetry=("y", 0.37)),
     "no control point lies on the plane y = 0.37"),
    (lambda lat: omffd.DirectManipulation(lat, PILOTS, symmetry=(5, 0.0)),
     "symmetry axis must be in 0..1"),
    (lambda lat: omffd.DirectManipulation(lat, PILOTS, constraints=["area"]),
     "constraints\\[0\\] must be a LinearConstraint"),
    (lambda lat: omffd.DirectManipulation(lat, PILOTS, constraints=[LinearConstraint(
        np.ones((1, 5)))]), "W must have n\\*dim = 72 columns"),
    (lambda lat: omffd.DirectManipulation(lat, PILOTS, regularization=-1.0),
     "regularization must be a non-negative float"),
    (lambda lat: omffd.DirectManipulation(lat, PILOTS, poisson=0.5), "poisson must be in"),
])
def test_bad_arguments(lat, make, match):
    with pytest.raises((ValueError, TypeError), match=match):
        make(lat)


def test_wrong_displacement_shapes(lat):
    dm = omffd.DirectManipulation(lat, PILOTS)
    with pytest.raises(ValueError, match="dX must have shape \\(q, dim\\) = \\(2, 2\\)"):
        dm.solve(np.zeros(4))
    emb = lat.embed(PILOTS)
    with pytest.raises(ValueError, match="dP must have shape \\(n, dim\\) = \\(36, 2\\)"):
        emb.deform(np.zeros((35, 2)))
    with pytest.raises(ValueError, match="v must have shape \\(N, k\\) with N = 2"):
        emb.rmatvec(np.zeros((3, 2)))


def test_enrich_rejects_outside_pilots(lat):
    dm = omffd.DirectManipulation(lat, PILOTS)
    with pytest.raises(ValueError, match="new_pilots \\[0\\] lie outside"):
        dm.enrich([[2.0, 2.0]], np.zeros((2, 2)))


def test_caller_arrays_are_not_modified(lat):
    pilots = PILOTS.copy()
    dX = np.array([[0.0, 0.1], [0.0, 0.0]])
    before = dX.copy()
    dm = omffd.DirectManipulation(lat, pilots)
    dm.solve(dX)
    dm.enrich([[0.5, 0.8]], dX)
    np.testing.assert_array_equal(pilots, PILOTS)
    np.testing.assert_array_equal(dX, before)
    with pytest.raises(ValueError):
        dm.operator[0, 0] = 1.0
