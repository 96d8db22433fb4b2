import os
import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
# ``python examples/x.py`` puts examples/ first on sys.path, not the repository: without this
# the scripts would import an installed omffd instead of the one under test
ENV = dict(os.environ, PYTHONPATH=os.pathsep.join(
    [str(ROOT)] + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))


EXAMPLES = {
    "section3_airfoil.py": [],
    "fig08_10_rbf.py": ["--quick"],
    "fig11_sensitivity.py": ["--quick"],
    "fig13_symmetry.py": [],
    "fig14_ctype_lattice.py": [],
    "fig15_16_area_enrichment.py": [],
    "fig17_rae2822.py": [],
    "table1_table2_mesh_quality.py": ["--quick"],
    "wing_two_mach.py": ["--quick"],
}

#: Optional packages (extras) an example needs: skipped when they are missing.
NEEDS = {"wing_two_mach.py": ["openaerostruct"]}

#: Examples run by the tests of their subpackage instead (once is enough: each takes seconds),
#: with the extras they need skipped when missing.
TESTED_ELSEWHERE = {"mdo_oas_wing.py": ROOT / "tests" / "mphys" / "test_mphys_example.py"}


@pytest.mark.parametrize("script", sorted(EXAMPLES))
def test_example_runs_and_writes_its_figure(script, tmp_path):
    for module in NEEDS.get(script, []):
        pytest.importorskip(module)
    out = subprocess.run([sys.executable, str(ROOT / "examples" / script), "--out",
                          str(tmp_path), *EXAMPLES[script]], capture_output=True, text=True,
                         timeout=120, cwd=ROOT, env=ENV)
    assert out.returncode == 0, out.stderr
    assert list(tmp_path.glob("*.png"))
    assert "wrote" in out.stdout


def test_the_examples_import_the_omffd_under_test():
    out = subprocess.run([sys.executable, "-c", "import omffd; print(omffd.__file__)"],
                         capture_output=True, text=True, timeout=60, cwd=ROOT / "examples",
                         env=ENV)
    assert pathlib.Path(out.stdout.strip()).resolve() == ROOT / "omffd" / "__init__.py"


def test_every_example_is_tested():
    assert sorted(p.name for p in (ROOT / "examples").glob("*.py")) == sorted(
        [*EXAMPLES, *TESTED_ELSEWHERE])
    for script, test in TESTED_ELSEWHERE.items():
        assert script in test.read_text(), (script, test)


def test_demo_airfoil_command_prints_every_method():
    out = subprocess.run([sys.executable, "-m", "omffd.cli", "demo", "airfoil"],
                         capture_output=True, text=True, timeout=120, cwd=ROOT, env=ENV)
    assert out.returncode == 0, out.stderr
    for name in ("direct linear", "box energy (Eq. 34)", "airfoil-surface energy (Eq. 33)",
                 "frozen border", "damping"):
        assert name in out.stdout
