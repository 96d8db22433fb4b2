"""The sparse KKT path (above 8000 unknowns in production), forced on small problems."""

import numpy as np
import pytest

import omffd
import omffd.manipulation.kkt as kkt
from omffd.manipulation.constraints import AreaConstraint
from omffd.mesh.naca import naca4

FOIL = naca4("0012", 41)[:-1]
PILOTS = np.array([[0.0, 0.0], [1.0, 0.0], [0.3, 0.06]])


@pytest.fixture
def sparse_kkt(monkeypatch):
    monkeypatch.setattr(kkt, "_DENSE_LIMIT", 0)


def lattice():
    return omffd.Lattice.box([-0.2, -0.3], [1.2, 0.3], (10, 8))


def test_sparse_and_dense_kkt_give_the_same_operator(monkeypatch):
    dense = omffd.DirectManipulation(lattice(), PILOTS)
    monkeypatch.setattr(kkt, "_DENSE_LIMIT", 0)
    sparse = omffd.DirectManipulation(lattice(), PILOTS)
    np.testing.assert_allclose(sparse.operator, dense.operator, atol=1e-12)


def test_sparse_kkt_solves_with_geometric_constraints(sparse_kkt):
    lat = lattice()
    dm = omffd.DirectManipulation(lat, PILOTS, constraints=[AreaConstraint(FOIL)])
    dX = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.04]])
    dP = dm.solve(dX)
    bound = AreaConstraint(FOIL).bind(lat)
    assert bound.value(dP) == pytest.approx(bound.initial, rel=1e-10)
    assert dm.pilot_rmse(dX, dP) <= 1e-12


def test_sparse_kkt_reports_a_singular_system(sparse_kkt):
    with pytest.raises(ValueError, match="singular"):
        omffd.DirectManipulation(lattice(), [[0.5, 0.0]])


def test_kkt_solver_meets_its_constraints_and_is_optimal(sparse_kkt, rng):
    n, m = 40, 6
    a = rng.standard_normal((n, n))
    hess = a @ a.T + np.eye(n)
    rows = rng.standard_normal((m, n))
    solver = kkt.KKTSolver(hess, rows)
    assert np.isnan(solver.rcond)  # the sparse factorization has no condition estimate
    r = rng.standard_normal(m)
    u, lam = solver.solve(np.zeros(n), r)
    np.testing.assert_allclose(rows @ u, r, atol=1e-12)
    np.testing.assert_allclose(hess @ u + rows.T @ lam, 0.0, atol=1e-10)


def test_kkt_solver_and_bound_constraint_state_is_read_only(rng):
    # solver.rcond = 1.0 or bound.target = 0.5 used to be accepted: the factorization and
    # the constraint's scale were fixed at construction
    solver = kkt.KKTSolver(np.eye(4), rng.standard_normal((1, 4)))
    bound = AreaConstraint(FOIL).bind(lattice())
    for obj, names in [(solver, ["n_unknowns", "n_constraints", "rcond", "hessian"]),
                       (bound, ["constraint", "embedding", "name", "initial", "target",
                                "scale"])]:
        for name in names:
            with pytest.raises(AttributeError):
                setattr(obj, name, 1.0)
    assert (solver.n_unknowns, solver.n_constraints) == (4, 1) and solver.rcond > 0
    assert bound.target == bound.initial and bound.name == "AreaConstraint"
