"""Stage: compose (compute): radiance = direct + K · albedo/π · indirect irradiance,
tone-mapped for display in the same pass. NoIndirect stands in for the indirect stages
with `--no-gi`: an irradiance image that is exactly zero.

needs: direct, irradiance, gbuffer, params, [glossy]  ->  makes: combined, indirect (radiance,
RGBA32F), display (RGBA8 sRGB of combined)
"""

from __future__ import annotations

import moderngl

from ..gpu import compute, set_uniforms
from .defines import DEFINES, IMAGE_GROUP, OUT_IMAGE, OUT_IMAGE_2, OUT_IMAGE_3
from .fullscreen import bind_textures, groups
from .stage import Stage, StageSpec


class Compose(Stage):
    needs = ("direct", "irradiance", "gbuffer", "params")
    may_need = ("glossy",)  # the glossy part of the indirect radiance (passes/glossy.py)
    makes = ("combined", "indirect", "display")

    def __init__(self, ctx: moderngl.Context, spec: StageSpec, width: int, height: int) -> None:
        super().__init__(ctx, spec)
        self.size = (width, height)
        self.prog = compute(ctx, "compose.glsl", {**DEFINES, "GLOSSY": int(self.has("glossy"))})
        self.combined, self.indirect = (ctx.texture(self.size, 4, dtype="f4") for _ in range(2))
        self.display = ctx.texture(self.size, 4)

    def execute(self, f) -> None:
        params = self.get(f, "params")
        set_uniforms(
            self.prog, {"u_gi_intensity": params.gi_intensity, "u_exposure": params.exposure}
        )
        bind_textures(
            self.prog,
            {
                "u_direct": self.get(f, "direct"),
                "u_indirect": self.get(f, "irradiance"),
                "u_albedo": self.get(f, "gbuffer").albedo,
                **({"u_glossy": self.get(f, "glossy")} if self.has("glossy") else {}),
            },
        )
        self.combined.bind_to_image(OUT_IMAGE, read=False, write=True)
        self.indirect.bind_to_image(OUT_IMAGE_2, read=False, write=True)
        self.display.bind_to_image(OUT_IMAGE_3, read=False, write=True)
        self.prog.run(*groups(self.size, IMAGE_GROUP))
        # Later passes sample these, read them back or blit them (the vpls view).
        self.ctx.memory_barrier(
            moderngl.TEXTURE_FETCH_BARRIER_BIT
            | moderngl.TEXTURE_UPDATE_BARRIER_BIT
            | moderngl.FRAMEBUFFER_BARRIER_BIT
        )
        self.put(f, "combined", self.combined)
        self.put(f, "indirect", self.indirect)
        self.put(f, "display", self.display)


class NoIndirect(Stage):
    """`--no-gi`: irradiance exactly zero, written once when built."""

    makes = ("irradiance",)

    def __init__(self, ctx: moderngl.Context, spec: StageSpec, width: int, height: int) -> None:
        super().__init__(ctx, spec)
        self.irradiance = ctx.texture((width, height), 4, dtype="f4")
        self.fbo = ctx.framebuffer([self.irradiance])
        self.fbo.clear(0.0, 0.0, 0.0, 0.0)

    def execute(self, f) -> None:
        self.put(f, "irradiance", self.irradiance)
