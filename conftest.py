"""Test-session set-up for the whole repository (tests/ and the doctests in omffd/)."""

import os

import pytest


@pytest.fixture(autouse=True, scope="session")
def _openmdao_outputs_in_tmp(tmp_path_factory):
    """Send OpenMDAO's per-problem ``<name>_out`` folders to pytest's temporary directory.

    OpenMDAO writes them into its work directory, the current one unless ``OPENMDAO_WORKDIR``
    says otherwise; subprocesses started by the tests inherit the setting.
    """
    old = os.environ.get("OPENMDAO_WORKDIR")
    os.environ["OPENMDAO_WORKDIR"] = str(tmp_path_factory.mktemp("openmdao"))
    yield
    if old is None:
        os.environ.pop("OPENMDAO_WORKDIR", None)
    else:
        os.environ["OPENMDAO_WORKDIR"] = old
