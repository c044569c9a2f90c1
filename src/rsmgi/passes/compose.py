"""Pass 6a, compose (compute): radiance = direct + K · albedo/π · indirect irradiance.

inputs: direct radiance, indirect irradiance, G-buffer albedo  ->  combined, indirect radiance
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


class ComposePass:
    def __init__(self, ctx: moderngl.Context, width: int, height: int) -> None:
        self.ctx = ctx
        self.size = (width, height)
        self.prog = compute(ctx, "compose.glsl", DEFINES)
        self.out = Composed(*(ctx.texture(self.size, 4, dtype="f4") for _ in range(2)))

    def execute(
        self,
        direct: moderngl.Texture,
        indirect: moderngl.Texture,
        albedo: moderngl.Texture,
        gi_intensity: float,
    ) -> Composed:
        set_uniforms(self.prog, {"u_gi_intensity": gi_intensity})
        bind_textures(self.prog, {"u_direct": direct, "u_indirect": indirect, "u_albedo": albedo})
        self.out.combined.bind_to_image(0, read=False, write=True)
        self.out.indirect.bind_to_image(1, read=False, write=True)
        self.prog.run(*groups(self.size))
        self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        return self.out
