"""Lattice embeddings: CSR and factored products against an independent dense evaluation."""

import tracemalloc

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.interpolate import BSpline
from scipy.special import comb

import omffd
import omffd.lattice.embedding as lattice_embedding
from omffd.embedding import BaseEmbedding
from omffd.lattice.damping import Damping
from omffd.rbf import RBFEmbedding, RBFSpace

RTOL = 1e-14


def dense_1d(basis, u):
    """All basis functions of one direction at ``u``, (N, n), from scipy or the formula."""
    if basis.kind == "bernstein":
        i = np.arange(basis.n)
        return comb(basis.degree, i) * u[:, None] ** i * (1.0 - u[:, None]) ** (basis.degree - i)
    return BSpline.design_matrix(u, basis.knots, basis.degree).toarray()


def dense_blending(lat, emb):
    """The blending matrix from scipy's B-splines (or Bernstein's formula), damped, (N, n)."""
    out = np.zeros(emb.shape)
    rows = np.flatnonzero(emb.inside)
    u = emb.params[rows]
    vals = np.ones((rows.size, 1))
    for d, basis in enumerate(lat.bases):
        vals = (vals[:, :, None] * dense_1d(basis, u[:, d])[:, None, :]).reshape(rows.size, -1)
    if lat.damping is not None:
        vals *= lat.damping(u)[0][:, None]
    out[rows] = vals
    return out


def make_lattice(kind, dim, basis, damped):
    lower, upper = [0.0, -1.0, 0.5][:dim], [2.0, 1.0, 1.5][:dim]
    shape = (7, 6, 5)[:dim] if basis == "bspline" else (5, 4, 6)[:dim]
    damping = Damping(0.2) if damped else None
    degree = 3 if basis == "bspline" else None
    box = omffd.Lattice.box(lower, upper, shape, degree=degree, basis=basis, damping=damping)
    if kind == "box":
        return box
    cp = box.control_points.copy()
    cp[..., 1] += 0.1 * np.sin(2.0 * cp[..., 0])
    if dim == 3:
        cp[..., 2] += 0.05 * np.cos(1.5 * cp[..., 0] + cp[..., 1])
    return omffd.Lattice(cp, degree=degree, basis=basis, damping=damping)


