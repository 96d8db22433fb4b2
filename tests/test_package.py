"""The package rule: every subpackage re-exports its public names, lazily, without clashes."""

import importlib
import inspect
import pathlib
import pkgutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]
#: every package of omffd, found on disk (a new subpackage is checked without being listed)
PACKAGES = ["omffd"] + sorted(
    "omffd." + ".".join(p.relative_to(ROOT / "omffd").parent.parts)
    for p in (ROOT / "omffd").rglob("__init__.py") if p.parent != ROOT / "omffd")


def run(code):
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    return out.stdout


@pytest.mark.parametrize("name", PACKAGES)
def test_every_public_name_resolves_to_the_object_of_its_module(name):
    pkg = importlib.import_module(name)
    assert isinstance(pkg.__all__, list)
    assert set(pkg.__all__) - {"__version__"} <= set(dir(pkg))
    for public in pkg.__all__:
        if public == "__version__":
            continue
        obj = getattr(pkg, public)
        home = obj.__module__ if inspect.isclass(obj) or inspect.isfunction(obj) else None
        if home is not None:  # classes and functions: the object of the defining module
            assert getattr(importlib.import_module(home), public) is obj


@pytest.mark.parametrize("name", PACKAGES)
def test_no_public_name_is_also_a_submodule_name(name):
    pkg = importlib.import_module(name)
    submodules = {m.name for m in pkgutil.iter_modules(pkg.__path__)}
    assert not set(pkg.__all__) & submodules


def test_subpackages_and_their_names_are_attributes_after_import_omffd():
    out = run("import omffd\n"
              "print(omffd.manipulation.constraints.VolumeConstraint.__name__,\n"
              "      omffd.lattice.Lattice.__name__, omffd.mesh.naca4.__name__,\n"
              "      omffd.manipulation.DirectManipulation.__name__, omffd.rbf.RBFSpace.__name__,\n"
              "      omffd.basis.BSplineBasis.__name__)")
    assert out.split() == ["VolumeConstraint", "Lattice", "naca4", "DirectManipulation",
                           "RBFSpace", "BSplineBasis"]


def test_every_top_level_subpackage_and_module_is_an_attribute_of_omffd():
    import omffd

    on_disk = {m.name for m in pkgutil.iter_modules(omffd.__path__) if not m.name.startswith("_")}
    assert on_disk <= set(dir(omffd))
    for name in on_disk:
        assert getattr(omffd, name).__name__ == f"omffd.{name}"


def test_from_imports_of_every_subpackage():
    run("from omffd.lattice import Lattice, Damping, Embedding\n"
        "from omffd.manipulation import DirectManipulation, CorotationalManipulation\n"
        "from omffd.manipulation import make_manipulation, EnergyDomain\n"
        "from omffd.mesh import naca4, airfoil_omesh, icosphere\n"
        "from omffd.rbf import RBFSpace, RBFEmbedding\n"
        "from omffd.om import FFDGroup, PilotToLatticeComp\n"
        "from omffd.space import Space, SpaceEmbedding")


def test_import_omffd_imports_neither_openmdao_nor_the_engine():
    out = run("import sys, omffd\n"
              "print(sorted(m for m in ('openmdao', 'omffd.lattice', 'omffd.manipulation', "
              "'omffd.om') if m in sys.modules))")
    assert out.strip() == "[]"


def test_every_name_a_mesh_module_exports_is_an_attribute_of_omffd_mesh():
    import omffd.mesh

    for info in pkgutil.iter_modules(omffd.mesh.__path__):
        module = importlib.import_module(f"omffd.mesh.{info.name}")
        for public in getattr(module, "__all__", ()):
            assert getattr(omffd.mesh, public) is getattr(module, public)


def test_an_unknown_name_is_an_attribute_error():
    import omffd

    with pytest.raises(AttributeError, match="has no attribute 'nonsense'"):
        omffd.lattice.nonsense  # noqa: B018
