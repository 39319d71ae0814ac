"""Every ```python block of README.md and docs/*.md runs on its own.

Each block runs in a fresh namespace, in a temporary folder, so a block that
leans on names from an earlier one fails here with a ``NameError``. A block
may start with marker comments:

* ``# docs-test: requires MODULE[, MODULE ...]``: skipped unless each module
  imports (for the optional extras: torch, ray, benchmarl, ...);
* ``# docs-test: skip REASON``: shown, never run (keep these rare: prefer a
  tiny budget, or a bash block for commands that take long).

Blocks are kept to a few seconds each; the whole file runs in well under a
minute.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SOURCES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
_FENCE = re.compile(r"^```python[ \t]*\n(.*?)^```[ \t]*$", re.S | re.M)
_MARKER = re.compile(r"^#\s*docs-test:\s*(requires|skip)\b\s*(.*)$")


def python_blocks(path: Path) -> list[tuple[int, str]]:
    """The ```python blocks of a Markdown file, with the line each starts on."""
    text = path.read_text(encoding="utf-8")
    return [(text.count("\n", 0, m.start()) + 1, m.group(1)) for m in _FENCE.finditer(text)]


def markers(code: str) -> list[tuple[str, str]]:
    """The ``# docs-test:`` comments at the top of a block, as (kind, argument)."""
    found = []
    for line in code.splitlines():
        m = _MARKER.match(line.strip())
        if not m:
            break
        found.append((m.group(1), m.group(2).strip()))
    return found


CASES = [
    pytest.param(path, line, code, id=f"{path.relative_to(ROOT)}:{line}")
    for path in SOURCES
    for line, code in python_blocks(path)
]


def test_the_docs_have_examples():
    assert len(CASES) >= 5
    assert any(path.name == "README.md" for path, _, _ in (c.values for c in CASES))


@pytest.mark.parametrize(("path", "line", "code"), CASES)
def test_example_runs_alone(path: Path, line: int, code: str, tmp_path, monkeypatch):
    for kind, argument in markers(code):
        if kind == "skip":
            pytest.skip(argument or "marked docs-test: skip")
        for module in filter(None, (name.strip() for name in argument.split(","))):
            pytest.importorskip(module)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("MPLBACKEND", "Agg")
    namespace = {"__name__": "__docs_example__"}
    exec(compile(code, f"{path.relative_to(ROOT)}:{line}", "exec"), namespace)
