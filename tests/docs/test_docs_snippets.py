"""Every Python code block of README.md and docs/*.rst runs.

The convention for writers of the README and the docs:

- **What runs.** In README.md, fenced blocks tagged ``python`` (or ``py``, ``python3``); in
  docs/*.rst, ``.. code-block:: python`` (``code`` and ``sourcecode`` too) and ``::`` literal
  blocks that Sphinx highlights as Python: under the default highlighting (or after
  ``.. highlight:: python``), a literal block that parses as Python. Sphinx shows a literal
  block that does not parse (shell commands, program output) as plain text, and it is not
  run. Other languages (bash, console, toml, text) and ``literalinclude`` are not run.
- **How.** The blocks of one file run in order in one shared namespace, in a fresh temporary
  directory, with ``MPLBACKEND=Agg``; a traceback names the file and line of the block.
- **Opting out.** A block whose first line is ``# not run: <reason>`` is skipped, with the
  reason shown by pytest; an empty reason fails. Use it for code that needs what a test
  cannot have (a cluster, a user's model, hours of computing), and say so in the reason.
- **Case files.** TOML blocks with a ``[mesh]`` table are ``omffd deform`` cases: they run
  with an O-mesh around a NACA 0012 as ``omesh.xyz``.
- **Known failures** of pages owned by other engineers are listed in :data:`KNOWN_FAILURES`
  with the reason, as non-strict ``xfail``: fixing the page turns the test green (XPASS),
  after which the entry should be removed.
"""

import os
import pathlib
import re
import sys
import textwrap
import warnings

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
DOCS = sorted((ROOT / "docs").glob("*.rst"))
SOURCES = [ROOT / "README.md"] + DOCS

_PYTHON = {"python", "python3", "py", "py3", "default", "pycon3"}
_OPT_OUT = re.compile(r"^#\s*not run:(.*)$")

#: Blocks known to fail, by (file, a text the block contains) -> reason. Non-strict xfail: a
#: fixed page shows XPASS, and the entry is then removed. None today.
KNOWN_FAILURES = {}


class Block:
    """A code block: its file, first line (1-based), source, language, whether it runs."""

    def __init__(self, path, line, code, lang, runs):
        self.path, self.line, self.code, self.lang, self.runs = path, line, code, lang, runs

    @property
    def name(self):
        try:
            return self.path.relative_to(ROOT).as_posix()
        except ValueError:
            return self.path.name

    def opt_out(self):
        first = self.code.lstrip("\n").split("\n", 1)[0].strip()
        match = _OPT_OUT.match(first)
        return None if match is None else match.group(1).strip()


def _markdown_blocks(path):
    lines = path.read_text(encoding="utf-8").split("\n")
    out, i = [], 0
    while i < len(lines):
        m = re.match(r"^(\s*)(```+|~~~+)\s*([\w+-]*)", lines[i])
        if not m:
            i += 1
            continue
        indent, fence, lang = m.groups()
        body, j = [], i + 1
        while j < len(lines) and not lines[j].strip().startswith(fence):
            body.append(lines[j][len(indent):] if lines[j].startswith(indent) else lines[j])
            j += 1
        lang = lang.lower()
        out.append(Block(path, i + 2, "\n".join(body) + "\n", lang, lang in _PYTHON))
        i = j + 1
    return out


def _indented_block(lines, start):
    """The indented block after line ``start`` (skipping directive options and blank lines):
    (first line index, dedented text), or None."""
    j = start + 1
    while j < len(lines) and re.match(r"^\s+:[\w-]+:", lines[j]):
        j += 1  # directive options
    while j < len(lines) and not lines[j].strip():
        j += 1
    if j >= len(lines) or not lines[j][:1].isspace():
        return None
    first, body = j, []
    while j < len(lines) and (not lines[j].strip() or lines[j][:1].isspace()):
        body.append(lines[j])
        j += 1
    return first, textwrap.dedent("\n".join(body)).strip("\n") + "\n"


def _compiles(code):
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            compile(code, "<doc>", "exec")
    except SyntaxError:
        return False
    return True


def _rst_blocks(path):
    lines = path.read_text(encoding="utf-8").split("\n")
    out, highlight = [], "default"
    for i, line in enumerate(lines):
        m = re.match(r"^\s*\.\. highlight::\s*(\S+)", line)
        if m:
            highlight = m.group(1).lower()
            continue
        m = re.match(r"^\s*\.\. (code-block|code|sourcecode)::\s*(\S*)", line)
        if m:
            found = _indented_block(lines, i)
            if found:
                lang = (m.group(2) or highlight).lower()
                runs = lang in _PYTHON and (lang != "default" or _compiles(found[1]))
                out.append(Block(path, found[0] + 1, found[1], lang, runs))
            continue
        if line.rstrip().endswith("::") and not re.match(r"^\s*\.\. ", line):
            found = _indented_block(lines, i)
            if found:
                runs = highlight in _PYTHON and _compiles(found[1])
                out.append(Block(path, found[0] + 1, found[1], highlight, runs))
    return out


def blocks_of(path):
    """Every code block of ``path`` (Markdown or reStructuredText), in order."""
    return _markdown_blocks(path) if path.suffix == ".md" else _rst_blocks(path)


def _params():
    for path in SOURCES:
        runnable = [b for b in blocks_of(path) if b.runs]
        for k, block in enumerate(runnable):
            marks = []
            for (name, text), reason in KNOWN_FAILURES.items():
                if name == block.name and text in block.code:
                    marks.append(pytest.mark.xfail(reason=reason, strict=False))
            yield pytest.param(path, k, marks=marks, id=f"{block.name}:{block.line}")


