"""The fast stiffness paths of non-affine lattices against the direct sum of Eq. (39)."""

import numpy as np
import pytest

import omffd
from omffd.manipulation.stiffness import assemble_stiffness


def rectilinear(shape, rng, **kw):
    """A rectilinear net with uneven spacing per direction (separable, not affine)."""
    axes = [np.cumsum(rng.uniform(0.4, 1.6, n)) for n in shape]
    return omffd.Lattice(np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1), **kw)


def skew(dim, rng):
    """A small skew-symmetric matrix: an infinitesimal rotation, strain-free."""
    a = rng.standard_normal((dim, dim)) * 1e-3
    return a - a.T


@pytest.mark.parametrize("shape, kw", [((6, 5), {"degree": 3}), ((5, 4), {"degree": 1}),
                                       ((6, 5, 4), {"degree": 3}), ((5, 4, 4), {"degree": 2}),
                                       ((4, 3, 4), {"basis": "bernstein"})])
def test_separable_moments_equal_the_direct_sum(shape, kw, rng):
    """On a rectilinear net the moments with 1/f' factors are exact, like on a box."""
    lat = rectilinear(shape, rng, **kw)
    assert lat.separable_map is not None or lat.is_affine
    par = rng.random((3000, lat.dim))
    w = rng.random(3000)
    k1 = assemble_stiffness(lat, par, w, method="moments")
    k2 = assemble_stiffness(lat, par, w, method="direct")
    np.testing.assert_allclose(k1, k2, rtol=0, atol=1e-12 * np.abs(k2).max())


@pytest.mark.parametrize("shape, kw", [((6, 5), {"degree": 3}), ((6, 5, 4), {"degree": 3}),
                                       ((5, 4, 4), {"degree": (2, 3, 1)})])
def test_separable_moments_give_every_block_of_every_cell(shape, kw, rng):
    """Block by block: the stiffness symmetrizes K, which would hide a wrong mirrored block."""
    lat = rectilinear(shape, rng, **kw)
    assert lat.separable_map is not None and not lat.is_affine
    par = rng.random((3000, lat.dim))
    par[:4] = np.round(par[:4])  # the end of the domain
    w = rng.random(3000)
    fast = {tuple(c): g for c, g in lat.gradient_grams(par, w, method="moments")}
    ref = {tuple(c): g for c, g in lat.gradient_grams(par, w, method="direct")}
    assert fast.keys() == ref.keys()
    scale = max(np.abs(g).max() for g in ref.values())
    for cols, gram in ref.items():
        np.testing.assert_allclose(fast[cols], gram, rtol=0, atol=1e-12 * scale)


def test_separable_box_energy_equals_the_direct_sum(rng):
    lat = rectilinear((6, 5, 4), rng, degree=3)
    par, w = lat.quadrature()
    k1 = assemble_stiffness(lat, par, w)
    k2 = assemble_stiffness(lat, par, w, method="direct")
    np.testing.assert_allclose(k1, k2, rtol=0, atol=1e-12 * np.abs(k2).max())


def _nodes(lat, rng, n=600):
    pts = lat.evaluate(rng.random((n, lat.dim)))
    return omffd.EnergyDomain.mesh_nodes(pts, rng.uniform(0.5, 1.5, n), p=1.0)


@pytest.mark.parametrize("dim", [2, 3])
def test_separable_lattice_reproduces_a_strain_free_motion(dim, rng):
    lat = rectilinear((6, 5, 4)[:dim], rng, degree=3)
    pilots = lat.evaluate(rng.uniform(0.2, 0.8, (dim + 1, dim)))
    dm = omffd.DirectManipulation(lat, pilots, energy=_nodes(lat, rng))
    mat, shift = skew(dim, rng), rng.standard_normal(dim) * 1e-3
    dP = dm.solve(pilots @ mat.T + shift)
    cps = lat.control_points.reshape(-1, dim)
    np.testing.assert_allclose(dP, cps @ mat.T + shift, rtol=0, atol=1e-13)


def test_separable_result_does_not_depend_on_length_unit(rng):
    lat = rectilinear((6, 5, 4), rng, degree=3)
    pilots = lat.evaluate(rng.uniform(0.2, 0.8, (5, 3)))
    nodes = lat.evaluate(rng.random((800, 3)))
    vol = rng.uniform(0.5, 1.5, 800)
    dX = rng.standard_normal((5, 3)) * 0.01
    big = omffd.Lattice(lat.control_points * 1000.0, degree=3)
    assert big.separable_map is not None
    dp1 = omffd.DirectManipulation(
        lat, pilots, energy=omffd.EnergyDomain.mesh_nodes(nodes, vol), freeze="i-").solve(dX)
    dp2 = omffd.DirectManipulation(
        big, pilots * 1000.0, energy=omffd.EnergyDomain.mesh_nodes(nodes * 1000.0, vol * 1e9),
        freeze="i-").solve(dX * 1000.0)
    np.testing.assert_allclose(dp2, dp1 * 1000.0, rtol=1e-8, atol=1e-10 * np.abs(dp2).max())


