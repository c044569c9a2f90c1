"""Helpers for image passes: a full-screen triangle from gl_VertexID (fullscreen.glsl),
texture binding, and compute work-group counts."""

from __future__ import annotations

import moderngl


def fullscreen_vao(ctx: moderngl.Context, prog: moderngl.Program) -> moderngl.VertexArray:
    return ctx.vertex_array(prog, [])


def draw_fullscreen(vao: moderngl.VertexArray) -> None:
    vao.render(moderngl.TRIANGLES, vertices=3)


def bind_textures(prog: moderngl.Program, textures: dict[str, moderngl.Texture]) -> None:
    """Bind textures to consecutive units and point the named samplers at them."""
    for unit, (name, tex) in enumerate(textures.items()):
        tex.use(unit)
        if name in prog:
            prog[name].value = unit


def groups(size: tuple[int, int], local: int = 16) -> tuple[int, int]:
    """Work groups of local × local threads that cover an image of `size`."""
    return (size[0] + local - 1) // local, (size[1] + local - 1) // local
