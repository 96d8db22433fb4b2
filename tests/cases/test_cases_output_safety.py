"""omffd deform never loses input: output = input by any spelling, modes, paths checked first."""

import os
import stat

import numpy as np
import pytest

import omffd.cases.deform_space as deform_space
from omffd.cli import main
from omffd.io import read_plot3d, write_plot3d
from omffd.mesh.airfoil_mesh import airfoil_omesh

CASE = """
[mesh]
input = "{input}"
{output}

[lattice]
lower = [-0.5, -0.5]
upper = [1.5, 0.5]
shape = [8, 8]

[manipulation]
freeze = "all"

[[pilots]]
point = [0.0, 0.0]
displacement = [0.0, 0.02]

[[pilots]]
point = [1.0, 0.0]
displacement = [0.0, 0.0]
"""


@pytest.fixture
def folder(tmp_path, monkeypatch):
    write_plot3d(tmp_path / "omesh.xyz", [airfoil_omesh(ni=41, nj=9)])
    os.chmod(tmp_path / "omesh.xyz", 0o644)
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.fixture
def no_work(monkeypatch):
    """Fail the test if the deformation is computed."""
    def forbidden(*args, **kwargs):
        raise AssertionError("the case computed before refusing its output")

    monkeypatch.setattr(deform_space, "build_space", forbidden)


def write_case(output=None, input="omesh.xyz", name="case.toml"):
    line = "" if output is None else f'output = "{output}"'
    with open(name, "w") as f:
        f.write(CASE.format(input=input, output=line))
    return name


def run(*args):
    return main(["deform", *args, "--quiet"])


@pytest.mark.parametrize("spelling", ["omesh.xyz", "./omesh.xyz", "sub/../omesh.xyz", "{abs}",
                                      "link.xyz", "hard.xyz"])
def test_output_equal_to_input_by_any_spelling_is_refused(folder, capsys, no_work, spelling):
    (folder / "sub").mkdir()
    (folder / "link.xyz").symlink_to(folder / "omesh.xyz")
    os.link(folder / "omesh.xyz", folder / "hard.xyz")
    before = (folder / "omesh.xyz").read_bytes()
    write_case(spelling.format(abs=folder / "omesh.xyz"))
    assert run("case.toml", "--overwrite") == 1
    err = capsys.readouterr().err
    assert "is the input mesh" in err and "only --in-place may write the input" in err
    assert err.count("omesh.xyz") >= 1 and err.count("\n") == 1
    assert (folder / "omesh.xyz").read_bytes() == before


def test_output_equal_to_another_input_is_refused_even_with_overwrite(folder, capsys, no_work):
    write_case("case.toml")
    assert run("case.toml", "--overwrite") == 1
    assert "is the case file" in capsys.readouterr().err
    assert "[mesh]" in (folder / "case.toml").read_text()


def test_in_place_keeps_the_mode_and_a_new_file_gets_the_umask(folder, capsys):
    old = os.umask(0o022)
    try:
        write_case()
        assert run("case.toml") == 0
        assert stat.S_IMODE(os.stat("omesh_deformed.xyz").st_mode) == 0o644
        os.chmod("omesh.xyz", 0o640)
        before = read_plot3d("omesh.xyz").blocks[0]
        assert run("case.toml", "--in-place") == 0
        assert stat.S_IMODE(os.stat("omesh.xyz").st_mode) == 0o640   # was 0600 with meshio
        after = read_plot3d("omesh.xyz").blocks[0]
        assert not np.array_equal(before, after)
    finally:
        os.umask(old)


def test_in_place_with_another_output_is_refused(folder, capsys, no_work):
    write_case("other.xyz")
    assert run("case.toml", "--in-place") == 1
    err = capsys.readouterr().err
    assert "--in-place writes the input" in err and "other.xyz" in err


@pytest.mark.parametrize("output, message", [
    ("nodir/out.xyz", r"cannot write nodir/out\.xyz: directory .*nodir does not exist"),
    ("out.vtu", r"cannot write out\.vtu: a Plot3D input is written as Plot3D"),
    ("sub", r"cannot write sub: it is a directory"),
])
def test_output_path_checked_before_any_work(folder, capsys, no_work, output, message):
    (folder / "sub").mkdir()
    write_case(output)
    assert run("case.toml") == 1
    err = capsys.readouterr().err
    import re

    assert re.search(message, err), err
    assert err.count("\n") == 1 and "Traceback" not in err


def test_output_where_no_file_can_be_created_is_refused_before_any_work(folder, capsys,
                                                                       no_work, monkeypatch):
    # an output in /proc passed the permission checks and failed after the computation
    import tempfile

    def mkstemp(*args, **kwargs):
        raise FileNotFoundError(2, "No such file or directory")

    write_case("out.xyz")
    monkeypatch.setattr(tempfile, "mkstemp", mkstemp)
    assert run("case.toml") == 1
    err = capsys.readouterr().err
    assert err == ("omffd deform: error: cannot write out.xyz: no file can be "
                   f"created in {folder} (No such file or directory)\n")


@pytest.fixture
def quad_vtu(folder):
    meshio = pytest.importorskip("meshio")
    from omffd.mesh.volumes import structured_cells

    grid = airfoil_omesh(ni=41, nj=9)
    pts = np.column_stack([grid.reshape(-1, 2), np.zeros(grid.shape[0] * grid.shape[1])])
    quads, _ = structured_cells(grid.shape[:2], periodic_i=False)
    meshio.write("quads.vtu", meshio.Mesh(pts, [("quad", quads)]))
    return folder / "quads.vtu"


@pytest.mark.parametrize("output, message", [
    ("out.stl", r"cannot write out\.stl: the stl format holds only triangle cells, not quad"),
    ("out.foo", r"cannot write out\.foo: unknown mesh extension '\.foo'; known mesh extensions"),
    ("out.xyz", r"cannot write out\.xyz: a Plot3D file holds structured blocks"),
    ("out.bdf", r"cannot write out\.bdf: nastran output is not supported: meshio's Nastran "
                r"writer fails on ordinary coordinates"),   # it failed after the computation
])
def test_meshio_output_refused_up_front(quad_vtu, capsys, no_work, output, message):
    write_case(output, input="quads.vtu")
    assert run("case.toml") == 1
    err = capsys.readouterr().err
    import re

    assert re.search(message, err), err
    assert ".tmp" not in err and ".out." not in err
    assert sorted(os.listdir(".")) == ["case.toml", "omesh.xyz", "quads.vtu"]


def test_meshio_format_conversion_and_mode(quad_vtu, capsys):
    pytest.importorskip("meshio")
    old = os.umask(0o027)
    try:
        write_case("out.su2", input="quads.vtu")
        assert run("case.toml") == 0
    finally:
        os.umask(old)
    assert stat.S_IMODE(os.stat("out.su2").st_mode) == 0o640
    from omffd.io import read_mesh

    assert [c.type for c in read_mesh("out.su2").cells] == ["quad"]
