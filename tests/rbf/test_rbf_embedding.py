"""Sparse kernel rows with uneven support radii, against a dense evaluation."""

import numpy as np
import pytest

import omffd.rbf.evaluation as ev
from omffd.rbf import RBFSpace
from omffd.rbf.kernel import wendland_c2, wendland_c2_derivative_over_t


def dense(centres, radii, points):
    diff = points[:, None, :] - centres[None]
    t = np.linalg.norm(diff, axis=-1) / radii[None]
    values = wendland_c2(t)
    grads = wendland_c2_derivative_over_t(t)[:, :, None] * diff / radii[None, :, None] ** 2
    return values, grads


def uneven(dim, rng, n=60):
    """Random centres with radii spread over a factor of about 30, one of them huge."""
    centres = rng.random((n, dim))
    radii = 0.03 * np.exp(rng.uniform(0.0, np.log(30.0), n))
    radii[0] = 2.0
    return centres, radii


def points_for(dim, rng, npts=3000):
    pts = rng.uniform(-0.5, 1.5, (npts, dim))
    pts[:5] = [[0.5] * dim, [1e20] * dim, [-3.0] * dim, [0.0] * dim, [1.0] * dim]
    return pts


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("small_blocks", [False, True], ids=["blocks", "tiny-blocks"])
def test_kernel_rows_with_uneven_radii_match_a_dense_evaluation(dim, small_blocks, rng,
                                                                 monkeypatch):
    if small_blocks:
        monkeypatch.setattr(ev, "_BLOCK", 97)
        monkeypatch.setattr(ev, "_ROWS", 50)
    centres, radii = uneven(dim, rng)
    pts = points_for(dim, rng)
    pts[5] = centres[3]  # a point on a centre
    rows = ev.kernel_rows(centres, radii, pts, wendland_c2, wendland_c2_derivative_over_t,
                          grad=True)
    values, grads = dense(centres, radii, pts)
    np.testing.assert_allclose(rows.unsorted(rows.values).toarray(), values, rtol=0,
                               atol=1e-14)
    for k in range(dim):
        got = rows.unsorted(rows.gradients[k]).toarray()
        np.testing.assert_allclose(got, grads[:, :, k], rtol=0,
                                   atol=1e-14 * np.abs(grads).max())
    # exactly the pairs within the supports are stored, columns sorted in every row
    assert rows.values.nnz == np.count_nonzero(np.linalg.norm(
        pts[:, None, :] - centres[None], axis=-1) < radii[None])
    assert rows.values.has_sorted_indices
    np.testing.assert_array_equal(np.sort(rows.order), np.arange(pts.shape[0]))


def test_candidate_pairs_follow_the_kernel_values_not_the_largest_radius(rng):
    """The cost driver: pairs tested per kernel value stays small for uneven radii."""
    centres = rng.random((400, 3))
    radii = np.asarray(RBFSpace(centres).radius)
    assert radii.max() > 4 * radii.min()  # uneven
    pts = rng.random((40_000, 3))
    order, starts, lo, width, shape = ev._grid(pts, radii)
    _, start, stop = ev._columns(centres, radii, lo, width, shape, starts)
    candidates = int((stop - start).sum())
    nnz = ev.kernel_rows(centres, radii, pts, wendland_c2).values.nnz
    assert nnz <= candidates < 2.0 * nnz
    # a grid sized by the largest radius would test every centre within it
    within_rmax = np.count_nonzero(np.linalg.norm(
        pts[::40, None, :] - centres[None], axis=-1) < radii.max()) * 40
    assert within_rmax > 5 * candidates


def test_rbf_embedding_products_agree_with_the_dense_blending_for_random_centres(rng):
    centres = rng.random((80, 3))
    space = RBFSpace(centres)
    pts = rng.uniform(-0.2, 1.2, (2000, 3))
    emb = space.embed(pts)
    b = emb.blending.toarray()
    a = np.hstack([np.ones((2000, 1)), pts, dense(centres, space.radius, pts)[0]])
    np.testing.assert_allclose(b, a @ space.H, atol=1e-12)
    dP = rng.standard_normal((80, 3))
    v = rng.standard_normal((2000, 3))
    np.testing.assert_allclose(emb.displacement(dP), b @ dP, atol=1e-12)
    np.testing.assert_allclose(emb.rmatvec(v), b.T @ v, atol=1e-10)


def test_no_point_near_any_centre_gives_empty_rows():
    centres = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
    pts = np.array([[50.0, 50.0], [-40.0, 3.0]])
    rows = ev.kernel_rows(centres, np.full(4, 0.5), pts, wendland_c2)
    assert rows.values.shape == (2, 4) and rows.values.nnz == 0
