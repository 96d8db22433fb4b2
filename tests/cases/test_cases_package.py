"""The package rule for omffd.cases: every public name importable from the subpackage, lazily."""

import importlib
import subprocess
import sys

import pytest

import omffd.cases


@pytest.mark.parametrize("name", omffd.cases.__all__)
def test_every_public_name_is_importable_from_the_subpackage(name):
    module = importlib.import_module(omffd.cases._LAZY[name])
    assert getattr(omffd.cases, name) is getattr(module, name)


def test_the_listing_matches_the_modules():
    for module, names in omffd.cases._MODULES.items():
        assert sorted(importlib.import_module(module).__all__) == sorted(names), module


def test_no_public_name_is_a_submodule_name():
    assert not set(omffd.cases.__all__) & {m.rsplit(".", 1)[1] for m in omffd.cases._MODULES}


def test_import_is_lazy():
    code = "import sys, omffd.cases; print(any(m.startswith('omffd.cases.') for m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=60, check=True)
    assert out.stdout.strip() == "False"
