"""Property-based tests: random input at the public API gives a correct result or a
documented error -- never a crash, a hang or a silently wrong answer."""

import re

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import omffd

DOCUMENTED = re.compile(
    "|".join([
        "coincide", "lie outside", "redundant or conflicting", "singular", "ill-conditioned",
        "must be finite", "has no support", "cannot move", "inverted or degenerate",
        "degenerate lattice", "must have shape", "at least", "too ill-conditioned",
        "no control point is free", "no pilot can move", "overflows",
    ])
)
SETTINGS = settings(max_examples=60, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow])

floats = st.floats(allow_nan=True, allow_infinity=True, width=64)


@st.composite
def lattices(draw):
    dim = draw(st.sampled_from([2, 3]))
    basis = draw(st.sampled_from(["bspline", "bernstein"]))
    shape = tuple(draw(st.integers(2, 6 if dim == 2 else 4)) for _ in range(dim))
    degree = None if basis == "bernstein" else draw(st.integers(1, 3))
    if degree is not None:
        shape = tuple(max(s, degree + 1) for s in shape)
    scale = draw(st.sampled_from([1e-3, 1.0, 1e3]))
    box = omffd.Lattice.box(np.zeros(dim), scale * np.ones(dim), shape, degree=degree,
                            basis=basis)
    noise = draw(st.sampled_from([0.0, 0.05, 0.6]))
    seed = draw(st.integers(0, 2**16))
    cp = box.control_points + noise * scale / max(shape) * np.random.default_rng(
        seed).standard_normal(box.control_points.shape)
    return cp, degree, basis, scale


@given(lattices())
@SETTINGS
def test_lattice_construction_and_round_trip(spec):
    cp, degree, basis, scale = spec
    try:
        lat = omffd.Lattice(cp, degree=degree, basis=basis)
    except ValueError as err:
        assert DOCUMENTED.search(str(err)), err
        return
    u = np.random.default_rng(0).random((40, lat.dim))
    emb = lat.embed(lat.evaluate(u))
    if folded(lat):  # the constructor samples the Jacobian: a small fold may pass it
        event("accepted although folded between the samples")
        return
    # every point of a non-inverted lattice is found again, at its own parameters, even
    # where the map's polynomial extension folds back over the lattice
    assert emb.n_outside == 0
    np.testing.assert_allclose(emb.params, u, atol=1e-9)


def folded(lat):
    """Whether the Jacobian determinant changes sign on a fine grid."""
    g = np.linspace(0.0, 1.0, 101 if lat.dim == 2 else 31)
    grid = np.stack(np.meshgrid(*[g] * lat.dim, indexing="ij"), -1).reshape(-1, lat.dim)
    det = np.linalg.det(lat.jacobian(grid))
    return det.min() < 0 < det.max()


@pytest.mark.filterwarnings("ignore::omffd.manipulation.conditioning.ConditioningWarning")
@given(lattices(), st.integers(1, 8), st.integers(0, 2**16), st.booleans(),
       st.sampled_from(["physics", "linear"]), st.sampled_from([0.0, 1e-12, 0.3]),
       st.sampled_from([False, False, False, True]))
@settings(SETTINGS, max_examples=150)
def test_direct_manipulation_result_or_documented_error(spec, q, seed, freeze, method, dup,
                                                        far):
    cp, degree, basis, scale = spec
    try:
        lat = omffd.Lattice(cp, degree=degree, basis=basis)
    except ValueError:
        return
    rng = np.random.default_rng(seed)
    u = rng.uniform(0.0, 1.0, (q, lat.dim))
    if far:
        u[-1] += 1.5  # a far-away pilot
    pilots = lat.evaluate(u)
    if q > 1 and dup:
        pilots[-1] = pilots[0] + dup * scale * 1e-3  # coincident or nearly so
    dX = rng.standard_normal((q, lat.dim)) * 0.01 * scale
    try:
        dm = omffd.DirectManipulation(lat, pilots, method=method,
                                      freeze="all" if freeze else None)
        dP = dm.solve(dX)
    except ValueError as err:
        assert DOCUMENTED.search(str(err)), err
        event(f"error: {DOCUMENTED.search(str(err)).group(0)}")
        return
    event("least squares" if dm.least_squares else "solved")
    assert np.all(np.isfinite(dP))
    b = dm.pilot_embedding.blending.toarray()
    if dm.least_squares:
        # the least-squares optimality condition on the free degrees of freedom
        resid = (b @ dP - dX).T @ b  # (dim, n)
        assert np.abs(resid.T.ravel()[dm.free]).max() <= 1e-8 * max(np.abs(dX).max(), 1e-300)
    else:
        assert dm.pilot_rmse(dX, dP) <= 1e-9 * np.abs(dX).max() + 1e-300


@given(st.lists(st.lists(floats, min_size=2, max_size=2), min_size=1, max_size=5))
@SETTINGS
def test_arbitrary_displacements_are_solved_or_rejected(values):
    lat = omffd.Lattice.box([0, 0], [1, 1], (6, 6))
    pilots = np.array([[0.2, 0.3], [0.8, 0.4], [0.5, 0.7], [0.3, 0.8], [0.6, 0.2]])
    dX = np.array(values, dtype=float)
    dm = omffd.DirectManipulation(lat, pilots[: len(values)], freeze="all")
    try:
        dP = dm.solve(dX)
    except ValueError as err:
        assert DOCUMENTED.search(str(err)), err
        # only non-finite input, or gigantic finite input that overflows, is rejected
        assert not np.all(np.isfinite(dX)) or (
            "overflows" in str(err) and np.abs(dX).max() > 1e300)
        return
    assert np.all(np.isfinite(dP))  # never a silent inf or nan
    assert dm.pilot_rmse(dX, dP) <= 1e-9 * np.abs(dX).max() + 1e-300


@given(st.lists(st.lists(floats, min_size=3, max_size=3), min_size=1, max_size=20))
@SETTINGS
def test_embedding_arbitrary_points(values):
    lat = omffd.Lattice.box([0, 0, 0], [1, 2, 3], (5, 5, 5))
    pts = np.array(values, dtype=float)
    try:
        emb = lat.embed(pts)
    except ValueError as err:
        assert DOCUMENTED.search(str(err)), err
        assert not np.all(np.isfinite(pts))
        return
    out = emb.deform(np.ones((lat.n, 3)))
    np.testing.assert_array_equal(out[~emb.inside], pts[~emb.inside])
    np.testing.assert_allclose(out[emb.inside], pts[emb.inside] + 1.0, rtol=1e-12, atol=1e-12)
