"""Pass 3, direct light, deferred.

inputs: G-buffer, RSM (as shadow map), light  ->  output: direct radiance (RGBA32F)
"""

from __future__ import annotations

import moderngl

from ..gpu import program, set_uniforms
from .defines import DEFINES
from .fullscreen import bind_textures, draw_fullscreen, fullscreen_vao
from .gbuffer import GBuffer
from .rsm import RsmOutputs
from .setup import LightSetup


class DirectPass:
    def __init__(self, ctx: moderngl.Context, width: int, height: int) -> None:
        self.ctx = ctx
        self.prog = program(ctx, "direct.glsl", defines=DEFINES)
        self.vao = fullscreen_vao(ctx, self.prog)
        self.radiance = ctx.texture((width, height), 4, dtype="f4")
        self.fbo = ctx.framebuffer([self.radiance])

    def execute(self, gbuf: GBuffer, rsm: RsmOutputs, light: LightSetup) -> moderngl.Texture:
        self.fbo.use()
        self.ctx.enable_only(moderngl.NOTHING)
        set_uniforms(self.prog, light.uniforms())
        bind_textures(
            self.prog,
            {
                "u_position": gbuf.position,
                "u_normal": gbuf.normal,
                "u_albedo": gbuf.albedo,
                "u_rsm_position": rsm.position,
            },
        )
        draw_fullscreen(self.vao)
        return self.radiance
