"""The state of an embedding (omffd/embedding.py and its two subclasses) is read-only."""

import numpy as np
import pytest

import omffd


@pytest.fixture(params=["lattice", "rbf"])
def embedding(request):
    g = np.linspace(0.0, 1.0, 5)
    if request.param == "lattice":
        space = omffd.Lattice.box([0.0, 0.0], [1.0, 1.0], (6, 5))
    else:
        space = omffd.RBFSpace(np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2))
    pts = np.random.default_rng(3).uniform(-0.1, 1.1, (40, 2))
    return space.embed(pts, outside="fixed")


@pytest.mark.parametrize("name", ["space", "points", "params", "inside", "n_outside"])
def test_embedding_attributes_cannot_be_reassigned(embedding, name):
    before = getattr(embedding, name)
    with pytest.raises(AttributeError, match=name):
        setattr(embedding, name, None)
    assert getattr(embedding, name) is before


def test_embedding_arrays_and_blending_are_read_only(embedding):
    dP = np.random.default_rng(4).normal(size=(embedding.space.n, 2))
    moved = embedding.deform(dP)
    for array in (embedding.points, embedding.params, embedding.inside):
        with pytest.raises(ValueError, match="read-only"):
            array[...] = 0
    b = embedding.blending
    for array in (b.data, b.indices, b.indptr):  # b.data[:] = 0 used to change the embedding
        with pytest.raises(ValueError, match="read-only"):
            array[...] = 0
    assert np.array_equal(embedding.deform(dP), moved)
    # the products with the read-only matrix still work, forward and reverse
    np.testing.assert_allclose(embedding.points + b @ dP, moved, rtol=0, atol=1e-14)
    v = np.ones((embedding.n_points, 2))
    np.testing.assert_allclose(embedding.rmatvec(v), b.T @ v, rtol=0, atol=1e-13)
