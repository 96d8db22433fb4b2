from importlib import resources

import numpy as np
import pytest
from scipy.integrate import trapezoid

from omffd.mesh.sphere import enclosed_volume
from omffd.mesh.wing import (
    DLR_F4_REFERENCE,
    WingSections,
    dlr_f4_sections,
    read_wing_sections,
    wing_surface,
    wing_triangulation,
)


@pytest.fixture(scope="module")
def f4():
    """The DLR-F4 sections shipped in the package, in millimetres as published."""
    return dlr_f4_sections(scale=1.0)


def test_dlr_f4_ships_with_the_package_and_reads_from_a_plain_directory(tmp_path):
    data = resources.files("omffd.data").joinpath("dlr_f4")
    assert "AGARD AR-303" in data.joinpath("SOURCE.txt").read_text()
    for f in data.iterdir():            # the same files copied to a plain directory read alike
        (tmp_path / f.name).write_bytes(f.read_bytes())
    a, b = dlr_f4_sections(), read_wing_sections(str(tmp_path), scale=1e-3)
    np.testing.assert_array_equal(a.y, b.y)
    for ua, ub in zip(a.upper + a.lower, b.upper + b.lower):
        np.testing.assert_array_equal(ua, ub)
    assert a.y[-1] == pytest.approx(DLR_F4_REFERENCE["semispan"])   # metres by default


def test_read_dlr_f4_sections_and_planform(f4):
    np.testing.assert_allclose(f4.y, [0.0, 74.2108, 235.051, 410.350, 585.650])
    assert f4.names == ("eta0000", "eta0126", "eta0400", "eta0700", "eta1000")
    plan = f4.planform()
    assert plan["semispan"] == pytest.approx(585.65)
    assert plan["le_sweep_deg"] == pytest.approx(27.1, abs=0.2)          # SOURCE.txt: ~27.1
    np.testing.assert_allclose(plan["te_sweep_panels_deg"][:2], 0.0, atol=0.2)   # unswept
    np.testing.assert_allclose(plan["te_sweep_panels_deg"][2:], 19.0, atol=0.2)  # ~19 deg
    # reference area 0.1454 m^2 and MAC 141.2 mm are of a reference trapezoid: within 2 / 4 %
    assert plan["area"] == pytest.approx(0.1454e6, rel=0.02)
    assert plan["mac"] == pytest.approx(141.2, rel=0.04)


def test_wing_surface_passes_through_the_sections(f4):
    for k, side in ((0, "upper"), (3, "lower")):
        data = (f4.upper if side == "upper" else f4.lower)[k]
        xi = (data[:, 0] - data[0, 0]) / (data[-1, 0] - data[0, 0])
        xi[0], xi[-1] = 0.0, 1.0
        surf = wing_surface(f4, n_span=9, chord_stations=xi)
        j = int(np.flatnonzero(np.isclose(surf[0, :, 1], f4.y[k]))[0])
        n = xi.size
        ring = surf[:, j]
        part = ring[:n][::-1] if side == "upper" else ring[n - 1:]
        np.testing.assert_allclose(part[:, [0, 2]], data, atol=1e-9)
        np.testing.assert_allclose(part[:, 1], f4.y[k])


def test_wing_surface_is_ruled_between_stations(f4):
    surf = wing_surface(f4, n_chord=31, n_span=41)
    y = surf[0, :, 1]
    for yk in f4.y:
        assert np.any(np.isclose(y, yk))
    # between two stations every chordwise node moves on a straight line in y
    inside = (y >= f4.y[2]) & (y <= f4.y[3])
    seg = surf[:, inside]
    w = (seg[0, :, 1] - f4.y[2]) / (f4.y[3] - f4.y[2])
    lin = (1 - w)[None, :, None] * seg[:, :1] + w[None, :, None] * seg[:, -1:]
    np.testing.assert_allclose(seg, lin, atol=1e-9)


def test_closed_wing_triangulation_volume(f4):
    points, tris = wing_triangulation(wing_surface(f4, n_chord=41, n_span=25))
    edges = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    unique = np.unique(edges, axis=0)
    assert len(unique) == len(edges)
    rev = {tuple(e) for e in unique[:, ::-1]}
    assert all(tuple(e) in rev for e in unique)
    vol = enclosed_volume(points, tris)
    # ruled wing: section areas integrated in y (Simpson per panel, with the mid-panel ring)
    fine = wing_surface(f4, n_chord=41, n_span=2 * 4 + 1 + 4 * 20)
    ys = fine[0, :, 1]
    x, z = fine[:-1, :, 0], fine[:-1, :, 2]
    area = 0.5 * np.abs(np.sum(x * np.roll(z, -1, 0) - z * np.roll(x, -1, 0), axis=0))
    assert vol == pytest.approx(trapezoid(area, ys), rel=2e-3)
    assert vol > 0


def test_wing_from_arrays_volume_and_orientation():
    x = np.linspace(0.0, 1.0, 41)
    t = 0.1 * np.sin(np.pi * x)
    sections = WingSections.from_arrays(
        y=[0.0, 1.0, 3.0], upper=[np.column_stack([x, t])] * 3,
        lower=[np.column_stack([x, -t])] * 3)
    points, tris = wing_triangulation(wing_surface(sections, n_chord=81, n_span=7))
    assert enclosed_volume(points, tris) == pytest.approx(3.0 * 0.4 / np.pi, rel=2e-3)
    assert enclosed_volume(points, tris[:, ::-1]) < 0


def test_wing_input_errors(tmp_path):
    x = np.linspace(0.0, 1.0, 5)
    up, lo = np.column_stack([x, x * (1 - x)]), np.column_stack([x, -x * (1 - x)])
    with pytest.raises(ValueError, match="strictly increasing stations"):
        WingSections.from_arrays(y=[1.0, 0.0], upper=[up, up], lower=[lo, lo])
    with pytest.raises(ValueError, match="same leading-edge point"):
        WingSections.from_arrays(y=[0.0, 1.0], upper=[up, up], lower=[lo + 0.1, lo])
    sec = WingSections.from_arrays(y=[0.0, 1.0], upper=[up, up], lower=[lo, lo])
    with pytest.raises(ValueError, match="n_span must be at least the number of sections"):
        wing_surface(sec, n_span=1)
    with pytest.raises(FileNotFoundError, match="no SOURCE.txt"):
        read_wing_sections(tmp_path)
    (tmp_path / "SOURCE.txt").write_text("sec1: 0.0\n")
    (tmp_path / "sec1.csv").write_text("x,z\n0,0\n")
    with pytest.raises(ValueError, match="must have the header xup,zup,xlow,zlow"):
        read_wing_sections(tmp_path)
    (tmp_path / "sec1.csv").unlink()
    (tmp_path / "sec2.csv").write_text("xup,zup,xlow,zlow\n")
    with pytest.raises(ValueError, match="no spanwise station for section 'sec2'"):
        read_wing_sections(tmp_path)
