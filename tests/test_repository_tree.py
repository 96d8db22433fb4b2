"""The root conftest keeps the suite out of the repository tree, and fails a session that writes.

Each case runs pytest in a subprocess on a small tree holding a copy of the root
``conftest.py`` (whose folder is then the "repository").
"""

import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]

DOCTEST = '''
def f():
    """Write a file by a relative name.

    >>> with open("written_by_a_doctest.txt", "w") as out:
    ...     _ = out.write("x")
    >>> import os; os.path.exists("written_by_a_doctest.txt")
    True
    """
'''

HYPOTHESIS = '''
from hypothesis import given, strategies as st

@given(st.integers())
def test_any_integer(n):
    assert n == n
'''

WRITER = '''
def test_writes_into_the_tree():
    open("left_behind.txt", "w").close()
'''


def run_pytest(tree, *files):
    (tree / "conftest.py").write_text((ROOT / "conftest.py").read_text())
    for name, text in files:
        (tree / name).write_text(text)
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-p", "no:benchmark",
         "--doctest-modules", str(tree)],
        cwd=tree, capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("name, text", [("module_with_doctest.py", DOCTEST),
                                        ("test_with_hypothesis.py", HYPOTHESIS)])
def test_doctests_and_hypothesis_leave_the_tree_as_it_was(tmp_path, name, text):
    out = run_pytest(tmp_path, (name, text))
    assert out.returncode == 0, out.stdout + out.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(["conftest.py", name])


def test_a_session_that_writes_into_the_tree_fails_naming_the_file(tmp_path):
    out = run_pytest(tmp_path, ("test_writer.py", WRITER))
    assert out.returncode == 1, out.stdout + out.stderr
    assert "1 passed" in out.stdout
    assert ("ERROR: the test session changed the repository tree (left_behind.txt)"
            in out.stdout)
