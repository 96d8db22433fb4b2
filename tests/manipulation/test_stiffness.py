import numpy as np
import pytest

import omffd
from omffd.manipulation.stiffness import assemble_stiffness, lame_constants


def box_stiffness(lat, poisson=0.25, method="auto"):
    params, w = omffd.EnergyDomain.box().integration(lat)
    return assemble_stiffness(lat, params, w, poisson, method=method)


@pytest.mark.parametrize("dim", [2, 3])
def test_rigid_motions_have_zero_energy(dim):
    lat = omffd.Lattice.box(np.zeros(dim), np.r_[2.0, 1.0, 1.5][:dim], 5)
    k = box_stiffness(lat)
    p = lat.control_points.reshape(-1, dim)
    modes = [np.tile(np.eye(dim)[a], lat.n) for a in range(dim)]
    for a in range(dim):
        for b in range(a + 1, dim):
            field = np.zeros_like(p)
            field[:, a], field[:, b] = -p[:, b], p[:, a]
            modes.append(field.ravel())
    scale = np.abs(k).max()
    for m in modes:
        assert abs(m @ k @ m) < 1e-12 * scale * (m @ m)


@pytest.mark.parametrize("dim", [2, 3])
def test_uniform_strain_energy_matches_elasticity(dim):
    """w = 1/2 (lambda + 2 mu) eps^2 V for uniaxial strain, mu eps_xy^2 * 2 V for shear."""
    upper = np.r_[2.0, 1.0, 1.5][:dim]
    volume = np.prod(upper)
    lat = omffd.Lattice.box(np.zeros(dim), upper, 5)
    k = box_stiffness(lat, poisson=0.3)
    lam, mu = lame_constants(1.0, 0.3)
    p = lat.control_points.reshape(-1, dim)
    eps = 1e-3
    uni = np.zeros_like(p)
    uni[:, 0] = eps * p[:, 0]
    assert uni.ravel() @ k @ uni.ravel() == pytest.approx(0.5 * (lam + 2 * mu) * eps**2 * volume,
                                                          rel=1e-12)
    shear = np.zeros_like(p)
    shear[:, 0] = eps * p[:, 1]  # eps_xy = eps / 2
    assert shear.ravel() @ k @ shear.ravel() == pytest.approx(
        0.5 * 2 * mu * 2 * (eps / 2) ** 2 * volume, rel=1e-12)


def test_stiffness_is_symmetric_positive_semidefinite():
    lat = omffd.Lattice.box([0, 0], [1, 1], (6, 6), degree=2)
    k = box_stiffness(lat)
    np.testing.assert_array_equal(k, k.T)
    assert np.linalg.eigvalsh(k).min() > -1e-12 * np.abs(k).max()


def test_point_energy_equals_box_quadrature_on_same_points():
    lat = omffd.Lattice.box([0, 0], [1, 1], (6, 6))
    params, w = lat.quadrature()
    pts = lat.evaluate(params)
    k1 = box_stiffness(lat)
    par, weights = omffd.EnergyDomain.points(pts, w).integration(lat)
    k2 = assemble_stiffness(lat, par, weights)
    np.testing.assert_allclose(k1, k2, atol=1e-13 * np.abs(k1).max())


def test_sparse_assembly_matches_dense(monkeypatch):
    import omffd.manipulation.stiffness as st

    lat = omffd.Lattice.box([0, 0, 0], [1, 1, 1], (5, 4, 4))
    dense = box_stiffness(lat)
    monkeypatch.setattr(st, "_DENSE_LIMIT", 10)
    sparse = box_stiffness(lat)
    np.testing.assert_allclose(sparse.toarray(), dense, atol=1e-14 * np.abs(dense).max())


def test_sheared_affine_lattice_uses_physical_gradients(rng):
    box = omffd.Lattice.box([0, 0], [2, 1], (5, 5))
    cp = box.control_points.copy()
    cp[..., 0] += 0.4 * cp[..., 1]  # shear: still affine
    lat = omffd.Lattice(cp)
    assert lat.is_affine
    par = rng.random((2000, 2))
    w = rng.random(2000)
    np.testing.assert_allclose(assemble_stiffness(lat, par, w, method="moments"),
                               assemble_stiffness(lat, par, w, method="direct"),
                               atol=1e-12 * np.abs(assemble_stiffness(lat, par, w)).max())


def test_stiffness_scales_with_length_unit_as_l_to_dim_minus_2():
    for dim in (2, 3):
        a = box_stiffness(omffd.Lattice.box(np.zeros(dim), np.ones(dim), 4))
        b = box_stiffness(omffd.Lattice.box(np.zeros(dim), 1000 * np.ones(dim), 4))
        np.testing.assert_allclose(b, a * 1000.0 ** (dim - 2), rtol=1e-10,
                                   atol=1e-12 * np.abs(b).max())


@pytest.mark.parametrize("kwargs, match", [
    (dict(poisson=0.5), "poisson must be in"),
    (dict(young=0.0), "young must be positive"),
])
def test_lame_constants_reject_bad_input(kwargs, match):
    with pytest.raises(ValueError, match=match):
        lame_constants(**kwargs)


def test_assembly_rejects_bad_input():
    lat = omffd.Lattice.box([0, 0], [1, 1], 4)
    par = np.array([[0.5, 0.5], [0.2, 0.2]])
    with pytest.raises(ValueError, match="non-negative"):
        assemble_stiffness(lat, par, [1.0, -1.0])
    with pytest.raises(ValueError, match="shape \\(2,\\)"):
        assemble_stiffness(lat, par, [1.0])
    with pytest.raises(ValueError, match="method must be"):
        assemble_stiffness(lat, par, [1.0, 1.0], method="fast")
    high = omffd.Lattice.box([0, 0], [1, 1], (8, 7), degree=6)
    with pytest.raises(ValueError, match=r"degree <= 5, got degrees \(6, 6\)"):
        assemble_stiffness(high, par, [1.0, 1.0], method="moments")


@pytest.mark.parametrize("dim, degree, basis", [(2, 1, "bspline"), (2, 3, "bspline"),
                                                (3, 2, "bspline"), (3, 3, "bspline"),
                                                (2, None, "bernstein"), (3, None, "bernstein")])
def test_moment_and_direct_assembly_agree_on_scattered_points(dim, degree, basis, rng):
    """The moment contraction is exact: it equals the sum over points of Eq. (39)."""
    shape = (6, 5, 4)[:dim] if basis == "bspline" else (4, 3, 4)[:dim]
    lat = omffd.Lattice.box(np.zeros(dim), np.r_[2.0, 1.0, 0.5][:dim], shape, degree=degree,
                            basis=basis)
    par = rng.random((3000, dim))
    w = rng.random(3000)
    k1 = assemble_stiffness(lat, par, w, method="moments")
    k2 = assemble_stiffness(lat, par, w, method="direct")
    np.testing.assert_allclose(k1, k2, atol=1e-12 * np.abs(k2).max())
