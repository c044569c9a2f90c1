"""Pass 3, direct light, deferred (compute shader).

inputs: G-buffer, RSM (as shadow map), light  ->  output: direct radiance (RGBA32F)
"""

from __future__ import annotations

import moderngl

from ..gpu import compute, set_uniforms
from .defines import DEFINES
from .fullscreen import bind_textures, groups
from .gbuffer import GBuffer
from .rsm import RsmOutputs
from .setup import LightSetup


class DirectPass:
    def __init__(self, ctx: moderngl.Context, width: int, height: int) -> None:
        self.ctx = ctx
        self.size = (width, height)
        self.prog = compute(ctx, "direct.glsl", DEFINES)
        self.radiance = ctx.texture(self.size, 4, dtype="f4")

    def execute(self, gbuf: GBuffer, rsm: RsmOutputs, light: LightSetup) -> moderngl.Texture:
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
        self.radiance.bind_to_image(0, read=False, write=True)
        self.prog.run(*groups(self.size))
        self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        return self.radiance
