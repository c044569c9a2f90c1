"""Pass 6b, display transform: exposure, ACES filmic curve, sRGB (8-bit, for PNG).

Also resamples a texture of another size to the image size for the linear read-back of
debug views (RSM flux and normals).
inputs: any texture, mode  ->  outputs: RGBA8 display image, RGBA32F resampled copy
"""

from __future__ import annotations

import moderngl

from ..gpu import program, set_uniforms
from .defines import DEFINES
from .fullscreen import bind_textures, draw_fullscreen, fullscreen_vao


class PresentPass:
    def __init__(self, ctx: moderngl.Context, width: int, height: int) -> None:
        self.ctx = ctx
        self.display_prog = program(ctx, "present.glsl", defines=DEFINES)
        self.copy_prog = program(ctx, "present.glsl", defines={**DEFINES, "LINEAR_COPY": 1})
        self.display_vao = fullscreen_vao(ctx, self.display_prog)
        self.copy_vao = fullscreen_vao(ctx, self.copy_prog)
        self.display = ctx.texture((width, height), 4)
        self.linear = ctx.texture((width, height), 4, dtype="f4")
        self.display_fbo = ctx.framebuffer([self.display])
        self.linear_fbo = ctx.framebuffer([self.linear])

    def to_display(self, source: moderngl.Texture, mode: int, scale: float) -> moderngl.Texture:
        self._draw(self.display_fbo, self.display_prog, self.display_vao, source, mode, scale)
        return self.display

    def resample(self, source: moderngl.Texture) -> moderngl.Texture:
        self._draw(self.linear_fbo, self.copy_prog, self.copy_vao, source, 0, 1.0)
        return self.linear

    def _draw(self, fbo, prog, vao, source, mode, scale) -> None:
        fbo.use()
        self.ctx.enable_only(moderngl.NOTHING)
        source.filter = (moderngl.NEAREST, moderngl.NEAREST)
        set_uniforms(prog, {"u_mode": mode, "u_exposure": scale})
        bind_textures(prog, {"u_source": source})
        draw_fullscreen(vao)
