import numpy as np
import pytest

from omffd.aero.wing_geometry import WingGeometry
from omffd.mesh.sphere import enclosed_volume
from omffd.mesh.wing import DLR_F4_REFERENCE, dlr_f4_sections


@pytest.fixture(scope="module")
def wing():
    return WingGeometry.dlr_f4()


def test_dlr_f4_geometry_reference_values_and_read_only_arrays(wing):
    assert wing.ref_area == DLR_F4_REFERENCE["area"] and wing.ref_chord == DLR_F4_REFERENCE["chord"]
    assert wing.semispan == pytest.approx(0.58565)
    assert wing.points.shape == ((2 * wing.n_chord - 2) * wing.n_span, 3)
    assert enclosed_volume(wing.points, wing.triangles) > 0
    for arr in (wing.surface, wing.points, wing.triangles):
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 0
    np.testing.assert_allclose(wing.surface_from_points(wing.points), wing.surface, atol=1e-16)


def test_edge_points_are_the_sections_leading_and_trailing_edges(wing):
    sec = wing.sections
    le, te = wing.edge_points(sec.y / wing.semispan)
    np.testing.assert_allclose(le, sec.leading_edge, atol=1e-15)
    np.testing.assert_allclose(te, sec.trailing_edge, atol=1e-15)
    mid = 0.5 * (sec.y[2] + sec.y[3]) / wing.semispan       # ruled: linear in between
    le_mid, _ = wing.edge_points([mid])
    np.testing.assert_allclose(le_mid[0], 0.5 * (sec.leading_edge[2] + sec.leading_edge[3]))
    with pytest.raises(ValueError, match=r"fractions must be spanwise stations in \[0, 1\]"):
        wing.edge_points([1.2])


def test_lattice_contains_the_wing_and_follows_the_planform(wing):
    lat = wing.lattice()
    emb = lat.embed(wing.points)
    assert emb.n_outside == 0
    layers = lat.control_points[0, :, 0, 1]
    np.testing.assert_allclose(lat.control_points[..., 1], layers[None, :, None] + 0 * lat.
                               control_points[..., 1])     # every layer in a plane y = const
    assert layers[0] == 0.0 and layers[-1] > wing.semispan
    # zero displacement is the identity, a translation of the whole lattice moves the wing
    dP = np.zeros((lat.n, 3))
    np.testing.assert_allclose(emb.deform(dP), wing.points, atol=0)
    dP[:] = [0.01, 0.0, -0.02]
    np.testing.assert_allclose(emb.deform(dP), wing.points + dP[0], atol=1e-14)
    with pytest.raises(ValueError, match="wing points lie outside the lattice"):
        wing.lattice(margins={"chord": -0.2})
    with pytest.raises(ValueError, match="unknown lattice margins"):
        wing.lattice(margins={"span": 0.1})


def test_geometry_input_errors():
    sec = dlr_f4_sections()
    with pytest.raises(ValueError, match="n_vlm_chord must be in 2..11"):
        WingGeometry.from_sections(sec, n_chord=11, n_span=7, n_vlm_chord=12)
    with pytest.raises(ValueError, match="ref_area and ref_chord must be positive"):
        WingGeometry.from_sections(sec, n_chord=11, n_span=7, ref_area=-1.0)
    wing = WingGeometry.from_sections(sec, n_chord=11, n_span=7)   # default: own planform
    assert wing.ref_area == pytest.approx(sec.planform()["area"])
    with pytest.raises(ValueError, match=r"points must have shape \(140, 3\)"):
        wing.surface_from_points(np.zeros((3, 3)))
