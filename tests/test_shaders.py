"""Shader loading: includes, defines, and the Python/GLSL layout check."""

from __future__ import annotations

import pytest

from rsmgi.gpu import compute, shaders
from rsmgi.passes.defines import DEFINES


def test01_includes_are_resolved_and_defines_come_first():
    src = shaders.source("direct.glsl", "FRAGMENT_SHADER", {"ANSWER": 42})
    assert src.startswith("#version 430 core\n#define FRAGMENT_SHADER\n#define ANSWER 42\n")
    assert "#include" not in src
    assert "float spot_falloff" in src and "float shadow_visibility" in src


def test02_vpl_layout_mismatch_fails_to_compile(ctx):
    with pytest.raises(Exception, match="VPL_STRIDE_VEC4"):
        compute(ctx, "vpl_sample.glsl", {**DEFINES, "VPL_STRIDE_VEC4": 5})