def scattered_points(lat, npts, rng):
    """Points of the lattice plus 10 % outside it."""
    inside = lat.evaluate(rng.uniform(0.0, 1.0, (npts, lat.dim)))
    lo, hi = lat.bounds
    outside = hi + rng.uniform(0.1, 0.5, (npts // 10, lat.dim)) * (hi - lo)
    pts = np.vstack([inside, outside])
    return pts[rng.permutation(pts.shape[0])]


CASES = [(kind, dim, basis, damped) for kind in ("box", "curvilinear") for dim in (2, 3)
         for basis in ("bspline", "bernstein") for damped in (False, True)]


@pytest.mark.parametrize("npts", [40, 3000], ids=["few-points-a-cell", "many-points-a-cell"])
@pytest.mark.parametrize("kind, dim, basis, damped", CASES,
                         ids=["-".join(map(str, c)) for c in CASES])
def test_csr_and_factored_products_match_an_independent_evaluation(kind, dim, basis, damped,
                                                                   npts, rng, monkeypatch):
    lat = make_lattice(kind, dim, basis, damped)
    pts = scattered_points(lat, npts, rng)
    monkeypatch.setattr(omffd.Embedding, "csr_budget", 0)
    factored = lat.embed(pts)
    monkeypatch.setattr(omffd.Embedding, "csr_budget", 2**40)
    assembled = lat.embed(pts)
    assembled.assemble()
    assert factored.storage == "factored" and assembled.storage == "csr"
    assert factored.n_outside > 0
    ref = dense_blending(lat, factored)
    scale = np.abs(ref).max()
    dP = rng.standard_normal((lat.n, dim))
    v = rng.standard_normal((pts.shape[0], 2))
    want_fwd, want_rev = ref @ dP, ref.T @ v
    for emb in (factored, assembled):
        np.testing.assert_allclose(emb.displacement(dP), want_fwd,
                                   atol=RTOL * scale * np.abs(dP).sum(axis=0).max())
        np.testing.assert_allclose(emb.rmatvec(v), want_rev,
                                   atol=RTOL * scale * np.abs(v).sum(axis=0).max())
        outside = ~emb.inside
        np.testing.assert_array_equal(emb.deform(dP)[outside], pts[outside])
    np.testing.assert_allclose(assembled.blending.toarray(), ref, atol=RTOL * scale)
    # reading the blending of a factored embedding assembles it, with the same values
    np.testing.assert_array_equal(factored.blending.toarray(), assembled.blending.toarray())
    assert factored.storage == "csr"


def test_blending_is_built_directly_as_csr_with_int32_sorted_indices(rng):
    lat = omffd.Lattice.box([0, 0, 0], [4.0, 2.0, 1.0], (10, 10, 10), degree=3)
    pts = rng.random((20_000, 3)) * [4.0, 2.0, 1.0]
    pts[::97] += 10.0  # some points outside: empty rows
    emb = lat.embed(pts)
    emb._csr = emb._csr_blocks = None  # built again below, under the memory tracer
    tracemalloc.start()
    b = emb.blending
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    assert isinstance(b, sp.csr_matrix) and b.shape == (20_000, 1000)
    assert b.indices.dtype == np.int32 and b.indptr.dtype == np.int32
    nbytes = b.data.nbytes + b.indices.nbytes + b.indptr.nbytes
    assert nbytes == emb.csr_nbytes
    assert peak < 1.2 * nbytes, f"building the CSR allocated {peak / nbytes:.2f} times its size"
    assert b.nnz == emb.blending_nnz == 64 * np.count_nonzero(emb.inside)
    check = b.copy()
    check.has_sorted_indices = False
    check.sort_indices()
    np.testing.assert_array_equal(check.indices, b.indices)
    np.testing.assert_array_equal(np.diff(b.indptr)[~emb.inside], 0)


def test_csr_row_blocks_share_the_matrix_and_agree_with_one_block(rng, monkeypatch):
    lat = omffd.Lattice.box([0, 0, 0], [1.0, 1.0, 1.0], (6, 6, 6), degree=3)
    pts = rng.random((12_000, 3))
    emb = lat.embed(pts)
    assert emb.storage == "csr" and len(emb._csr_blocks) > 1
    for _, _, blk, blk_t in emb._csr_blocks:
        assert np.shares_memory(blk.data, emb.blending.data)
        assert np.shares_memory(blk_t.indices, emb.blending.indices)
    dP = rng.standard_normal((lat.n, 3))
    v = rng.standard_normal((12_000, 3))
    monkeypatch.setattr(lattice_embedding, "_SERIAL_NNZ", 2**40)
    single = lat.embed(pts)
    assert len(single._csr_blocks) == 1
    np.testing.assert_allclose(emb.displacement(dP), single.displacement(dP), rtol=0,
                               atol=1e-14 * np.abs(dP).max())
    np.testing.assert_allclose(emb.rmatvec(v), single.rmatvec(v), rtol=1e-13, atol=1e-12)
    np.testing.assert_allclose(emb.rmatvec(v), emb.blending.T @ v, rtol=1e-13, atol=1e-12)


def test_storage_follows_the_budget_and_the_cell_size(rng, monkeypatch):
    pts = rng.random((500, 3))
    bspline = omffd.Lattice.box([0, 0, 0], [1, 1, 1], (6, 6, 6), degree=3)
    bernstein = omffd.Lattice.box([0, 0, 0], [1, 1, 1], (6, 6, 6), basis="bernstein")
    assert bspline.embed(pts).storage == "csr"
    assert bernstein.embed(pts).storage == "factored"  # 216 control points a cell
    monkeypatch.setattr(omffd.Embedding, "csr_budget", 500 * 64 * 12)  # just too small
    emb = bspline.embed(pts)
    assert emb.csr_nbytes > omffd.Embedding.csr_budget and emb.storage == "factored"
    assert "storage='factored'" in repr(emb)


def test_both_embeddings_share_the_base_and_its_checks(rng):
    lat = omffd.Lattice.box([0, 0], [1, 1], (5, 5))
    rbf = RBFSpace(rng.random((20, 2)))
    pts = rng.random((30, 2))
    for space, kind in ((lat, omffd.Embedding), (rbf, RBFEmbedding)):
        emb = space.embed(pts)
        assert isinstance(emb, BaseEmbedding) and isinstance(emb, kind)
        assert emb.n_points == 30 and emb.dim == 2 and emb.shape == (30, space.n)
        dP = rng.standard_normal((space.n, 2))
        keep = dP.copy()
        b = emb.blending.toarray()
        np.testing.assert_allclose(emb.matvec(dP), b @ dP, atol=1e-13)
        np.testing.assert_allclose(emb.deform(dP), pts + b @ dP, atol=1e-13)
        np.testing.assert_array_equal(dP, keep)
        op = emb.operator
        np.testing.assert_allclose(op @ dP[:, 0], b @ dP[:, 0], atol=1e-13)
        np.testing.assert_allclose(op.T @ pts[:, 1], b.T @ pts[:, 1], atol=1e-13)
        with pytest.raises(ValueError, match=r"dP must have shape \(n, dim\) = \("):
            emb.deform(np.zeros((space.n + 1, 2)))
        with pytest.raises(ValueError, match="dP must be finite"):
            emb.displacement(np.full((space.n, 2), np.inf))
        with pytest.raises(ValueError, match=r"v must have shape \(N, k\) with N = 30"):
            emb.rmatvec(np.zeros(30))
        with pytest.raises(ValueError, match="x must be finite"):
            op @ np.full(space.n, np.nan)


def test_the_base_cannot_be_built_without_the_products():
    with pytest.raises(TypeError, match="abstract"):
        BaseEmbedding(None, np.zeros((1, 2)), np.zeros((1, 2)), np.ones(1, dtype=bool))
