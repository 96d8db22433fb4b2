"""omffd.aero documents its public callables (numpydoc) and writes plain numbers in errors."""

import ast
import importlib
import inspect
import pkgutil
import textwrap

import numpy as np
import pytest

from omffd.aero.vlm_surface_map import VLMSurfaceMap
from omffd.aero.wing_geometry import WingGeometry
from omffd.aero.wing_parameterization import WingParameterization

CODES = {"PR01", "PR02", "RT01"}


def _returns_a_value(func):
    tree = ast.parse(textwrap.dedent(inspect.getsource(func)))
    return any(isinstance(n, (ast.Yield, ast.YieldFrom)) or (
        isinstance(n, ast.Return) and n.value is not None
        and not (isinstance(n.value, ast.Constant) and n.value.value is None))
        for n in ast.walk(tree))


def _public_callables(package):
    pkg = importlib.import_module(package)
    for info in pkgutil.iter_modules(pkg.__path__):
        name = f"{package}.{info.name}"
        module = importlib.import_module(name)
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


def test_aero_public_callables_document_parameters_and_returns():
    validate = pytest.importorskip("numpydoc.validate").validate
    pytest.importorskip("openaerostruct")
    faults, n = [], 0
    for path, func in _public_callables("omffd.aero"):
        n += 1
        errors = [(c, t) for c, t in validate(path)["errors"] if c in CODES]
        if not _returns_a_value(func):
            errors = [e for e in errors if e[0] != "RT01"]
        faults += [f"{path}: {c} {t}" for c, t in errors]
    assert n >= 15
    assert not faults, "\n".join(faults)


@pytest.fixture(scope="module")
def wing():
    return WingGeometry.dlr_f4(n_chord=11, n_span=9)


@pytest.mark.parametrize("call, match", [
    (lambda w: w.edge_points(np.array([0.5, 1.5])), r"got \[0.5, 1.5\]$"),
    (lambda w: w.edge_points([np.float64(-0.2)]), r"got \[-0.2\]$"),
    (lambda w: WingParameterization(w, np.array([0.5, 0.2])), r"got \[0.5, 0.2\]$"),
    (lambda w: WingParameterization.coarse(w).refine(np.array([0.1])), r"got \[0.1\]$"),
    (lambda w: VLMSurfaceMap(np.float64(11.0), 9, 5), r"n_chord must be an integer >= 3, "
                                                      r"got 11.0$"),
])
def test_error_messages_write_plain_numbers(wing, call, match):
    with pytest.raises(ValueError, match=match) as info:
        call(wing)
    assert "array(" not in str(info.value) and "np." not in str(info.value)
