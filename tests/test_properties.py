"""Options read at construction cannot be re-assigned afterwards (omffd/_properties.py)."""

import inspect

import numpy as np
import pytest

import omffd
from omffd.manipulation.corotational import CorotationalManipulation

PILOTS = [[0.3, 0.3], [0.7, 0.6]]


def _objects():
    lat = omffd.Lattice.box([0.0, 0.0], [1.0, 1.0], (5, 5))
    g = np.linspace(0.0, 1.0, 4)
    rbf = omffd.RBFSpace(np.stack(np.meshgrid(g, g, indexing="ij"), -1).reshape(-1, 2))
    return [lat, rbf, lat.bases[0], omffd.Lattice.box([0, 0], [1, 1], (3, 3),
                                                      basis="bernstein").bases[1],
            lat.embed(PILOTS), rbf.embed(PILOTS), omffd.EnergyDomain("box"),
            omffd.DirectManipulation(lat, PILOTS), CorotationalManipulation(lat, PILOTS)]


@pytest.mark.parametrize("obj", _objects(), ids=lambda o: type(o).__name__)
def test_no_constructor_option_can_be_assigned_after_construction(obj):
    # e.g. dm.freeze = "all", lat.knots = [...] or rbf.value = 0.5 used to be accepted and
    # ignored (a new attribute that nothing reads)
    cls = type(obj)
    names = [p for p in inspect.signature(cls.__init__).parameters if p != "self"]
    assert names
    for name in names:
        with pytest.raises(AttributeError, match=name):
            setattr(obj, name, getattr(obj, name, None))
        assert name not in vars(obj)
    obj.label = "a user's own attribute is still allowed"
    assert obj.label.startswith("a user")


def test_the_message_says_why_and_what_to_do():
    lat = omffd.Lattice.box([0.0, 0.0], [1.0, 1.0], (5, 5))
    with pytest.raises(AttributeError, match=r"^Lattice\.knots is fixed at construction \(a "
                                             r"new value would not be used\): make a new "
                                             r"Lattice$"):
        lat.knots = None
