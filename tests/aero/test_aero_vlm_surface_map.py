import numpy as np
import pytest

from omffd.aero.vlm_surface_map import VLMSurfaceMap
from omffd.aero.wing_geometry import WingGeometry


@pytest.fixture(scope="module")
def wing():
    return WingGeometry.dlr_f4(n_chord=21, n_span=9)


@pytest.fixture(scope="module")
def vmap(wing):
    return VLMSurfaceMap(wing.n_chord, wing.n_span, 5)


def test_camber_mesh_is_the_mid_surface_in_openaerostruct_order(wing, vmap):
    mesh = vmap.mesh(wing.points)
    s = wing.surface
    n = wing.n_chord
    up, lo = s[:n][::-1], s[n - 1:]                     # LE -> TE, root -> tip
    ks = [0, 5, 10, 15, 20]
    expect = 0.5 * (up[ks] + lo[ks])[:, ::-1]           # tip first
    expect[..., 1] *= -1.0                              # left half wing, y <= 0
    np.testing.assert_allclose(mesh, expect, atol=1e-15)
    assert mesh[0, 0, 1] == pytest.approx(-wing.semispan) and mesh[0, -1, 1] == 0.0
    np.testing.assert_allclose(mesh[0], s[n - 1, ::-1] * [1, -1, 1], atol=1e-15)  # the LE


def test_dlr_f4_thickness_to_chord_is_15_percent_inboard_and_12_outboard():
    wing = WingGeometry.dlr_f4()
    vmap = VLMSurfaceMap(wing.n_chord, wing.n_span, 5)
    station = vmap.station_thickness_to_chord(wing.points)
    y = wing.span_stations
    np.testing.assert_allclose(station[y <= wing.sections.y[1]], 0.1498, atol=5e-4)
    np.testing.assert_allclose(station[y >= wing.sections.y[2]], 0.1219, atol=5e-4)
    panel = vmap.thickness_to_chord(wing.points)
    np.testing.assert_allclose(panel, 0.5 * (station[::-1][1:] + station[::-1][:-1]))


def test_thickness_to_chord_is_invariant_to_rigid_motions(wing, vmap, rng):
    q, _ = np.linalg.qr(rng.standard_normal((3, 3)))
    moved = wing.points @ q.T + rng.standard_normal(3)
    np.testing.assert_allclose(vmap.thickness_to_chord(moved),
                               vmap.thickness_to_chord(wing.points), rtol=1e-12)
    scaled = 1000.0 * wing.points                     # and to the length unit
    np.testing.assert_allclose(vmap.thickness_to_chord(scaled),
                               vmap.thickness_to_chord(wing.points), rtol=1e-12)


def test_thickness_to_chord_jacobian_matches_central_differences(wing, vmap, rng):
    pts = wing.points + 1e-3 * rng.standard_normal(wing.points.shape)
    jac = vmap.thickness_to_chord_jacobian(pts).toarray()
    h = 1e-7
    cols = rng.choice(pts.size, 60, replace=False)
    # nodes where the thickest station sits, so the entries are not all zero
    cols = np.r_[cols, np.flatnonzero(np.abs(jac).sum(axis=0))[:60]]
    for c in cols:
        e = np.zeros(pts.size)
        e[c] = h
        fd = (vmap.thickness_to_chord((pts.ravel() + e).reshape(pts.shape))
              - vmap.thickness_to_chord((pts.ravel() - e).reshape(pts.shape))) / (2 * h)
        np.testing.assert_allclose(jac[:, c], fd, atol=1e-7)
    assert np.count_nonzero(jac) > 0


def test_surface_map_input_errors(wing, vmap):
    with pytest.raises(ValueError, match="n_vlm_chord .* must not exceed n_chord"):
        VLMSurfaceMap(5, 4, 6)
    with pytest.raises(ValueError, match="n_span must be an integer >= 2"):
        VLMSurfaceMap(5, 1, 3)
    with pytest.raises(ValueError, match=r"points must have shape \(360, 3\), got \(359, 3\)"):
        vmap.mesh(wing.points[:-1])
