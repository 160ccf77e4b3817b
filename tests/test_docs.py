"""Every Python code block of README.md and docs/*.md runs as written.

The blocks of one file run in order in one namespace (a later block may use an earlier one's
names), in a fresh temporary folder. A block may be preceded by a hidden set-up, an HTML comment
``<!-- setup:`` ... ``-->`` holding Python that makes the data the example assumes (a bag file,
say); it runs just before the block and is not shown by Markdown viewers.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
BLOCK = re.compile(r"(?:<!-- setup:\n(?P<setup>.*?)-->\s*\n)?```python\n(?P<code>.*?)\n```", re.S)


def blocks(path: Path) -> list[tuple[int, str]]:
    text = path.read_text()
    out = []
    for m in BLOCK.finditer(text):
        line = text[: m.start("code")].count("\n") + 1
        code = (m.group("setup") or "") + "\n" + m.group("code")
        out.append((line, code))
    return out


def test_the_readme_has_python_examples():
    assert len(blocks(ROOT / "README.md")) >= 5


@pytest.mark.parametrize("path", DOCS, ids=[p.name for p in DOCS])
def test_every_python_block_runs(path, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    namespace: dict = {"__name__": "__docs__"}
    for line, code in blocks(path):
        try:
            exec(compile(code, f"{path.name}:{line}", "exec"), namespace)
        except Exception as err:  # noqa: BLE001 - report which block failed
            raise AssertionError(f"{path.name}, the block at line {line}: {type(err).__name__}: {err}") from err
