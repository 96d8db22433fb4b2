"""Every Python code block of docs/opt.rst runs as written, each on its own."""

import re
import textwrap
from pathlib import Path

import pytest

DOC = Path(__file__).resolve().parents[2] / "docs" / "opt.rst"


def _blocks():
    text = DOC.read_text()
    pattern = re.compile(r"^\.\. code-block:: python\n\n((?:(?: {4}.*)?\n)+)", re.MULTILINE)
    return [textwrap.dedent(m.group(1)) for m in pattern.finditer(text)]


def test_the_page_has_code_blocks():
    assert len(_blocks()) >= 6


@pytest.mark.parametrize("index", range(len(_blocks())))
def test_code_block_of_opt_page_runs(index, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code = _blocks()[index]
    exec(compile(code, f"{DOC.name}[block {index}]", "exec"), {"__name__": "__docs__"})
