"""Docs generated from the code stay so."""

from __future__ import annotations

import re
from pathlib import Path

from rsmgi.passes.factory import mermaid, plan
from rsmgi.settings import BuildConfig

DOCS = Path(__file__).resolve().parent.parent / "docs"


def test01_the_architecture_page_shows_the_default_graph_as_the_code_plans_it():
    text = (DOCS / "architecture.md").read_text(encoding="utf-8")
    block = re.search(r"```mermaid\n(.*?)\n```", text, re.S).group(1)
    assert block == mermaid(*plan(BuildConfig())), "run `rsmgi graph` and paste its output"
