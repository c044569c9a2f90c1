"""Pass 6, compose (compute): radiance = direct + K · albedo/π · indirect irradiance,
tone-mapped for display in the same pass.

inputs: direct radiance, indirect irradiance, G-buffer albedo  ->  combined and indirect
radiance (RGBA32F), display image (RGBA8 sRGB)
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl

from ..gpu import compute, set_uniforms
from .defines import DEFINES
from .fullscreen import bind_textures, groups


@dataclass
class Composed:
    combined: moderngl.Texture
    indirect: moderngl.Texture
    display: moderngl.Texture  # RGBA8 sRGB of `combined`


class ComposePass:
    def __init__(self, ctx: moderngl.Context, width: int, height: int) -> None:
        self.ctx = ctx
        self.size = (width, height)
        self.prog = compute(ctx, "compose.glsl", DEFINES)
        self.out = Composed(
            *(ctx.texture(self.size, 4, dtype="f4") for _ in range(2)), ctx.texture(self.size, 4)
        )

    def execute(
        self,
        direct: moderngl.Texture,
        indirect: moderngl.Texture,
        albedo: moderngl.Texture,
        gi_intensity: float,
        exposure: float = 1.0,
    ) -> Composed:
        set_uniforms(self.prog, {"u_gi_intensity": gi_intensity, "u_exposure": exposure})
        bind_textures(self.prog, {"u_direct": direct, "u_indirect": indirect, "u_albedo": albedo})
        self.out.combined.bind_to_image(0, read=False, write=True)
        self.out.indirect.bind_to_image(1, read=False, write=True)
        self.out.display.bind_to_image(2, read=False, write=True)
        self.prog.run(*groups(self.size))
        # Later passes sample these, read them back or blit them (the vpls view).
        self.ctx.memory_barrier(
            moderngl.TEXTURE_FETCH_BARRIER_BIT
            | moderngl.TEXTURE_UPDATE_BARRIER_BIT
            | moderngl.FRAMEBUFFER_BARRIER_BIT
        )
        return self.out
