"""The Newton iterations of the geometric constraints report truthfully when they stop."""

import re

import numpy as np
import pytest

import omffd
from omffd.manipulation.constraints import AreaConstraint, ThicknessConstraint
from omffd.mesh.naca import naca4

FOIL = naca4("0012", 81)[:-1]
PILOTS = np.array([[0.0, 0.0], [1.0, 0.0], [0.3, 0.06]])
DX = np.array([[0.0, 0.0], [0.0, 0.0], [0.0, 0.04]])
START = ("geometric constraints (AreaConstraint, ThicknessConstraint): the Newton iterations "
         "did not converge in 60 steps: ")
END = " (both must reach 1e-12); the pilot displacements or the targets may be too large for them"


def manipulation(station):
    lat = omffd.Lattice.box([-0.2, -0.3], [1.2, 0.3], (10, 8))
    # the thickness 0.0914 there pulled to 0.2 along with the area: 60 steps are too few
    thickness = ThicknessConstraint([station, 0.0457], [station, -0.0457], target=0.2)
    return omffd.DirectManipulation(lat, PILOTS, constraints=[AreaConstraint(FOIL), thickness])


def test_met_constraints_with_a_moving_solution_are_not_called_unmet():
    # it said "not met after 60 Newton iterations (scaled residuals 1.1e-15)"
    with pytest.raises(ValueError) as info:
        manipulation(0.3).solve(DX)
    message = str(info.value)
    pattern = (re.escape(START + "the constraints are met (scaled residual ") + r"\d\.\de-1[5-7]"
               + re.escape(") but the solution still moves, last relative step ")
               + r"(\d\.\de-0[5-9])" + re.escape(END))
    match = re.fullmatch(pattern, message)
    assert match, message
    assert float(match.group(1)) > 1e-12


def test_unmet_constraints_give_their_residual_at_the_last_iterate():
    dm = manipulation(0.6)
    with pytest.raises(ValueError) as info:
        dm.solve(DX)
    match = re.fullmatch(re.escape(START + "the constraints are not met (scaled residual ")
                         + r"(\d\.\de-\d\d)" + re.escape("), last relative step ")
                         + r"(\d\.\de-\d\d)" + re.escape(END), str(info.value))
    assert match, str(info.value)
    assert float(match.group(1)) > 1e-12 and float(match.group(2)) > 1e-12
