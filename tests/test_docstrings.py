"""Public functions and methods document their parameters and what they return (numpydoc).

Checked with numpydoc's validator (``PR01`` undocumented parameter, ``PR02`` unknown
parameter, ``RT01`` no Returns section, counted only for functions that return a value) over
the subpackages listed here.
"""

import ast
import importlib
import importlib.util
import inspect
import pkgutil
import textwrap

import pytest

validate = pytest.importorskip("numpydoc.validate").validate

_NO_OAS = importlib.util.find_spec("openaerostruct") is None
PACKAGES = ["omffd.cases", "omffd.geometry", "omffd.mphys", "omffd.io", "omffd.basis",
            "omffd.mesh", "omffd.lattice", "omffd.manipulation", "omffd.rbf", "omffd.om",
            "omffd.parallel", "omffd.embedding", "omffd.space", "omffd.opt",
            pytest.param("omffd.aero", marks=pytest.mark.skipif(
                _NO_OAS, reason="omffd.aero's model modules need OpenAeroStruct"))]
CODES = {"PR01", "PR02", "RT01"}


def _returns_a_value(func):
    tree = ast.parse(textwrap.dedent(inspect.getsource(func)))
    for node in ast.walk(tree):
        if isinstance(node, (ast.Yield, ast.YieldFrom)):
            return True
        if isinstance(node, ast.Return) and node.value is not None and not (
                isinstance(node.value, ast.Constant) and node.value.value is None):
            return True
    return False


def _modules(package):
    """The module ``package`` names, or every module of the package and its subpackages."""
    pkg = importlib.import_module(package)
    if not hasattr(pkg, "__path__"):
        yield package, pkg
        return
    for info in pkgutil.walk_packages(pkg.__path__, prefix=f"{package}."):
        yield info.name, importlib.import_module(info.name)


def _public_callables(package):
    for name, module in _modules(package):
        for public in getattr(module, "__all__", ()):
            obj = getattr(module, public)
            if getattr(obj, "__module__", None) != name:
                continue
            if inspect.isfunction(obj):
                yield f"{name}.{public}", obj
            elif inspect.isclass(obj):
                for attr, value in vars(obj).items():
                    if attr.startswith("_") or isinstance(value, property):
                        continue
                    func = value.__func__ if isinstance(value, (classmethod, staticmethod)) \
                        else value
                    if inspect.isfunction(func):
                        yield f"{name}.{public}.{attr}", func


@pytest.mark.parametrize("package", PACKAGES)
def test_public_callables_document_parameters_and_returns(package):
    faults = []
    for path, func in _public_callables(package):
        errors = [(code, text) for code, text in validate(path)["errors"] if code in CODES]
        if not _returns_a_value(func):
            errors = [e for e in errors if e[0] != "RT01"]
        faults += [f"{path}: {code} {text}" for code, text in errors]
    assert not faults, "\n".join(faults)
