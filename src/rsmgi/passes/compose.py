"""Pass 6a, compose: radiance = direct + K · albedo/π · indirect irradiance.

inputs: direct radiance, indirect irradiance, G-buffer albedo  ->  combined, indirect radiance
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl

from ..gpu import program, set_uniforms
from .defines import DEFINES
from .fullscreen import bind_textures, draw_fullscreen, fullscreen_vao


@dataclass
class Composed:
    combined: moderngl.Texture
    indirect: moderngl.Texture


class ComposePass:
    def __init__(self, ctx: moderngl.Context, width: int, height: int) -> None:
        self.ctx = ctx
        self.prog = program(ctx, "compose.glsl", defines=DEFINES)
        self.vao = fullscreen_vao(ctx, self.prog)
        self.out = Composed(*(ctx.texture((width, height), 4, dtype="f4") for _ in range(2)))
        self.fbo = ctx.framebuffer([self.out.combined, self.out.indirect])

    def execute(
        self,
        direct: moderngl.Texture,
        indirect: moderngl.Texture,
        albedo: moderngl.Texture,
        gi_intensity: float,
    ) -> Composed:
        self.fbo.use()
        self.ctx.enable_only(moderngl.NOTHING)
        set_uniforms(self.prog, {"u_gi_intensity": gi_intensity})
        bind_textures(self.prog, {"u_direct": direct, "u_indirect": indirect, "u_albedo": albedo})
        draw_fullscreen(self.vao)
        return self.out
