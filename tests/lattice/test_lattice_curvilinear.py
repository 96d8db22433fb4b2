"""The curvilinear lattice map, its Jacobian and the reuse of an inversion."""

import numpy as np
import pytest

import omffd
from omffd.lattice.evaluation import small_inverse, tensor_functions


@pytest.mark.parametrize("dim, kw", [(2, {"degree": 3}), (3, {"degree": 3}),
                                     (3, {"degree": (2, 3, 1)}), (3, {"basis": "bernstein"})])
def test_map_and_jacobian_match_the_blending_sum_and_finite_differences(dim, kw, rng, wavy_net):
    shape = (6, 5, 4)[:dim] if "degree" in kw else (4, 3, 5)[:dim]
    lat = omffd.Lattice(wavy_net(shape, np.zeros(dim), np.r_[2.0, 1.0, 1.5][:dim]), **kw)
    par = rng.uniform(-0.1, 1.1, (400, dim))
    par[:8] = np.round(par[:8].clip(0, 1))  # corners: the end of the domain
    x, jac = lat.map_and_jacobian(par)
    idx, vals, _ = tensor_functions(lat, par, grad=False)
    ref = np.einsum("nm,nmd->nd", vals, lat.control_points.reshape(-1, dim)[idx])
    np.testing.assert_allclose(x, ref, rtol=0, atol=1e-13 * lat.size)
    h = 1e-6
    inner = np.flatnonzero(np.all((par > h) & (par < 1 - h), axis=1))
    for j in range(dim):
        e = np.zeros(dim)
        e[j] = h
        fd = (lat.evaluate(par[inner] + e) - lat.evaluate(par[inner] - e)) / (2 * h)
        np.testing.assert_allclose(jac[inner, :, j], fd, rtol=0, atol=1e-7 * lat.size)


