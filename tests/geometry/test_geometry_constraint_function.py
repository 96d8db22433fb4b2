"""The constraint-function interface (an ABC, not attribute probes) and the lattice check."""

import re

import numpy as np
import pytest
import scipy.sparse as sp

import omffd
from omffd.geometry import (
    ConstraintFunction,
    EdgeRadius,
    EnclosedVolume,
    Geometry,
    ReferenceAxis,
    SurfaceArea,
    ThicknessGrid,
)


class Height(ConstraintFunction):
    """A user's constraint: the z coordinate of one point."""

    size = 1

    def __init__(self, point):
        self.points = np.array([point], dtype=float)

    def value(self, x):
        return np.asarray(x, dtype=float).reshape(-1, 3)[:, 2]

    def gradient(self, x):
        return sp.csr_matrix(([1.0], ([0], [2])), shape=(1, 3))


def geometry():
    geo = Geometry()
    geo.add_lattice("box", omffd.Lattice.box([0, 0, 0], [1, 1, 1], (4, 4, 4)),
                    pilots=[[0.5, 0.5, 0.5]], freeze="all")
    geo.add_pilot_variable("lift", "box", mask=[[False, False, True]])
    return geo


def test_the_built_in_constraints_are_constraint_functions():
    for cls in (ThicknessGrid, EdgeRadius, EnclosedVolume, SurfaceArea):
        assert issubclass(cls, ConstraintFunction)


def test_a_user_subclass_is_a_constraint_with_exact_jacobian():
    geo = geometry()
    geo.add_constraint("height", Height([0.5, 0.5, 0.5]))
    geo.update({"lift": [0.1]})
    assert geo.constraint_values()["height"] == pytest.approx([0.6], abs=1e-12)
    np.testing.assert_allclose(np.asarray(geo.constraint_jacobian("height")["lift"]), [[1.0]],
                               atol=1e-10)


@pytest.mark.parametrize("thing", [object(), {"points": np.zeros((1, 3)), "size": 1}])
def test_anything_else_is_refused_naming_the_interface(thing):
    # an object with points/size/value/gradient attributes was accepted by hasattr probes
    with pytest.raises(TypeError, match=re.escape(
            "constraint 'c' must be a ConstraintFunction (ThicknessGrid, EdgeRadius, "
            f"EnclosedVolume, SurfaceArea or a subclass), got {type(thing).__name__}")):
        geometry().add_constraint("c", thing)


def test_an_incomplete_subclass_cannot_be_built():
    class NoGradient(ConstraintFunction):
        def value(self, x):
            return np.zeros(1)

    with pytest.raises(TypeError, match="abstract"):
        NoGradient()


def test_reference_axis_from_sections_needs_a_3d_lattice():
    with pytest.raises(TypeError, match="^lattice must be an omffd.Lattice, got dict$"):
        ReferenceAxis.from_sections({"dim": 3}, "j")
    with pytest.raises(ValueError, match="^lattice must be a 3-D omffd.Lattice, got a 2-D one$"):
        ReferenceAxis.from_sections(omffd.Lattice.box([0, 0], [1, 1], (4, 4)), "j")
