"""Stage: compose (compute): radiance = direct + K · albedo/π · indirect irradiance,
tone-mapped for display in the same pass, which also lights each pixel with the frame's
last light (direct.glsl with COMPOSE): the lights before it sum into an image first, as
the direct stage does (direct.py), and where the frame's direct stage ran (the
screen-space near field reads it) its sum is read instead. NoIndirect stands in for the
indirect stages with `--no-gi`: an irradiance image that is exactly zero.

needs: gbuffer, rsm, lights, irradiance, params, [camera: glossy], [glossy], [direct]
->  makes: display (RGBA8 sRGB of the radiance). View stages, run when read: CombinedView
makes the radiance (RGBA32F), IndirectView the indirect radiance alone; nothing in the
frame reads either.
"""

from __future__ import annotations

import moderngl

from ..gpu import set_uniforms
from ..gpu.shaders import compute_later
from .defines import DEFINES, IMAGE_GROUP, OUT_IMAGE, OUT_IMAGE_2, OUT_IMAGE_3
from .direct import DirectLights
from .fullscreen import bind_textures, groups
from .stage import Stage, StageSpec


def indirect_inputs(stage: Stage, f) -> tuple[dict, dict]:
    """compose.glsl's indirect textures (the irradiance and glossy part) and uniforms (the
    intensity, which divides out the power scale, LightsSetup.power_scale)."""
    scale = stage.get(f, "lights").power_scale
    textures = {"u_indirect": stage.get(f, "irradiance")}
    if stage.has("glossy"):
        textures["u_glossy"] = stage.get(f, "glossy")
    return textures, {"u_gi_intensity": stage.get(f, "params").gi_intensity / scale}


class Compose(DirectLights):
    needs = ("gbuffer", "rsm", "lights", "irradiance", "params")
    # camera: glossy surfaces' view direction; direct: every light's, where the frame's
    # direct stage made it (then no light is evaluated here)
    may_need = ("camera", "glossy", "direct")
    makes = ("display",)
    COMPOSE = True
    COMBINED = 0  # compose.glsl's WRITE_COMBINED: the radiance instead of the display image

    def __init__(self, ctx: moderngl.Context, spec: StageSpec, width: int, height: int,
                 **options) -> None:  # fmt: skip
        super().__init__(ctx, spec, width, height, **options)
        self.out: moderngl.Texture | None = None  # made on the first run, as the programs

    def compose_defines(self) -> dict[str, int]:
        return {"GLOSSY_PART": int(self.has("glossy")), "WRITE_COMBINED": self.COMBINED}

    def execute(self, f) -> None:
        *before, last = self.get(f, "lights").lights
        given = self.has("direct")
        # The lights' sum so far: the frame's direct radiance, or this stage's own image,
        # which the lights before the last add to first.
        (self.get(f, "direct") if given else self.sum_image()).bind_to_image(
            OUT_IMAGE_3, read=True, write=not given
        )
        if self.out is None:  # combined: radiance, RGBA32F; display: RGBA8 sRGB
            self.out = self.ctx.texture(self.size, 4, dtype="f4" if self.COMBINED else "f1")
        # compose.glsl's u_combined or u_display
        self.out.bind_to_image(OUT_IMAGE if self.COMBINED else OUT_IMAGE_2, read=False, write=True)
        if not given:
            for i, light in enumerate(before):
                self.light(f, light, i == 0, {"u_compose": False, "u_light": True})
        textures, uniforms = indirect_inputs(self, f)
        extra = {**textures, **uniforms, "u_compose": True, "u_light": not given}
        if not self.COMBINED:
            extra["u_exposure"] = self.get(f, "params").exposure
        self.light(f, last, not before and not given, extra)
        # Later passes sample it, read it back or blit it (the viewer).
        self.ctx.memory_barrier(
            moderngl.TEXTURE_FETCH_BARRIER_BIT
            | moderngl.TEXTURE_UPDATE_BARRIER_BIT
            | moderngl.FRAMEBUFFER_BARRIER_BIT
        )
        self.put(f, self.makes[0], self.out)


class CombinedView(Compose):
    """The `combined` view (and what `Renderer.read()` returns): direct + indirect radiance,
    made when read by the same pass as the frame's display image."""

    makes = ("combined",)
    COMBINED = 1
    LAZY = True  # `rsmgi bench` and the viewer never read it


class IndirectView(Stage):
    """The `indirect` view: gi-intensity · (albedo/π · irradiance [+ glossy]), made when
    read (compose.glsl with INDIRECT_VIEW)."""

    needs = ("irradiance", "gbuffer", "params", "lights")
    may_need = ("glossy",)
    makes = ("indirect",)

    def __init__(self, ctx: moderngl.Context, spec: StageSpec, width: int, height: int) -> None:
        super().__init__(ctx, spec)
        self.size = (width, height)
        defines = {**DEFINES, "GLOSSY_PART": int(self.has("glossy")), "INDIRECT_VIEW": 1}
        self._later = compute_later(ctx, "compose.glsl", defines)  # compiled when first read
        self.prog: moderngl.ComputeShader | None = None
        self.radiance: moderngl.Texture | None = None

    def execute(self, f) -> None:
        if self.prog is None:
            self.prog = self._later()
            self.radiance = self.ctx.texture(self.size, 4, dtype="f4")
        textures, uniforms = indirect_inputs(self, f)
        bind_textures(self.prog, {**textures, "u_albedo": self.get(f, "gbuffer").albedo})
        set_uniforms(self.prog, uniforms)
        self.radiance.bind_to_image(OUT_IMAGE, read=False, write=True)
        self.prog.run(*groups(self.size, IMAGE_GROUP))
        self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        self.put(f, "indirect", self.radiance)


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
