"""The omffd command: exit codes, no tracebacks, --debug, --version, python -m omffd, registry."""

import pathlib
import subprocess
import sys
import types

import pytest

import omffd
import omffd.cli as cli
from omffd.cli import main

ROOT = pathlib.Path(__file__).resolve().parents[2]
BUILTIN = cli.SUBCOMMANDS

GOOD = """
[mesh]
input = "grid.xyz"
[lattice]
lower = [-0.5, -0.5]
upper = [1.5, 0.5]
shape = [6, 6]
[[pilots]]
point = [0.0, 0.0]
displacement = [0.0, 0.01]
[[pilots]]
point = [1.0, 0.0]
displacement = [0.0, 0.0]
"""


def omffd_command(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "omffd", *args], capture_output=True,
                          text=True, cwd=cwd or ROOT, timeout=120,
                          env={**__import__("os").environ, "PYTHONPATH": str(ROOT)})


def test_version_and_python_dash_m():
    out = omffd_command("--version")
    assert out.returncode == 0 and out.stdout.strip() == f"omffd {omffd.__version__}"
    out = omffd_command("--help")
    assert out.returncode == 0 and "deform" in out.stdout and "demo" in out.stdout
    assert "usage: omffd" in out.stdout


@pytest.mark.parametrize("argv", [[], ["nope"], ["deform"], ["deform", "a.toml", "--colour"],
                                  ["demo", "airfoil", "--points", "x"],
                                  ["demo", "airfoil", "--points", "2"]])
def test_usage_errors_exit_2(argv, capsys):
    assert main(argv) == 2
    assert "usage: omffd" in capsys.readouterr().err


@pytest.fixture
def case_folder(tmp_path):
    import numpy as np

    from omffd.io import write_plot3d

    g = np.stack(np.meshgrid(np.linspace(0, 1, 5), np.linspace(-0.2, 0.2, 4), indexing="ij"), -1)
    write_plot3d(tmp_path / "grid.xyz", [g])
    (tmp_path / "good.toml").write_text(GOOD)
    return tmp_path


BAD_INPUTS = {
    "missing.toml": None,
    "garbage.toml": "[[[ not toml",
    "type.toml": GOOD.replace("[6, 6]", '"6x6"'),
    "pilot.toml": GOOD.replace("[0.0, 0.01]", '"up"'),
    "outside.toml": GOOD.replace("[1.0, 0.0]", "[9.0, 0.0]"),
    "same.toml": GOOD.replace("[lattice]", 'output = "grid.xyz"\n[lattice]'),
    "nodir.toml": GOOD.replace("[lattice]", 'output = "no/where.xyz"\n[lattice]'),
    "coincide.toml": GOOD.replace("[1.0, 0.0]", "[0.0, 0.0]"),
    "binary.toml": "\udcff",
}


def write_bad(folder, name):
    text = BAD_INPUTS[name]
    if text == "\udcff":
        (folder / name).write_bytes(b"\xff\xfe")
    elif text is not None:
        (folder / name).write_text(text)


@pytest.mark.parametrize("name", sorted(BAD_INPUTS))
def test_bad_input_exits_1_with_one_line(case_folder, name, capsys, monkeypatch):
    write_bad(case_folder, name)
    monkeypatch.chdir(case_folder)
    assert main(["deform", name, "--quiet"]) == 1     # an escaping exception fails the test
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("omffd deform: error: "), captured.err
    assert captured.out == ""


@pytest.mark.parametrize("name", ["type.toml", "outside.toml"])
def test_no_traceback_in_a_real_process_and_debug_shows_it(case_folder, name):
    write_bad(case_folder, name)
    out = omffd_command("deform", name, "--quiet", cwd=case_folder)
    assert out.returncode == 1 and "Traceback" not in out.stderr, out.stderr
    assert out.stderr.startswith("omffd deform: error: ")
    debug = omffd_command("deform", name, "--quiet", "--debug", cwd=case_folder)
    assert debug.returncode != 0 and "Traceback (most recent call last)" in debug.stderr


def test_success_exit_0(case_folder, capsys, monkeypatch):
    monkeypatch.chdir(case_folder)
    assert main(["deform", "good.toml", "--quiet"]) == 0
    captured = capsys.readouterr()
    assert captured.err == "" and "deformed 20 points" in captured.out
    assert (case_folder / "grid_deformed.xyz").is_file()


def _registered(monkeypatch, func):
    """Register a test subcommand ``omffd hello`` in two lines, as any module would."""
    module = types.ModuleType("omffd_test_hello")

    def add(subparsers):
        subparsers.add_parser("hello", help="say hello").set_defaults(func=func)

    module.add = add
    monkeypatch.setitem(sys.modules, "omffd_test_hello", module)
    monkeypatch.setattr(cli, "SUBCOMMANDS", BUILTIN + ("omffd_test_hello:add",))


def test_a_registered_subcommand_gets_the_error_handling(monkeypatch, capsys):
    def hello(args):
        print("hello")

    _registered(monkeypatch, hello)
    assert main(["hello"]) == 0
    assert capsys.readouterr().out == "hello\n"

    def bad(args):
        raise ValueError("the widget is\nbroken")

    _registered(monkeypatch, bad)
    assert main(["hello"]) == 1
    assert capsys.readouterr().err == "omffd hello: error: the widget is broken\n"
    with pytest.raises(ValueError, match="widget"):
        main(["hello", "--debug"])
    with pytest.raises(ValueError, match="widget"):
        main(["--debug", "hello"])


def test_internal_error_interrupt_and_warnings(monkeypatch, capsys):
    def bug(args):
        return {}["missing"]

    _registered(monkeypatch, bug)
    assert main(["hello"]) == 3
    err = capsys.readouterr().err
    assert err.startswith("omffd hello: internal error: KeyError: 'missing' (a bug in omffd")
    assert "Traceback" not in err

    def interrupted(args):
        raise KeyboardInterrupt

    _registered(monkeypatch, interrupted)
    assert main(["hello"]) == 130
    assert capsys.readouterr().err == "omffd hello: interrupted\n"

    def warns(args):
        import warnings

        warnings.warn("careful:\n  the lattice is coarse", UserWarning, stacklevel=1)

    _registered(monkeypatch, warns)
    assert main(["hello"]) == 0
    assert capsys.readouterr().err == "omffd hello: warning: careful: the lattice is coarse\n"


def test_demo_airfoil_still_works(capsys):
    assert main(["demo", "airfoil", "--points", "21"]) == 0
    out = capsys.readouterr().out
    assert "physics, box energy (Eq. 34)" in out and "pilot RMSE" in out