@pytest.mark.parametrize("dim", [2, 3])
def test_small_inverse_matches_lapack(dim, rng):
    mats = rng.standard_normal((50, dim, dim)) + 3 * np.eye(dim)
    inv, det = small_inverse(mats)
    np.testing.assert_allclose(inv, np.linalg.inv(mats), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(det, np.linalg.det(mats), rtol=1e-12)


def test_locate_reuses_the_inversion_of_the_last_embedding_only_for_the_same_points(
        rng, wavy_net):
    cp = wavy_net((6, 5, 4), [0, 0, 0], [2, 1, 1.5])
    lat = omffd.Lattice(cp)
    pts = lat.evaluate(rng.random((300, 3)))
    pts[:5] += 5.0  # outside
    emb = lat.embed(pts)
    fresh = omffd.Lattice(cp)  # no embedding to reuse
    ref_params_first = fresh.locate(pts)[1]
    for p in (pts, pts + [1e-3, 0, 0]):
        _, params, inside = lat.locate(p)
        _, ref_params, ref_inside = fresh.locate(p)
        np.testing.assert_array_equal(inside, ref_inside)
        np.testing.assert_allclose(params[inside], ref_params[inside], rtol=0, atol=1e-13)
    _, params, _ = lat.locate(pts)
    params[:] = 0.5  # a copy: the embedding's coordinates stay
    _, again, inside = lat.locate(pts)
    np.testing.assert_array_equal(again[inside], emb.params[inside])
    np.testing.assert_allclose(again[inside], ref_params_first[inside], rtol=0, atol=1e-13)
    with pytest.raises(ValueError, match="5 of 300 points lie outside"):
        lat.locate(pts, outside="error")


def test_the_energy_points_of_a_manipulation_reuse_the_mesh_embedding(rng, wavy_net,
                                                                       monkeypatch):
    """Mesh nodes embedded, then pilots, then the nodes as energy points: one inversion."""
    import omffd.lattice.inversion as inversion

    lat = omffd.Lattice(wavy_net((6, 5, 4), [0, 0, 0], [2, 1, 1.5]))
    nodes = lat.evaluate(rng.random((500, 3)))
    emb = lat.embed(nodes)
    calls = []
    real = inversion.parametric_coordinates
    monkeypatch.setattr(inversion, "parametric_coordinates",
                        lambda lattice, pts: calls.append(pts.shape[0]) or real(lattice, pts))
    energy = omffd.EnergyDomain.mesh_nodes(nodes, np.ones(500))
    pilots = lat.evaluate(rng.uniform(0.3, 0.7, (4, 3)))
    dm = omffd.DirectManipulation(lat, pilots, energy=energy)
    assert calls == [4]  # the pilots only
    del emb
    omffd.DirectManipulation(lat, pilots, energy=energy)
    assert calls == [4, 500]  # the pilots reuse the first manipulation's; the nodes are gone
    assert dm.pilot_rmse(np.full((4, 3), 0.01), dm.solve(np.full((4, 3), 0.01))) < 1e-12


@pytest.mark.parametrize("per_cell", [0, 10**9])  # Newton starts from the grid / the KD-tree
def test_newton_inversion_from_either_start_finds_the_parameters(per_cell, rng, wavy_net,
                                                                 monkeypatch):
    import omffd.lattice._seeds as seeds
    import omffd.lattice.inversion as inversion

    monkeypatch.setattr(seeds, "_GRID_POINTS_PER_CELL", per_cell)
    lat = omffd.Lattice(wavy_net((6, 5, 4), [0, 0, 0], [2, 1, 1.5]))
    par = rng.uniform(-0.2, 1.2, (3000, 3))
    params, conv = inversion.invert_map(lat, lat.evaluate(par))
    inner = np.all((par > 0) & (par < 1), axis=1)
    assert conv[inner].all()
    np.testing.assert_allclose(params[inner], par[inner], rtol=0, atol=1e-13)
    outer_conv = conv & ~inner
    np.testing.assert_allclose(lat.evaluate(params[outer_conv]), lat.evaluate(par[outer_conv]),
                               rtol=0, atol=1e-12 * lat.size)


def test_a_lattice_with_embeddings_pickles_and_copies(rng, wavy_net):
    import copy
    import pickle

    lat = omffd.Lattice(wavy_net((5, 4, 4), [0, 0, 0], [2, 1, 1]))
    pts = lat.evaluate(rng.random((20, 3)))
    emb = lat.embed(pts)
    for other in (pickle.loads(pickle.dumps(lat)), copy.deepcopy(lat)):
        np.testing.assert_allclose(other.embed(pts).params, emb.params, rtol=0, atol=1e-13)


def _grams(lat, par, w, method):
    """The Gram blocks of every cell, by the cell's control points."""
    return {tuple(cols): gram for cols, gram in lat.gradient_grams(par, w, method=method)}


@pytest.mark.parametrize("dim, kw", [(2, {"degree": 3}), (2, {"degree": 1}), (3, {"degree": 3}),
                                     (3, {"degree": (2, 3, 1)}), (3, {"basis": "bernstein"})])
def test_curvilinear_moments_equal_the_direct_grams(dim, kw, rng, wavy_net):
    """The channel moments (weights w J_gk J_dl) give every block of every cell exactly."""
    shape = (6, 5, 4)[:dim] if "degree" in kw else (4, 3, 5)[:dim]
    lat = omffd.Lattice(wavy_net(shape, np.zeros(dim), np.r_[2.0, 1.0, 1.5][:dim]), **kw)
    assert not lat.is_affine and lat.separable_map is None
    par = rng.random((3000, dim))
    par[:4] = np.round(par[:4])  # the end of the domain
    w = rng.random(3000)
    moments, direct = _grams(lat, par, w, "moments"), _grams(lat, par, w, "direct")
    assert moments.keys() == direct.keys()
    scale = max(np.abs(g).max() for g in direct.values())
    for cols, gram in direct.items():
        np.testing.assert_allclose(moments[cols], gram, rtol=0, atol=1e-12 * scale)


def test_curvilinear_moments_from_an_embedding_equal_the_direct_grams(rng, wavy_net):
    """With the grouping and 1-D values of an embedding (nodes outside it left out)."""
    lat = omffd.Lattice(wavy_net((6, 5, 4), np.zeros(3), [2.0, 1.0, 1.5]))
    nodes = lat.evaluate(rng.random((4000, 3)))
    nodes[::9] += [5.0, 0.0, 0.0]
    emb = lat.embed(nodes)
    par = emb.params[emb.inside]
    assert lat.cell_groups(par, values=True)[3] is not None  # the embedding's values
    w = rng.random(par.shape[0])
    moments = _grams(lat, par, w, "moments")
    direct = _grams(omffd.Lattice(lat.control_points), par, w, "direct")  # no embedding
    scale = max(np.abs(g).max() for g in direct.values())
    assert moments.keys() == direct.keys()
    for cols, gram in direct.items():
        np.testing.assert_allclose(moments[cols], gram, rtol=0, atol=1e-12 * scale)