class _FileRun:
    """The shared namespace of one file's blocks, run in order on demand."""

    def __init__(self, path, folder):
        self.blocks = [b for b in blocks_of(path) if b.runs]
        self.namespace = {"__name__": "__docs__"}
        self.folder, self.done = folder, 0

    def run(self, k, monkeypatch):
        monkeypatch.chdir(self.folder)
        monkeypatch.setenv("MPLBACKEND", "Agg")
        while self.done < k:  # earlier blocks first (when a test is selected alone)
            try:
                self._exec(self.blocks[self.done])
            except Exception:  # reported by that block's own test
                pass
            finally:
                self.done += 1
        self.done = k + 1
        self._exec(self.blocks[k])

    def _exec(self, block):
        reason = block.opt_out()
        if reason is not None:
            if not reason:
                raise ValueError(f"{block.name}:{block.line}: '# not run:' needs a reason")
            pytest.skip(f"{block.name}:{block.line}: not run: {reason}")
        code = "\n" * (block.line - 1) + block.code  # tracebacks show the file's line numbers
        exec(compile(code, str(block.path), "exec"), self.namespace)


_RUNS = {}


@pytest.fixture
def file_run(tmp_path_factory):
    def get(path):
        if path not in _RUNS:
            _RUNS[path] = _FileRun(path, tmp_path_factory.mktemp(path.stem))
        return _RUNS[path]

    return get


@pytest.mark.parametrize("path, k", list(_params()))
def test_code_block_runs(path, k, file_run, monkeypatch):
    try:
        file_run(path).run(k, monkeypatch)
    finally:
        if "matplotlib.pyplot" in sys.modules:
            sys.modules["matplotlib.pyplot"].close("all")


def test_extraction_follows_the_convention(tmp_path):
    md = tmp_path / "x.md"
    md.write_text("```python\na = 1\n```\n\n```bash\nls\n```\n\n~~~py\nb = a\n~~~\n")
    assert [(b.line, b.code, b.runs) for b in blocks_of(md)] == [
        (2, "a = 1\n", True), (6, "ls\n", False), (10, "b = a\n", True)]
    rst = tmp_path / "x.rst"
    rst.write_text(
        "Run this::\n\n    pip install .\n\nand this::\n\n    x = [1, 2]\n\n"
        ".. code-block:: python\n   :linenos:\n\n   y = x\n   z = y\n\n"
        ".. code-block:: toml\n\n   a = 1\n\n.. math::\n\n   x = 1\n\n"
        ".. highlight:: none\n\nOutput::\n\n    q = 2\n")
    found = [(b.line, b.code, b.runs) for b in blocks_of(rst)]
    assert found == [(3, "pip install .\n", False), (7, "x = [1, 2]\n", True),
                     (12, "y = x\nz = y\n", True), (17, "a = 1\n", False),
                     (27, "q = 2\n", False)]


def test_opt_out_needs_a_reason(tmp_path, monkeypatch):
    path = tmp_path / "y.md"
    path.write_text("```python\n# not run: needs a cluster\nraise SystemExit\n```\n"
                    "```python\n# not run:\nx = 1\n```\n")
    run = _FileRun(path, tmp_path)
    assert [b.opt_out() for b in run.blocks] == ["needs a cluster", ""]
    with pytest.raises(pytest.skip.Exception, match="needs a cluster"):
        run.run(0, monkeypatch)
    with pytest.raises(ValueError, match="needs a reason"):
        run.run(1, monkeypatch)


def test_every_known_failure_names_an_existing_block():
    for (name, text), reason in KNOWN_FAILURES.items():
        blocks = [b for b in blocks_of(ROOT / name) if b.runs and text in b.code]
        assert len(blocks) <= 1, (name, text)
        if not blocks:
            warnings.warn(f"KNOWN_FAILURES entry no longer matches a block: {name}: {text!r}",
                          stacklevel=1)


def test_the_docs_are_found():
    names = {p.name for p in SOURCES}
    assert {"README.md", "guide.rst", "opt.rst", "rbf.rst"} <= names
    assert os.path.isdir(ROOT / "docs")


# ---------------------------------------------------------------------------- omffd deform
def _toml_cases():
    for path in SOURCES:
        for block in blocks_of(path):
            if block.lang == "toml" and "[mesh]" in block.code:
                yield pytest.param(block, id=f"{block.name}:{block.line}")


@pytest.mark.parametrize("block", list(_toml_cases()))
def test_deform_case_examples_run(block, tmp_path, monkeypatch, capsys):
    """TOML blocks with a [mesh] table are omffd deform cases: run with an O-mesh."""
    import json

    from omffd.cli import main
    from omffd.io import write_plot3d
    from omffd.mesh.airfoil_mesh import airfoil_omesh

    write_plot3d(tmp_path / "omesh.xyz", [airfoil_omesh(ni=81, nj=21)])
    (tmp_path / "case.toml").write_text(block.code)
    monkeypatch.chdir(tmp_path)
    assert main(["deform", "case.toml", "--quiet", "--json"]) == 0, capsys.readouterr().err
    report = json.loads(capsys.readouterr().out)
    assert report["pilot_rmse"] < 1e-12 and (tmp_path / "omesh_deformed.xyz").is_file()


def test_guide_documents_every_deform_key():
    from omffd.cases.deform_schema import SCHEMA

    text = (ROOT / "docs" / "guide.rst").read_text(encoding="utf-8")
    section = text.split("Deforming a mesh file\n", 1)[1].split("\nErrors\n", 1)[0]
    parts = re.split(r"^``\[\[?(\w+)\]\]?``", section, flags=re.M)
    documented = dict(zip(parts[1::2], parts[2::2]))
    for table in SCHEMA.tables:
        assert table in documented, table
        for key in SCHEMA.keys(table):
            assert f"``{key}``" in documented[table], (table, key)
