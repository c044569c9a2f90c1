"""Shader files shipped with the package: `#include "x.glsl"` and `defines` from Python.

Constants that both Python and GLSL need are passed here as `#define`s, so the number is
written once, on the Python side.
"""

from __future__ import annotations

import re
from functools import cache
from importlib import resources

import moderngl
import numpy as np

_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$', re.M)
MAX_INCLUDE_DEPTH = 8


@cache
def _read(name: str) -> str:
    return resources.files("rsmgi.shaders").joinpath(name).read_text(encoding="utf-8")


def resolve(name: str, depth: int = 0) -> str:
    if depth > MAX_INCLUDE_DEPTH:
        raise RuntimeError(f"shader include depth above {MAX_INCLUDE_DEPTH} at {name}")
    return _INCLUDE.sub(lambda m: resolve(m.group(1), depth + 1), _read(name))


def source(name: str, stage: str, defines: dict[str, object] | None = None) -> str:
    """The full text of `name` for one stage (VERTEX_SHADER, FRAGMENT_SHADER, ...)."""
    lines = ["#version 430 core", f"#define {stage}"]
    for key, value in (defines or {}).items():
        lines.append(f"#define {key} {_glsl_value(value)}")
    return "\n".join(lines) + "\n#line 1\n" + resolve(name)


def _glsl_value(value: object) -> str:
    if isinstance(value, bool):
        return "1" if value else "0"
    if isinstance(value, float):
        return repr(value)
    return str(value)


STAGES = {
    "vertex": "VERTEX_SHADER",
    "geometry": "GEOMETRY_SHADER",
    "fragment": "FRAGMENT_SHADER",
}


def program(
    ctx: moderngl.Context,
    name: str,
    stages: tuple[str, ...] = ("vertex", "fragment"),
    defines: dict[str, object] | None = None,
) -> moderngl.Program:
    """A program from one .glsl file holding every stage between `#if defined X_SHADER`."""
    kwargs = {}
    for stage in stages:
        kw = {
            "vertex": "vertex_shader",
            "geometry": "geometry_shader",
            "fragment": "fragment_shader",
        }[stage]
        kwargs[kw] = source(name, STAGES[stage], defines)
    return ctx.program(**kwargs)


def compute(
    ctx: moderngl.Context, name: str, defines: dict[str, object] | None = None
) -> moderngl.ComputeShader:
    return ctx.compute_shader(source(name, "COMPUTE_SHADER", defines))


def set_uniforms(prog: moderngl.Program | moderngl.ComputeShader, values: dict) -> None:
    """Set the uniforms `prog` uses; names the compiler removed are skipped.

    numpy matrices are row-major here and go to GL column-major.
    """
    for name, value in values.items():
        if name not in prog:
            continue
        member = prog[name]
        if isinstance(value, np.ndarray) and value.ndim == 2:
            member.write(np.ascontiguousarray(value.T, dtype=np.float32).tobytes())
        elif isinstance(value, np.ndarray):
            member.value = tuple(float(x) for x in value)
        else:
            member.value = value
