"""Every Python snippet of the README runs as written (in a scratch directory)."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parent.parent / "README.md"
SNIPPETS = re.findall(r"```python\n(.*?)```", README.read_text(encoding="utf-8"), re.S)


def test00_the_readme_has_python_snippets():
    assert len(SNIPPETS) >= 2  # so that the test below cannot pass by finding none


@pytest.mark.parametrize("index", range(len(SNIPPETS)))
def test01_readme_snippet_runs(index, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    exec(compile(SNIPPETS[index], f"README.md snippet {index + 1}", "exec"), {})
    written = sorted(p.name for p in tmp_path.iterdir())
    assert written, "every snippet shows how to save an image"
