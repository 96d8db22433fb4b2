"""Every key of the omffd deform case file: wrong type, wrong shape, out of range, cross rules.

Each case is validated by ``DeformCase.from_toml`` alone (no mesh is read, nothing computed)
and must fail with one line naming the file, the table (and entry) and the key.
"""

import copy
import json
import math

import numpy as np
import pytest

from omffd.cases.deform_case import DeformCase
from omffd.cases.deform_schema import SCHEMA
from omffd.cli import main
from omffd.io import write_plot3d

SQUARE = [[0.2, -0.1], [0.6, -0.1], [0.6, 0.1], [0.2, 0.1]]
CENTRES = [[x, y] for x in (-0.5, 0.0, 0.5, 1.0, 1.5) for y in (-0.5, 0.0, 0.5)]


def base_case():
    return {
        "mesh": {"input": "grid.xyz"},
        "lattice": {"lower": [-0.5, -0.5], "upper": [1.5, 0.5], "shape": [10, 10]},
        "manipulation": {},
        "pilots": [{"point": [0.0, 0.0], "displacement": [0.0, 0.05]},
                   {"point": [1.0, 0.0], "displacement": [0.0, 0.0]},
                   {"point": [0.5, 0.05], "displacement": [0.0, 0.01]}],
    }


def toml_value(v):
    """A small TOML writer for the test (independent of omffd's own rendering)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, float) and not math.isfinite(v):
        return "nan" if v != v else ("inf" if v > 0 else "-inf")
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(v)


def dump(case):
    lines = []
    for table, body in case.items():
        if isinstance(body, list):
            for entry in body:
                lines.append(f"[[{table}]]")
                lines += [f"{k} = {toml_value(v)}" for k, v in entry.items()]
        else:
            lines.append(f"[{table}]")
            lines += [f"{k} = {toml_value(v)}" for k, v in body.items()]
    return "\n".join(lines) + "\n"


@pytest.fixture
def folder(tmp_path, monkeypatch):
    """A case folder with a small grid; the tests run in it (messages say "case.toml")."""
    g = np.stack(np.meshgrid(np.linspace(0, 1, 5), np.linspace(-0.2, 0.2, 4), indexing="ij"),
                 -1)
    write_plot3d(tmp_path / "grid.xyz", [g])
    write_plot3d(tmp_path / "net.xyz", [np.stack(np.meshgrid(
        np.linspace(-0.5, 1.5, 6), np.linspace(-0.5, 0.5, 5), indexing="ij"), -1)])
    monkeypatch.chdir(tmp_path)
    return tmp_path


def validate(case):
    with open("case.toml", "w") as f:
        f.write(dump(case))
    return DeformCase.from_toml("case.toml")


def with_value(table, key, value):
    case = base_case()
    if table == "rbf":
        del case["lattice"]
        case["rbf"] = {"centres": CENTRES}
    if table == "constraints":
        case["constraints"] = [{"type": "area", "curve": SQUARE}]
    if table in ("pilots", "constraints"):
        case[table][-1][key] = value
    else:
        case[table][key] = value
    return case


def where(table, key):
    if table == "pilots":
        return f"[pilots][2] {key}"
    if table == "constraints":
        return f"[constraints][0] {key}"
    return f"[{table}] {key}"


# (table, key, bad value, what the message must say after "case.toml: [table] key: ")
BAD = [
    ("mesh", "input", 5, "expected a file name (string), got 5"),
    ("mesh", "input", "", 'expected a file name (string), got ""'),
    ("mesh", "output", [1], "expected a file name (string), got [1]"),
    ("lattice", "file", True, "expected a file name (string), got true"),
    ("lattice", "block", "0", 'expected an integer >= 0, got "0"'),
    ("lattice", "block", -1, "expected an integer >= 0, got -1"),
    ("lattice", "block", 1.5, "expected an integer >= 0, got 1.5"),
    ("lattice", "lower", "a", 'expected 2 or 3 numbers, got "a"'),
    ("lattice", "lower", [0.0], "expected 2 or 3 numbers, got [0.0]"),
    ("lattice", "lower", [0, 0, 0, 0], "expected 2 or 3 numbers, got [0, 0, 0, 0]"),
    ("lattice", "lower", [0.0, math.nan], "expected 2 or 3 numbers, got [0.0, nan]; entry 1 "
                                          "is nan, not finite"),
    ("lattice", "upper", "b", 'expected 2 numbers, got "b"'),
    ("lattice", "upper", [1.0, 1.0, 1.0], "expected 2 numbers, got [1.0, 1.0, 1.0]"),
    ("lattice", "upper", [1.5, True], "expected 2 numbers, got [1.5, true]; entry 1 is true"),
    ("lattice", "upper", [1.5, -0.5], "expected each entry > lower's, got [1.5, -0.5]"),
    ("lattice", "shape", "8x6", 'expected 2 integers >= 2, got "8x6"'),
    ("lattice", "shape", [8], "expected 2 integers >= 2, got [8]"),
    ("lattice", "shape", [8, 1], "expected 2 integers >= 2, got [8, 1]; entry 1 is 1"),
    ("lattice", "shape", [8.0, 6], "expected 2 integers >= 2, got [8.0, 6]"),
    ("lattice", "basis", "nurbs", 'expected one of "bspline", "bernstein", got "nurbs"'),
    ("lattice", "basis", 3, 'expected one of "bspline", "bernstein", got 3'),
    ("lattice", "degree", "3", 'expected an integer >= 1 or 2 integers >= 1, got "3"'),
    ("lattice", "degree", 0, "expected an integer >= 1 or 2 integers >= 1, got 0"),
    ("lattice", "degree", [3], "expected an integer >= 1 or 2 integers >= 1, got [3]"),
    ("lattice", "degree", 12, "expected at most points - 1 = 9 in direction 0"),
    ("lattice", "damping", "wide", 'expected a number in (0, 0.5] or 2 numbers in (0, 0.5], '
                                   'got "wide"'),
    ("lattice", "damping", 0.0, "expected a number in (0, 0.5] or 2 numbers"),
    ("lattice", "damping", 0.6, "expected a number in (0, 0.5] or 2 numbers"),
    ("lattice", "damping", [0.1], "got [0.1]"),
    ("lattice", "damping_directions", "all", 'expected a list of integers >= 0, got "all"'),
    ("lattice", "damping_directions", [-1], "expected a list of integers >= 0, got [-1]"),
    ("lattice", "damping_directions", [0, 0], "got [0, 0]; an index is repeated"),
    ("lattice", "damping_sides", "top", 'expected one of "both", "lower", "upper" or 2 '
                                        'strings, each one of'),
    ("lattice", "damping_sides", ["both"], 'got ["both"]'),
    ("rbf", "centres", "x", 'expected a list of at least 2 points [2 or 3 numbers], got "x"'),
    ("rbf", "centres", [[0.0, 0.0]], "got [[0.0, 0.0]]"),
    ("rbf", "centres", [[0.0, 0.0], [1.0]], "got [[0.0, 0.0], [1.0]]; point 1 is [1.0]"),
    ("rbf", "centres_file", 5, "expected a file name (string), got 5"),
    ("rbf", "support", "local", 'expected one of "centre", "global", got "local"'),
    ("rbf", "radius", 0.0, "expected a number > 0, got 0.0"),
    ("rbf", "radius", "1", 'expected a number > 0, got "1"'),
    ("rbf", "polynomial", 1, "expected true or false, got 1"),
    ("rbf", "polynomial", "yes", 'expected true or false, got "yes"'),
    ("rbf", "value", 1.0, "expected a number in (0, 1), got 1.0"),
    ("rbf", "value", 0, "expected a number in (0, 1), got 0"),
    ("manipulation", "method", "nonlinear", 'expected one of "physics", "linear", '
                                            '"corotational", got "nonlinear"'),
    ("manipulation", "energy", "boxx", 'expected one of "box", "mesh", got "boxx"'),
    ("manipulation", "stiffness_exponent", "1", 'expected a number >= 0, got "1"'),
    ("manipulation", "stiffness_exponent", -1, "expected a number >= 0, got -1"),
    ("manipulation", "poisson", "0.3", 'expected a number in (-1, 0.5), got "0.3"'),
    ("manipulation", "poisson", 7, "expected a number in (-1, 0.5), got 7"),
    ("manipulation", "poisson", 0.5, "expected a number in (-1, 0.5), got 0.5"),
    ("manipulation", "regularization", "small", 'expected a number >= 0, got "small"'),
    ("manipulation", "regularization", -1e-8, "expected a number >= 0, got -1e-08"),
    ("manipulation", "freeze", True, 'expected "all" or a list of faces from "i-", "i+", '
                                     '"j-", "j+", got true'),
    ("manipulation", "freeze", ["i-", "k+"], 'got ["i-", "k+"]'),
    ("manipulation", "freeze", "none", 'got "none"'),
    ("manipulation", "freeze", ["i-", "i-"], "a face is repeated"),
    ("manipulation", "fixed", 3, "expected a list of integers >= 0, got 3"),
    ("manipulation", "fixed", [1.5], "expected a list of integers >= 0, got [1.5]"),
    ("manipulation", "fixed", [0, 100], "expected indices in 0..99 (the space has 100 "),
    ("manipulation", "symmetry", ["q", 0.0], 'expected [axis, value] with axis one of "x", '
                                             '"y" (or 0, 1), or a list of such planes, got '
                                             '["q", 0.0]'),
    ("manipulation", "symmetry", ["z", 0.0], 'axis one of "x", "y" (or 0, 1)'),
    ("manipulation", "symmetry", ["y"], 'got ["y"]'),
    ("manipulation", "symmetry", ["y", "0"], 'got ["y", "0"]'),
    ("manipulation", "max_iterations", 0, "expected an integer >= 1, got 0"),
    ("manipulation", "max_iterations", "5", 'expected an integer >= 1, got "5"'),
    ("manipulation", "tolerance", 0.0, "expected a number in (0, 0.01], got 0.0"),
    ("manipulation", "tolerance", "1e-9", 'got "1e-9"'),
    ("pilots", "point", 1.0, "expected 2 numbers, got 1.0"),
    ("pilots", "point", [0.0, 0.0, 0.0], "expected 2 numbers, got [0.0, 0.0, 0.0]"),
    ("pilots", "displacement", "up", 'expected 2 numbers, got "up"'),
    ("pilots", "displacement", [0.0, 0.0, 1.0], "expected 2 numbers, got [0.0, 0.0, 1.0]"),
    ("pilots", "displacement", [0.0, math.inf], "entry 1 is inf, not finite"),
    ("pilots", "mask", [True], "expected 2 booleans (true or false), got [true]"),
    ("pilots", "mask", [1, 0], "expected 2 booleans (true or false), got [1, 0]"),
    ("pilots", "mask", [False, False], "expected at least one true"),
    ("constraints", "type", "angle", 'expected one of "area", "thickness", "volume", got '
                                     '"angle"'),
    ("constraints", "curve", [[0.0, 0.0], [1.0, 0.0]], "expected a list of at least 3 "
                                                       "points [2 numbers]"),
    ("constraints", "curve", "c", 'got "c"'),
    ("constraints", "a", 1, "expected 2 numbers, got 1"),
    ("constraints", "b", [0.0], "expected 2 numbers, got [0.0]"),
    ("constraints", "surface", 5, "expected a file name (string), got 5"),
    ("constraints", "target", 0.0, "expected a number > 0, got 0.0"),
    ("constraints", "target", "1", 'expected a number > 0, got "1"'),
]


@pytest.mark.parametrize("table, key, value, message", BAD,
                         ids=[f"{t}.{k}={toml_value(v)}" for t, k, v, _ in BAD])
def test_bad_value_names_file_table_key(folder, table, key, value, message):
    with pytest.raises(ValueError) as info:
        validate(with_value(table, key, value))
    text = str(info.value)
    assert "\n" not in text
    prefix = f"case.toml: {where(table, key)}: "
    assert text.startswith(prefix) and message in text, text


def test_every_key_has_bad_value_cases():
    covered = {(t, k) for t, k, _, _ in BAD}
    declared = {(t, k) for t in SCHEMA.tables for k in SCHEMA.keys(t)}
    assert declared <= covered, sorted(declared - covered)


def test_the_issue_example_verbatim(folder):
    with pytest.raises(ValueError) as info:
        validate(with_value("pilots", "displacement", "up"))
    assert str(info.value) == 'case.toml: [pilots][2] displacement: expected 2 numbers, got "up"'


def test_cli_reports_it_in_one_line_with_exit_1(folder, capsys):
    with open("case.toml", "w") as f:
        f.write(dump(with_value("lattice", "shape", "8x6")))
    assert main(["deform", "case.toml"]) == 1
    captured = capsys.readouterr()
    assert captured.err == ('omffd deform: error: case.toml: [lattice] shape: expected 2 '
                            'integers >= 2, got "8x6"\n')
    assert not (folder / "grid_deformed.xyz").exists()


RULES = [
    (lambda c: c.pop("lattice"), r"^case\.toml: no deformation space: give a \[lattice\] table"),
    (lambda c: c.update(rbf={"centres": CENTRES}),
     r"^case\.toml: \[lattice\] and \[rbf\]: give one deformation space, not both"),
    (lambda c: c["lattice"].update(file="net.xyz"),
     r"\[lattice\] lower: a lattice is a file or a box \(lower, upper, shape\), not both"),
    (lambda c: c["lattice"].pop("shape"), r"\[lattice\] shape: required for a box lattice"),
    (lambda c: c["lattice"].update(block=1), r"\[lattice\] block: only with file"),
    (lambda c: c.update(lattice={"file": "net.xyz", "block": 1}),
     r"\[lattice\] block: expected an integer in 0\.\.0 \(net\.xyz has 1 blocks\), got 1"),
    (lambda c: c.update(lattice={"file": "nonet.xyz"}),
     r"\[lattice\] file: file not found: .*nonet\.xyz"),
    (lambda c: c.update(lattice={"file": "grid.xyz", "degree": 5}),
     r"\[lattice\] degree: expected at most points - 1 = 4 in direction 0 \(5 control"),
    (lambda c: c["lattice"].update(basis="bernstein", degree=3),
     r"\[lattice\] degree: a Bernstein lattice has degree = points - 1: direction 0 has 10 "),
    (lambda c: c["lattice"].update(damping_sides="upper"),
     r"\[lattice\] damping_sides: only with damping"),
    (lambda c: c["lattice"].update(damping=0.2, damping_directions=[2]),
     r"\[lattice\] damping_directions: expected directions in 0\.\.1, got \[2\]"),
    (lambda c: c.update(rbf={"centres": CENTRES, "centres_file": "c.txt"}, lattice=None)
     or c.pop("lattice"), r"\[rbf\]: give centres or centres_file, not both"),
    (lambda c: c.update(rbf={"centres": CENTRES, "radius": 1.0, "support": "global"})
     or c.pop("lattice"), r"\[rbf\] radius: a radius replaces the support rule \(which "
                          r"support sets\): give support or radius, not both"),
    (lambda c: c.update(rbf={"centres": CENTRES, "radius": 1.0, "value": 0.3})  # was ignored
     or c.pop("lattice"), r"\[rbf\] radius: a radius replaces the support rule \(which "
                          r"value sets\): give value or radius, not both"),
    (lambda c: c.update(rbf={"centres": CENTRES}, manipulation={"energy": "box"})
     or c.pop("lattice"), r'\[manipulation\] energy: "box" integrates over a lattice'),
    (lambda c: c.update(rbf={"centres": CENTRES}, manipulation={"freeze": "all"})
     or c.pop("lattice"), r"\[manipulation\] freeze: lattice faces only"),
    (lambda c: c.update(rbf={"centres": CENTRES}, manipulation={"method": "corotational"})
     or c.pop("lattice"), r'\[manipulation\] method: "corotational" needs a \[lattice\]'),
    (lambda c: c.update(manipulation={"method": "linear", "poisson": 0.3}),
     r'\[manipulation\] poisson: the energy is not used with method = "linear"'),
    (lambda c: c.update(manipulation={"stiffness_exponent": 2}),
     r'\[manipulation\] stiffness_exponent: only with energy = "mesh"'),
    (lambda c: c.update(manipulation={"max_iterations": 5}),
     r'\[manipulation\] max_iterations: only with method = "corotational"'),
    (lambda c: c.update(manipulation={"method": "corotational", "regularization": 1e-8}),
     r"\[manipulation\] regularization: not used with method"),
    (lambda c: c.update(manipulation={"method": "corotational"},
                        constraints=[{"type": "area", "curve": SQUARE}]),
     r'\[manipulation\] method: "corotational" takes no \[\[constraints\]\]'),
    (lambda c: c.update(constraints=[{"type": "volume", "surface": "s.vtu"}]),
     r'\[constraints\]\[0\] type: "volume" is a 3-D constraint'),
    (lambda c: c.update(constraints=[{"type": "thickness", "a": [0.3, 0.0]}]),
     r'\[constraints\]\[0\] b: required with type = "thickness"'),
    (lambda c: c.update(constraints=[{"type": "area", "curve": SQUARE, "a": [0.0, 0.0]}]),
     r'\[constraints\]\[0\] a: only with type = "thickness"'),
    (lambda c: c.update(constraints=[{"type": "thickness", "a": [0.3, 0.0], "b": [0.3, 0.0]}]),
     r"\[constraints\]\[0\] b: expected a point other than a"),
    (lambda c: c.pop("pilots"), r"^case\.toml: \[\[pilots\]\]: required, give at least one"),
    (lambda c: c.pop("mesh"), r"^case\.toml: \[mesh\]: required table missing"),
    (lambda c: c["mesh"].pop("input"), r"\[mesh\] input: required key missing"),
    (lambda c: c["pilots"][1].pop("displacement"),
     r"\[pilots\]\[1\] displacement: required key missing \(2 numbers\)"),
    (lambda c: c["mesh"].update(input="missing.vtu"),
     r"\[mesh\] input: file not found: .*missing\.vtu"),
]


@pytest.mark.parametrize("edit, message", RULES, ids=[m[:50] for _, m in RULES])
def test_cross_key_rules(folder, edit, message):
    case = base_case()
    edit(case)
    with pytest.raises(ValueError, match=message):
        validate(case)


@pytest.mark.parametrize("text, message", [
    ("[mesh\ninput = 1", r"^case\.toml: not valid TOML: "),
    ("mesh = 3\n", r"^case\.toml: mesh: expected the table \[mesh\], got 3"),
    ('[pilots]\npoint = [0.0, 0.0]\n', r"^case\.toml: \[\[pilots\]\]: write one \[\[pilots\]\] "
                                       r"table per entry, not \[pilots\]"),
    ("[lattic]\n", r"^case\.toml: \[lattic\]: unknown table \(did you mean lattice\?\)"),
])
def test_file_level_errors(folder, text, message):
    with open("case.toml", "w") as f:
        f.write(text)
    with pytest.raises(ValueError, match=message):
        DeformCase.from_toml("case.toml")


def test_not_utf8_and_directory(folder):
    (folder / "bin.toml").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(ValueError, match=r"bin\.toml: not a UTF-8 text file"):
        DeformCase.from_toml("bin.toml")
    (folder / "dir.toml").mkdir()
    with pytest.raises(ValueError, match=r"dir\.toml: case file is a directory"):
        DeformCase.from_toml("dir.toml")


def test_a_full_valid_case_is_normalized(folder):
    case = copy.deepcopy(base_case())
    case["lattice"].update(degree=[3, 2], damping=[0.1, 0.2], damping_directions=[1],
                           damping_sides=["both", "upper"])
    case["manipulation"].update(poisson=0.3, regularization=1e-10, freeze=["i-", "i+"],
                                fixed=[44], symmetry=[1, 0.0])
    case["pilots"][0]["mask"] = [False, True]
    case["constraints"] = [{"type": "area", "curve": SQUARE, "target": 0.08},
                           {"type": "thickness", "a": [0.3, 0.06], "b": [0.3, -0.06]}]
    c = validate(case)
    assert c.dim == 2
    lat, man = c.values["lattice"], c.values["manipulation"]
    assert lat["degree"] == (3, 2) and lat["damping"] == (0.1, 0.2)
    assert man["symmetry"] == (("y", 0.0),) and man["freeze"] == ("i-", "i+")
    assert man["method"] == "physics" and man["energy"] is None      # derived default: box
    assert c.values["pilots"][0]["mask"] == (False, True)
    assert c.values["pilots"][1]["mask"] is None
    assert c.values["constraints"][0]["target"] == 0.08
    assert c.values["rbf"]["centres"] is None and c.values["rbf"]["polynomial"] is True
