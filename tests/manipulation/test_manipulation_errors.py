"""Every documented error of the core API, with its message."""

import warnings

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


# ---------------------------------------------------------------- every argument, up front
@pytest.mark.parametrize("kwargs, exc, match", [
    (dict(freeze=True), TypeError, "freeze must be None, 'all', a face name or a list"),
    (dict(freeze=["i-", 3]), ValueError, "freeze: faces must be 'all' or a list of"),
    (dict(method="linear", energy="boxx"), ValueError, "energy must be 'box' or an EnergyDomain"),
    (dict(method="linear", poisson=7), ValueError, r"poisson must be in \(-1, 0.5\), got 7"),
    (dict(method="linear", poisson="0.3"), TypeError, "poisson must be a real number"),
    (dict(poisson=True), TypeError, "poisson must be a real number"),
    (dict(regularization="small"), TypeError, "regularization must be a non-negative float"),
    (dict(regularization=True), TypeError, "regularization must be a non-negative float"),
    (dict(fixed=[1.5]), TypeError, r"fixed\[0\] is 1.5"),
    (dict(fixed=[3, True]), TypeError, r"fixed\[1\] is True"),
    (dict(symmetry=["q", 0.0]), ValueError,
     r"symmetry axis must be in 0..1 or one of \['x', 'y'\], got 'q'"),
    (dict(symmetry=("y", "a")), TypeError, "the plane position must be a finite number"),
    (dict(symmetry="y"), TypeError, "symmetry must be an \\(axis, value\\) pair"),
    (dict(constraints="area"), TypeError, "constraints must be a list of constraints"),
    (dict(method="corotational"), ValueError, "CorotationalManipulation"),
    (dict(method=None), ValueError, "method must be one of"),
])
def test_every_argument_is_checked_whatever_the_method(lat, kwargs, exc, match):
    with pytest.raises(exc, match=match):
        omffd.DirectManipulation(lat, PILOTS, **kwargs)


def test_pilots_of_the_wrong_type_name_the_argument(lat):
    with pytest.raises(TypeError, match="pilots must be a numeric"):
        omffd.DirectManipulation(lat, [["a", "b"]])


@pytest.mark.parametrize("make, exc, match", [
    (lambda: omffd.EnergyDomain("nonsense"), ValueError, "kind must be one of"),
    (lambda: omffd.EnergyDomain.box(order=0), ValueError, "order must be >= 1"),
    (lambda: omffd.EnergyDomain.box(order="2"), TypeError, "order must be an int"),
    (lambda: omffd.EnergyDomain("points"), ValueError, "needs points"),
    (lambda: omffd.EnergyDomain.mesh_nodes([[0, 0]], [1.0], p="1"), TypeError,
     "p must be a real number"),
    (lambda: omffd.EnergyDomain.points([["a", 0]]), TypeError, "points must be a numeric"),
])
def test_energy_domain_checks_its_arguments(make, exc, match):
    with pytest.raises(exc, match=match):
        make()


# ---------------------------------------------------------------- read-only state
def test_manipulation_state_is_read_only(lat):
    dm = omffd.DirectManipulation(lat, PILOTS)
    for name in ("free", "stiffness", "poisson", "method", "pilots", "space", "least_squares",
                 "pilot_mask", "energy", "regularization", "inactive"):
        with pytest.raises(AttributeError):
            setattr(dm, name, None)
    for arr in (dm.free, dm.stiffness, dm.pilots, dm.pilot_mask, dm.operator, dm.linear_rhs):
        with pytest.raises(ValueError, match="read-only"):
            arr.flat[0] = 0


def test_energy_domain_and_constraints_are_read_only():
    dom = omffd.EnergyDomain.points([[0.1, 0.2], [0.3, 0.4]])
    with pytest.raises(AttributeError):
        dom.kind = "box"
    with pytest.raises(ValueError, match="read-only"):
        dom.integration_points[0, 0] = 1.0
    con = LinearConstraint(np.ones((1, 4)))
    with pytest.raises(AttributeError):
        con.W = np.zeros((1, 4))
    with pytest.raises(ValueError, match="read-only"):
        con.dV[0] = 1.0


# ---------------------------------------------------------------- conditioning and overflow
def test_pilots_very_close_together_warn_once_naming_them(lat):
    from omffd.manipulation import ConditioningWarning

    pilots = [[0.3, 0.5], [0.3 + 1e-6, 0.5], [0.7, 0.5]]
    with pytest.warns(ConditioningWarning, match="ill-conditioned: a unit displacement of "
                                                 "pilots 0, 1 moves control points"):
        dm = omffd.DirectManipulation(lat, pilots)
    dX = np.array([[0.0, 0.01], [0.0, -0.01], [0.0, 0.0]])
    with pytest.warns(ConditioningWarning, match="times the largest pilot displacement .* "
                                                 "pilots 0, 1"):
        dP = dm.solve(dX)
    assert np.abs(dP).max() > 1e3 * 0.01  # the lattice really moves that much
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dm.solve(dX)  # once per manipulation


def test_a_well_posed_manipulation_does_not_warn(lat):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        dm = omffd.DirectManipulation(lat, PILOTS)
        dm.solve([[0.0, 0.2], [0.0, -0.1]])


def test_overflowing_displacements_are_an_error_without_runtime_warnings(lat):
    dm = omffd.DirectManipulation(lat, PILOTS)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="the lattice displacement overflows"):
            dm.solve([[0.0, 1e308], [0.0, -1e308]])