def _strain_energy(lat, par, w, dP, poisson=0.25):
    """``1/2 sum_i w_i (lambda tr(eps)^2 + 2 mu eps:eps)`` of Eq. (19), from the gradients."""
    from omffd.manipulation.stiffness import lame_constants

    lam, mu = lame_constants(1.0, poisson)
    idx, _, grads = lat.shape_functions(par, grad=True, physical=True, damped=False)
    h = np.einsum("nma,nmk->nak", dP[idx], grads)  # displacement gradient d u_a / d x_k
    eps = 0.5 * (h + h.transpose(0, 2, 1))
    tr = np.trace(eps, axis1=1, axis2=2)
    return 0.5 * np.sum(w * (lam * tr**2 + 2 * mu * np.sum(eps**2, axis=(1, 2))))


@pytest.mark.parametrize("dim, kw", [(2, {"degree": 3}), (3, {"degree": 3}),
                                     (3, {"degree": (2, 3, 1)}), (2, {"basis": "bernstein"})])
def test_curvilinear_stiffness_is_the_strain_energy_of_eq_19(dim, kw, rng, wavy_net):
    """dP^T K dP and its polarization equal the energy summed from the strains directly."""
    shape = (6, 5, 4)[:dim] if "degree" in kw else (4, 5)
    lat = omffd.Lattice(wavy_net(shape, np.zeros(dim), np.r_[2.0, 1.0, 1.5][:dim]), **kw)
    par = rng.random((5000, dim))
    par[:4] = np.round(par[:4])
    w = rng.random(5000)
    k = assemble_stiffness(lat, par, w)
    for _ in range(3):
        a, b = rng.standard_normal((2, lat.n, dim))
        ea, eb = _strain_energy(lat, par, w, a), _strain_energy(lat, par, w, a + b)
        np.testing.assert_allclose(a.ravel() @ k @ a.ravel(), ea, rtol=1e-12)
        cross = (eb - ea - _strain_energy(lat, par, w, b)) / 2
        np.testing.assert_allclose(a.ravel() @ k @ b.ravel(), cross, rtol=1e-10,
                                   atol=1e-12 * ea)


@pytest.mark.parametrize("dim", [2, 3])
def test_curvilinear_node_energy_reproduces_a_strain_free_motion(dim, rng, wavy_net):
    lat = omffd.Lattice(wavy_net((6, 5, 4)[:dim], np.zeros(dim), np.r_[2.0, 1.0, 1.5][:dim]))
    pilots = lat.evaluate(rng.uniform(0.2, 0.8, (dim + 1, dim)))
    dm = omffd.DirectManipulation(lat, pilots, energy=_nodes(lat, rng))
    mat, shift = skew(dim, rng), rng.standard_normal(dim) * 1e-3
    dP = dm.solve(pilots @ mat.T + shift)
    cps = lat.control_points.reshape(-1, dim)
    np.testing.assert_allclose(dP, cps @ mat.T + shift, rtol=0, atol=1e-13)


def test_curvilinear_node_energy_does_not_depend_on_length_unit(rng, wavy_net):
    cp = wavy_net((6, 5, 4), [0, 0, 0], [2, 1, 1])
    lat, big = omffd.Lattice(cp), omffd.Lattice(cp * 1000.0)
    pilots = lat.evaluate(rng.uniform(0.2, 0.8, (5, 3)))
    nodes = lat.evaluate(rng.random((800, 3)))
    vol = rng.uniform(0.5, 1.5, 800)
    dX = rng.standard_normal((5, 3)) * 0.01
    lat.embed(nodes)  # the energy's locate reuses this embedding's inversion
    dp1 = omffd.DirectManipulation(
        lat, pilots, energy=omffd.EnergyDomain.mesh_nodes(nodes, vol), freeze="i-").solve(dX)
    dp2 = omffd.DirectManipulation(
        big, pilots * 1000.0, energy=omffd.EnergyDomain.mesh_nodes(nodes * 1000.0, vol * 1e9),
        freeze="i-").solve(dX * 1000.0)
    np.testing.assert_allclose(dp2, dp1 * 1000.0, rtol=1e-8, atol=1e-10 * np.abs(dp2).max())


@pytest.mark.parametrize("outside, damping", [(False, None), (True, None), (False, 0.3)])
def test_curvilinear_stiffness_from_an_embedding_is_the_strain_energy(outside, damping, rng,
                                                                      wavy_net):
    """The Gram reuses the cell grouping and 1-D values of an embedding of the same nodes."""
    lat = omffd.Lattice(wavy_net((6, 5, 4), np.zeros(3), [2.0, 1.0, 1.5]), damping=damping)
    nodes = lat.evaluate(rng.random((4000, 3)))
    if outside:
        nodes[::7] += [5.0, 0.0, 0.0]  # beyond the lattice: not embedded
    emb = lat.embed(nodes)
    assert (emb.n_outside > 0) == outside
    par = emb.params[emb.inside]
    assert lat.cell_groups(par)[1] is emb.cell_grouping[1]  # the embedding's grouping
    kept = lat.cell_groups(par, values=True)[3]
    assert (kept is None) == (damping is not None)  # damped values are not the energy's
    assert lat.cell_groups(par + 1e-9)[1] is not emb.cell_grouping[1]
    w = rng.random(par.shape[0])
    k = assemble_stiffness(lat, par, w)
    for _ in range(2):
        a = rng.standard_normal((lat.n, 3))
        np.testing.assert_allclose(a.ravel() @ k @ a.ravel(), _strain_energy(lat, par, w, a),
                                   rtol=1e-12)
