"""Least-squares direct manipulation with hard rows (linear constraints) besides the pilots."""

import numpy as np
import scipy.linalg as sla

import omffd
from omffd.manipulation.constraints import LinearConstraint
from omffd.manipulation.least_squares import least_squares_operator


def test_hard_rows_are_met_and_the_pilot_residual_is_least_squares_optimal(rng):
    n, p, h = 12, 20, 3
    a = rng.standard_normal((n, n))
    hess = a @ a.T
    pilot_rows = rng.standard_normal((p, n))
    hard_rows = rng.standard_normal((h, n))
    op = least_squares_operator(hess, pilot_rows, hard_rows)
    rp, rh = rng.standard_normal(p), rng.standard_normal(h)
    u = op @ np.r_[rp, rh]
    np.testing.assert_allclose(hard_rows @ u, rh, atol=1e-12)
    # optimality on the null space of the hard rows: Z^T B^T (B u - r) = 0
    z = sla.null_space(hard_rows)
    np.testing.assert_allclose(z.T @ pilot_rows.T @ (pilot_rows @ u - rp), 0.0, atol=1e-10)


def test_among_least_squares_solutions_the_least_energy_one(rng):
    n, p, h = 12, 14, 2
    a = rng.standard_normal((n, n))
    hess = a @ a.T + 0.1 * np.eye(n)
    pilot_rows = rng.standard_normal((p, 6)) @ rng.standard_normal((6, n))  # rank 6 < n - h
    hard_rows = rng.standard_normal((h, n))
    op = least_squares_operator(hess, pilot_rows, hard_rows)
    rp, rh = rng.standard_normal(p), rng.standard_normal(h)
    u = op @ np.r_[rp, rh]
    # moving along the null space of both row sets changes neither residual: the energy is
    # stationary (minimal) there
    nul = sla.null_space(np.vstack([pilot_rows, hard_rows]))
    assert nul.shape[1] > 0
    np.testing.assert_allclose(nul.T @ hess @ u, 0.0, atol=1e-9)


def test_direct_manipulation_least_squares_with_a_linear_constraint(rng):
    lat = omffd.Lattice.box([0, 0], [1, 1], (3, 3), degree=2)
    pilots = rng.uniform(0.05, 0.95, (20, 2))
    dX = rng.standard_normal((20, 2)) * 0.01
    w = np.zeros((1, lat.n, 2))
    w[0, 4, 1] = 1.0  # the centre control point's y displacement is 0.003
    for method in ("linear", "physics"):
        dm = omffd.DirectManipulation(lat, pilots, method=method,
                                      constraints=[LinearConstraint(w, [0.003])])
        assert dm.least_squares
        dP = dm.solve(dX)
        assert abs(dP[4, 1] - 0.003) <= 1e-14
        # the pilot residual is least-squares optimal among displacements meeting it
        b = np.kron(lat.embed(pilots).blending.toarray(), np.eye(2))
        z = sla.null_space(w.reshape(1, -1))
        np.testing.assert_allclose(z.T @ b.T @ (b @ dP.ravel() - dX.ravel()), 0.0, atol=1e-12)
