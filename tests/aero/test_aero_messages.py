"""omffd.aero writes plain numbers in its errors (its numpydoc: tests/test_docstrings.py)."""

import numpy as np
import pytest

from omffd.aero.vlm_surface_map import VLMSurfaceMap
from omffd.aero.wing_geometry import WingGeometry
from omffd.aero.wing_parameterization import WingParameterization


@pytest.fixture(scope="module")
def wing():
    return WingGeometry.dlr_f4(n_chord=11, n_span=9)


@pytest.mark.parametrize("call, match", [
    (lambda w: w.edge_points(np.array([0.5, 1.5])), r"got \[0.5, 1.5\]$"),
    (lambda w: w.edge_points([np.float64(-0.2)]), r"got \[-0.2\]$"),
    (lambda w: WingParameterization(w, np.array([0.5, 0.2])), r"got \[0.5, 0.2\]$"),
    (lambda w: WingParameterization.coarse(w).refine(np.array([0.1])), r"got \[0.1\]$"),
    (lambda w: VLMSurfaceMap(np.float64(11.0), 9, 5), r"n_chord must be an integer >= 3, "
                                                      r"got 11.0$"),
])
def test_error_messages_write_plain_numbers(wing, call, match):
    with pytest.raises(ValueError, match=match) as info:
        call(wing)
    assert "array(" not in str(info.value) and "np." not in str(info.value)


def test_flight_point_names_given_as_numpy_strings_read_plainly():
    from omffd.aero.wing_multipoint_model import _check_points

    with pytest.raises(ValueError, match=r"^points\['m075'\]: the Mach number") as err:
        _check_points({np.str_("m075"): 1.5})
    assert "np." not in str(err.value)
