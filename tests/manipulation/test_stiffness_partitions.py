"""The stiffness of a point set is the sum of the stiffness of its parts (what MPI sums)."""

import numpy as np
import pytest

import omffd
import omffd.manipulation.stiffness as stiffness
from omffd.manipulation import assemble_stiffness


@pytest.mark.parametrize("dim", [2, 3])
def test_stiffness_is_additive_over_a_partition_of_the_points_and_exactly_symmetric(rng, dim):
    lat = omffd.Lattice.box([0.0] * dim, [2.0, 1.0, 1.0][:dim], (6, 5, 4)[:dim])
    params = rng.random((4000, dim))
    w = rng.random(4000)
    whole = assemble_stiffness(lat, params, w)
    parts = sum(assemble_stiffness(lat, params[s], w[s])
                for s in (slice(0, 1000), slice(1000, 1001), slice(1001, 4000)))
    assert np.array_equal(whole, whole.T)
    assert np.abs(parts - whole).max() <= 1e-14 * np.abs(whole).max()


def test_dense_and_sparse_assembly_agree(rng, monkeypatch):
    lat = omffd.Lattice.box([0, 0, 0], [1, 1, 1], (5, 4, 4))
    params, w = rng.random((3000, 3)), rng.random(3000)
    dense = assemble_stiffness(lat, params, w)
    monkeypatch.setattr(stiffness, "_DENSE_LIMIT", 0)
    sparse = assemble_stiffness(lat, params, w)
    assert np.abs(sparse.toarray() - dense).max() <= 1e-14 * np.abs(dense).max()


def test_no_integration_points_give_a_zero_stiffness():
    lat = omffd.Lattice.box([0, 0], [1, 1], (4, 4))
    k = assemble_stiffness(lat, np.zeros((0, 2)), np.zeros(0))
    assert k.shape == (32, 32) and not k.any()


def test_energy_domains_without_points_are_refused():
    with pytest.raises(ValueError, match="needs at least one node"):
        omffd.EnergyDomain.mesh_nodes(np.zeros((0, 2)), np.zeros(0))
    with pytest.raises(ValueError, match="needs at least one point"):
        omffd.EnergyDomain.distance(np.zeros((0, 2)), np.zeros(0), [[0.0, 0.0]])


@pytest.mark.parametrize("degree", [(3, 3, 2), (3, 2, 1), 2])
def test_moment_grams_equal_direct_grams_for_mixed_degrees_and_sheared_boxes(rng, degree):
    from omffd.lattice.grams import lattice_gradient_grams

    box = omffd.Lattice.box([0.0, 0.0, 0.0], [2.0, 1.0, 1.5], (5, 4, 3), degree=degree)
    shear = np.array([[1.0, 0.3, 0.0], [-0.2, 1.0, 0.1], [0.0, 0.0, 1.0]])
    sheared = omffd.Lattice(box.control_points @ shear.T, degree=degree)
    for lat in (box, sheared):
        assert lat.is_affine
        params, w = rng.random((3000, 3)), rng.random(3000)
        fast = {tuple(c): g for c, g in lattice_gradient_grams(lat, params, w, "moments")}
        ref = {tuple(c): g for c, g in lattice_gradient_grams(lat, params, w, "direct")}
        assert fast.keys() == ref.keys()
        for key, g in ref.items():
            assert np.abs(fast[key] - g).max() <= 1e-13 * np.abs(g).max()
