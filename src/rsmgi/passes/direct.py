"""Stage: direct light, deferred (compute), one dispatch per light into one image: the
light kind's module (shaders/lights/) + direct.glsl, shadows from its RSM views; with
`glossy`, glTF materials shaded with their BRDF toward the camera.

needs: gbuffer, rsm, lights, [camera: glossy]  ->  makes: direct (radiance, RGBA32F)

The frame does not run this stage unless a later stage reads `direct` (the screen-space
near field): compose lights each pixel with the last light itself (compose.py), and the
`direct` view runs this stage when read.
"""

from __future__ import annotations

import moderngl

from ..gpu import compute, set_uniforms
from ..lights import LightKind, LightSetup, LightsSetup
from .defines import DEFINES, IMAGE_GROUP, OUT_IMAGE
from .fullscreen import bind_textures, groups
from .stage import Stage, StageSpec


class DirectLights(Stage):
    """What the direct stage and compose share: direct.glsl's programs, one per light kind
    and variant (COMPOSE: the frame's last light, composed in the same pass), and one
    light's dispatch. The stage's own variant compiles when it is built (a view shown for
    the first time compiles nothing); compose's plain one when a frame first has two lights."""

    COMPOSE = False  # the variant this stage runs for its last light

    def __init__(
        self,
        ctx: moderngl.Context,
        spec: StageSpec,
        width: int,
        height: int,
        kinds: tuple[LightKind, ...],
        glossy: bool = False,
    ) -> None:
        super().__init__(ctx, spec)
        self.size = (width, height)
        self.kinds = kinds
        self.glossy = glossy
        self.progs: dict[tuple[LightKind, bool], moderngl.ComputeShader] = {}
        self.radiance: moderngl.Texture | None = None  # the plain variant's sum
        for kind in kinds:
            self.program(kind, self.COMPOSE)

    def program(self, kind: LightKind, compose: bool) -> moderngl.ComputeShader:
        if (kind, compose) not in self.progs:
            defines = {**DEFINES, "GLOSSY": int(self.glossy), "COMPOSE": int(compose)}
            defines.update(self.compose_defines() if compose else {})
            self.progs[kind, compose] = compute(self.ctx, (kind.module, "direct.glsl"), defines)
        return self.progs[kind, compose]

    def compose_defines(self) -> dict[str, int]:
        return {}

    def light(self, f, prog, light: LightSetup, first: bool, extra: dict | None = None) -> None:
        """One light's dispatch; every light after the first adds what the ones before it
        wrote to the image at OUT_IMAGE (the plain variant) or OUT_IMAGE_3 (COMPOSE).
        `extra`: more uniforms and textures (the COMPOSE variant's)."""
        extra = extra or {}
        textures = {k: v for k, v in extra.items() if isinstance(v, moderngl.Texture)}
        gbuf, rsm = self.get(f, "gbuffer"), self.get(f, "rsm")
        lights: LightsSetup = self.get(f, "lights")
        set_uniforms(prog, light.uniforms, optional=True)
        uniforms = {k: v for k, v in extra.items() if k not in textures}
        set_uniforms(prog, {**lights.shadow_uniforms(light), "u_accumulate": not first, **uniforms})
        if self.glossy:
            set_uniforms(prog, {"u_eye": self.get(f, "camera").eye})
        bind_textures(
            prog,
            {
                "u_position": gbuf.position,
                "u_normal": gbuf.normal,
                "u_albedo": gbuf.albedo,
                "u_rsm_position": rsm.position,
                "u_rsm_flux": rsm.flux,
                **textures,
            },
        )
        prog.run(*groups(self.size, IMAGE_GROUP))
        # The next light reads what this one wrote.
        self.ctx.memory_barrier(moderngl.SHADER_IMAGE_ACCESS_BARRIER_BIT)

    def direct_of(self, f, lights: list[LightSetup]) -> moderngl.Texture:
        """The direct radiance of `lights` (the plain variant), summed in self.radiance."""
        if self.radiance is None:  # allocated on first use
            self.radiance = self.ctx.texture(self.size, 4, dtype="f4")
        self.radiance.bind_to_image(OUT_IMAGE, read=True, write=True)
        for i, light in enumerate(lights):
            self.light(f, self.program(light.kind, False), light, i == 0)
        return self.radiance


class DirectStage(DirectLights):
    needs = ("gbuffer", "rsm", "lights")
    may_need = ("camera",)  # glossy surfaces' view direction
    makes = ("direct",)

    def execute(self, f) -> None:
        radiance = self.direct_of(f, self.get(f, "lights").lights)
        self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        self.put(f, "direct", radiance)
