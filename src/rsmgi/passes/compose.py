"""Stage: compose (compute): radiance = direct + K · albedo/π · indirect irradiance,
tone-mapped for display in the same pass. NoIndirect stands in for the indirect stages
with `--no-gi`: an irradiance image that is exactly zero.

needs: direct, irradiance, gbuffer, params, [glossy]  ->  makes: combined (radiance,
RGBA32F), display (RGBA8 sRGB of combined). IndirectView, a view stage, makes the indirect
radiance alone when its view is read: nothing in the frame reads it.
"""

from __future__ import annotations

import moderngl

from ..gpu import compute, set_uniforms
from .defines import DEFINES, IMAGE_GROUP, OUT_IMAGE, OUT_IMAGE_2
from .fullscreen import bind_textures, groups
from .stage import Stage, StageSpec


class Compose(Stage):
    needs = ("direct", "irradiance", "gbuffer", "params", "lights")
    may_need = ("glossy",)  # the glossy part of the indirect radiance (passes/glossy.py)
    makes = ("combined", "display")
    view = 0  # compose.glsl's INDIRECT_VIEW

    def __init__(self, ctx: moderngl.Context, spec: StageSpec, width: int, height: int) -> None:
        super().__init__(ctx, spec)
        self.size = (width, height)
        self.prog: moderngl.ComputeShader | None = None
        self.outputs: list[moderngl.Texture] = []
        if not self.view:  # the indirect view compiles and allocates when first read
            self._make()

    def _make(self) -> None:
        defines = {**DEFINES, "GLOSSY": int(self.has("glossy")), "INDIRECT_VIEW": self.view}
        self.prog = compute(self.ctx, "compose.glsl", defines)
        self.outputs = [self.ctx.texture(self.size, 4, dtype="f4")]
        if not self.view:
            self.outputs.append(self.ctx.texture(self.size, 4))  # display: RGBA8 sRGB

    def execute(self, f) -> None:
        if self.prog is None:
            self._make()
        params = self.get(f, "params")
        # The indirect signals are power-scaled (LightsSetup.power_scale): divided here.
        scale = self.get(f, "lights").power_scale
        uniforms = {"u_gi_intensity": params.gi_intensity / scale}
        if not self.view:
            uniforms["u_exposure"] = params.exposure
        set_uniforms(self.prog, uniforms)
        textures = {
            "u_indirect": self.get(f, "irradiance"),
            "u_albedo": self.get(f, "gbuffer").albedo,
            **({"u_glossy": self.get(f, "glossy")} if self.has("glossy") else {}),
        }
        if not self.view:
            textures["u_direct"] = self.get(f, "direct")
        bind_textures(self.prog, textures)
        for binding, texture in zip((OUT_IMAGE, OUT_IMAGE_2), self.outputs, strict=False):
            texture.bind_to_image(binding, read=False, write=True)
        self.prog.run(*groups(self.size, IMAGE_GROUP))
        # Later passes sample these, read them back or blit them (the vpls view).
        self.ctx.memory_barrier(
            moderngl.TEXTURE_FETCH_BARRIER_BIT
            | moderngl.TEXTURE_UPDATE_BARRIER_BIT
            | moderngl.FRAMEBUFFER_BARRIER_BIT
        )
        for role, texture in zip(self.makes, self.outputs, strict=True):
            self.put(f, role, texture)


class IndirectView(Compose):
    """The `indirect` view: gi-intensity · (albedo/π · irradiance [+ glossy]), made when
    read (compose.glsl with INDIRECT_VIEW)."""

    needs = ("irradiance", "gbuffer", "params", "lights")
    makes = ("indirect",)
    view = 1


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
