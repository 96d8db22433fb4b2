"""Test-session set-up for the whole repository (tests/ and the doctests in omffd/).

Nothing the suite runs may write into the repository: OpenMDAO's ``<name>_out`` folders and
every doctest go to pytest's temporary directory, Hypothesis's storage to a temporary folder
removed at the end (and its example database is off), and the session
fails if the repository tree (every file's size and modification time, caches aside) differs
at its end from its start, naming what changed.
"""

import os
import pathlib
import shutil
import tempfile

import pytest
from hypothesis import configuration as hypothesis_configuration
from hypothesis import settings

ROOT = pathlib.Path(__file__).resolve().parent

#: Folders the tree check skips: byte code and the caches of pytest, ruff and git.
_NOT_CHECKED = {"__pycache__", ".pytest_cache", ".ruff_cache", ".git"}

_TREE = pytest.StashKey[dict]()
_HYPOTHESIS_HOME = pytest.StashKey[str]()
_CHANGED = pytest.StashKey[str]()

# No example database: a failing example is shown by the failure itself, and the database
# would live in ./.hypothesis (Hypothesis's other storage: see pytest_configure).
settings.register_profile("omffd", database=None)
settings.load_profile("omffd")


def repository_tree(root=ROOT):
    """Return ``{relative path: (size, mtime_ns) or None for a folder}`` under ``root``.

    Parameters
    ----------
    root : pathlib.Path
        The folder to list (the repository by default); :data:`_NOT_CHECKED` folders are
        skipped.

    Returns
    -------
    dict
    """
    tree = {}
    for folder, subfolders, files in os.walk(root):
        subfolders[:] = sorted(d for d in subfolders if d not in _NOT_CHECKED)
        rel = pathlib.Path(folder).relative_to(root)
        for name in subfolders:
            tree[(rel / name).as_posix()] = None
        for name in files:
            st = os.lstat(os.path.join(folder, name))
            tree[(rel / name).as_posix()] = (st.st_size, st.st_mtime_ns)
    return tree


def pytest_sessionfinish(session, exitstatus):
    """Fail the session if a test created, changed or removed a file of the repository."""
    before = session.config.stash.get(_TREE, None)
    if before is None:
        return
    after = repository_tree()
    changed = sorted(p for p in before.keys() | after.keys() if before.get(p) != after.get(p))
    if not changed:
        return
    shown = ", ".join(changed[:10]) + (f" and {len(changed) - 10} more" if len(changed) > 10
                                       else "")
    session.config.stash[_CHANGED] = (f"the test session changed the repository tree ({shown}):"
                                      " tests write under tmp_path only (if you edited these "
                                      "files during the run, run again)")
    session.exitstatus = pytest.ExitCode.TESTS_FAILED


@pytest.hookimpl(tryfirst=True)
def pytest_configure(config):
    """Record the repository tree; keep Hypothesis's storage out of it.

    The tree is recorded before any other plugin is configured (pytest-benchmark, for
    one, makes ``./.benchmarks`` then: ``-p no:benchmark`` in the pytest options).
    Hypothesis keeps a cache of the tested modules' constants.

    Hypothesis writes it into ``./.hypothesis`` while collecting, before any fixture runs,
    unless ``HYPOTHESIS_STORAGE_DIRECTORY`` names another folder: a temporary one, removed
    at the end of the session. Subprocesses started by the tests inherit the setting.
    """
    config.stash[_TREE] = repository_tree()
    if "HYPOTHESIS_STORAGE_DIRECTORY" in os.environ:
        return
    folder = tempfile.mkdtemp(prefix="omffd-hypothesis-")
    config.stash[_HYPOTHESIS_HOME] = folder
    os.environ["HYPOTHESIS_STORAGE_DIRECTORY"] = folder
    hypothesis_configuration.set_hypothesis_home_dir(folder)


def pytest_unconfigure(config):
    """Remove the temporary Hypothesis storage of :func:`pytest_configure`."""
    folder = config.stash.get(_HYPOTHESIS_HOME, None)
    if folder is not None:
        os.environ.pop("HYPOTHESIS_STORAGE_DIRECTORY", None)
        hypothesis_configuration.set_hypothesis_home_dir(None)
        shutil.rmtree(folder, ignore_errors=True)


def pytest_terminal_summary(terminalreporter):
    """Show what :func:`pytest_sessionfinish` found changed in the repository tree."""
    message = terminalreporter.config.stash.get(_CHANGED, None)
    if message is not None:
        terminalreporter.write_sep("=", "repository tree changed", red=True)
        terminalreporter.write_line(f"ERROR: {message}", red=True)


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


@pytest.fixture(autouse=True)
def _doctests_in_tmp_path(request):
    """Run every doctest in its own ``tmp_path``, so relative file names in examples stay there.

    The examples in the docstrings write files by plain relative names (``"grid.xyz"``), as a
    user would in a working folder.
    """
    if isinstance(request.node, pytest.DoctestItem):
        request.getfixturevalue("monkeypatch").chdir(request.getfixturevalue("tmp_path"))
