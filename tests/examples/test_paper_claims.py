"""The seed paper's qualitative claims about volume meshes (Secs. III and IV.C)."""

import importlib.util
import pathlib

import numpy as np
import pytest

import omffd
from omffd.mesh.airfoil_mesh import airfoil_omesh
from omffd.mesh.quality import structured_quality

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def omesh_case():
    grid = airfoil_omesh("0012", ni=161, nj=41)
    lat = omffd.Lattice.box([-0.5, -0.5], [1.5, 0.5], (10, 10))
    return grid, lat, lat.embed(grid.reshape(-1, 2))


def inverted(grid, lat, emb, **kw):
    dm = omffd.DirectManipulation(lat, [[0.0, 0.0], [1.0, 0.0]], **kw)
    new = emb.deform(dm.solve(np.array([[0.0, 0.2], [0.0, 0.0]]))).reshape(grid.shape)
    return structured_quality(new).n_inverted


def test_direct_linear_overlaps_cells_near_the_leading_edge(omesh_case):
    """Fig. 4: the volume mesh around the leading edge is overlapped."""
    assert inverted(*omesh_case, method="linear") > 0


def test_physics_with_frozen_border_keeps_every_cell_valid(omesh_case):
    """Fig. 6: with the border frozen the deformed mesh is acceptable."""
    assert inverted(*omesh_case, freeze="all") == 0


def test_physics_without_frozen_border_breaks_the_mesh_at_the_lattice_border(omesh_case):
    """Sec. III: without the border constraint the connectivity at the border is wrong."""
    assert inverted(*omesh_case) > 0


def test_table1_physics_ffd_preserves_orthogonality_better_than_springs():
    spec = importlib.util.spec_from_file_location(
        "table1", ROOT / "examples" / "table1_table2_mesh_quality.py")
    table1 = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(table1)
    r = table1.run(81, 25, spring_method="cg")
    assert r["inverted_ffd"] == 0 and r["inverted_spring"] == 0
    assert r["ratios_ffd"]["ort"] < r["ratios_spring"]["ort"]


def test_fig14_ctype_lattice_moves_the_surfaces_independently():
    spec = importlib.util.spec_from_file_location(
        "fig14", ROOT / "examples" / "fig14_ctype_lattice.py")
    fig14 = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(fig14)
    _, _, res = fig14.run()
    rect, ctype = res["rectangular 8 x 8"], res["C-type 16 x 4"]
    assert rect["lattice"].n == ctype["lattice"].n == 64
    assert not ctype["lattice"].is_affine  # a curvilinear, non-parallelepiped lattice
    assert ctype["rmse"] < 1e-12 and rect["rmse"] < 1e-12
    assert ctype["lower_max"] < rect["lower_max"] / 3
