"""Helpers for image passes: a full-screen triangle from gl_VertexID (fullscreen.glsl),
texture binding, and compute work-group counts."""

from __future__ import annotations

import moderngl


def fullscreen_vao(ctx: moderngl.Context, prog: moderngl.Program) -> moderngl.VertexArray:
    return ctx.vertex_array(prog, [])


def draw_fullscreen(vao: moderngl.VertexArray) -> None:
    vao.render(moderngl.TRIANGLES, vertices=3)


def bind_textures(
    prog: moderngl.Program, textures: dict[str, moderngl.Texture], optional=()
) -> None:
    """Bind textures to consecutive units and point the named samplers at them; a sampler
    the program lacks is an error unless listed in `optional`."""
    from ..gpu.shaders import _member, write_uniform

    for unit, (name, tex) in enumerate(textures.items()):
        tex.use(unit)
        member = _member(prog, name, optional)
        if member is not None:
            write_uniform(prog, name, member, unit)


def groups(size: tuple[int, int], local: int) -> tuple[int, int]:
    """Work groups of local × local threads that cover an image of `size`."""
    return (size[0] + local - 1) // local, (size[1] + local - 1) // local


class BackgroundClear:
    """Clears the bound framebuffer's colour targets to 0 and depth to 1 with one draw
    (background.glsl), much cheaper than glClear of float targets on compute GPUs."""

    def __init__(self, ctx: moderngl.Context) -> None:
        from ..gpu import program

        self.ctx = ctx
        self.prog = program(ctx, "background.glsl")
        self.vao = ctx.vertex_array(self.prog, [])

    def draw(self, depth_only: bool = False) -> None:
        """`depth_only`: leave the colour targets (an integer target must not take this
        draw's float outputs: the result is undefined)."""
        fbo = self.ctx.fbo
        if depth_only:
            mask = fbo.color_mask
            fbo.color_mask = (False, False, False, False)
        self.ctx.enable_only(moderngl.DEPTH_TEST)
        self.ctx.depth_func = "1"  # always pass, and write depth 1
        self.vao.render(moderngl.TRIANGLES, vertices=3)
        self.ctx.depth_func = "<"
        if depth_only:
            fbo.color_mask = mask
