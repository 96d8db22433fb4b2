"""The one explicit space interface (omffd/space.py) and who uses it."""

import pathlib
import re

import numpy as np
import pytest

import omffd
from omffd.space import Space, SpaceEmbedding

ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def rbf():
    g = np.linspace(0.0, 1.0, 5)
    return omffd.RBFSpace(np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2))


def test_lattices_and_rbf_centres_are_spaces_with_embeddings(rbf, any_lattice):
    for space in (rbf, any_lattice):
        assert isinstance(space, Space)
        emb = space.embed(np.full((3, space.dim), 0.5))
        assert isinstance(emb, SpaceEmbedding)
        assert emb.shape == (3, space.n) and emb.blending.shape == (3, space.n)


def test_a_space_must_implement_every_member():
    class Half(Space):
        n, dim, size, control_points = 1, 2, 1.0, None

    with pytest.raises(TypeError, match="abstract"):
        Half()


def test_check_dp_names_the_shape(rbf):
    with pytest.raises(ValueError, match=r"dP must have shape \(n, dim\) = \(25, 2\)"):
        rbf.check_dp(np.zeros((24, 2)))


def test_rbf_centres_have_no_faces_and_no_box(rbf):
    with pytest.raises(ValueError, match="freeze needs a lattice .* use fixed= with centre"):
        rbf.border_indices("all")
    with pytest.raises(ValueError, match="energy 'box' needs a lattice"):
        rbf.quadrature()
    with pytest.raises(ValueError, match="freeze needs a lattice"):
        omffd.DirectManipulation(rbf, [[0.5, 0.5], [0.2, 0.7]], freeze="all")
    with pytest.raises(ValueError, match="energy 'box' needs a lattice"):
        omffd.DirectManipulation(rbf, [[0.5, 0.5], [0.2, 0.7]])


def test_an_object_that_is_no_space_is_a_type_error():
    with pytest.raises(TypeError, match="space must be an omffd Space"):
        omffd.DirectManipulation(np.zeros((3, 3, 2)), [[0.5, 0.5]])


def test_rbf_space_attributes_are_read_only(rbf):
    for name in ("n", "dim", "H", "radius", "polynomial", "control_points"):
        with pytest.raises(AttributeError):
            setattr(rbf, name, None)
    with pytest.raises(ValueError, match="read-only"):
        rbf.H[0, 0] = 1.0


# modules that work on "a space" through the interface only: no probes, no private reads
CLIENTS = sorted((ROOT / "omffd" / "manipulation").rglob("*.py")) + sorted(
    (ROOT / "omffd" / "om").rglob("*.py"))
PRIVATE = re.compile(r"\b(space|lattice|lat|emb|embedding|lin|linear|dm|self\.linear|"
                     r"self\._linear|self\._space|self\.space|g|b|con)\._[a-z]\w*")


@pytest.mark.parametrize("path", CLIENTS, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_no_hasattr_probe_and_no_private_read_of_another_object(path):
    text = path.read_text()
    assert "hasattr(" not in text
    assert "getattr(" not in text or path.name == "__init__.py"  # the lazy namespace
    assert not PRIVATE.findall(text), PRIVATE.findall(text)


def test_no_public_signature_has_a_private_keyword():
    import inspect

    for cls in (omffd.DirectManipulation, omffd.CorotationalManipulation, omffd.Lattice,
                omffd.RBFSpace):
        params = inspect.signature(cls).parameters
        assert not [p for p in params if p.startswith("_")], cls


def test_embedding_interface_check_never_assembles_the_blending(monkeypatch):
    # a runtime Protocol's isinstance evaluates every member, which assembled b (gigabytes at
    # millions of points, or an error for dense RBF blending); the ABC check reads no member
    lat = omffd.Lattice.box([0, 0, 0], [1, 1, 1], (6, 6, 6))
    monkeypatch.setattr(omffd.Embedding, "csr_budget", 0)
    emb = lat.embed(np.random.default_rng(0).uniform(0.1, 0.9, (500, 3)))
    assert emb.storage == "factored"
    assert isinstance(emb, SpaceEmbedding)
    assert emb.storage == "factored"
