"""Stage: direct light, deferred (compute), one dispatch per light into one image: the
light kind's module (shaders/lights/) + direct.glsl, shadows from its RSM views; with
`glossy`, glTF materials shaded with their BRDF toward the camera.

needs: gbuffer, rsm, lights, [camera: glossy]  ->  makes: direct (radiance, RGBA32F)

The frame does not run this stage unless a later stage reads `direct` (the screen-space
near field, whose frame's compose then reads it too): compose lights each pixel with the
last light itself (compose.py), and the `direct` view runs this stage when read.
"""

from __future__ import annotations

import moderngl

from ..gpu import set_uniforms
from ..gpu.shaders import compute_later
from ..lights import LightKind, LightSetup, LightsSetup
from .defines import DEFINES, IMAGE_GROUP, OUT_IMAGE
from .fullscreen import bind_textures, groups
from .stage import Stage, StageSpec


class DirectLights(Stage):
    """What the direct stage and compose share: direct.glsl's program for each light kind,
    compiled when the stage is built (COMPOSE for compose's, which composes the frame's
    last light in the same pass), and one light's dispatch into the image its program
    sums the lights in (at OUT_IMAGE, or OUT_IMAGE_3 for COMPOSE)."""

    COMPOSE = False
    LAZY = False  # compile on the first run instead (a view that a frame may never read)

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
        self.glossy = glossy
        defines = {**DEFINES, "GLOSSY": int(glossy), "COMPOSE": int(self.COMPOSE)}
        defines.update(self.compose_defines())
        # The texts are read now; a LAZY stage compiles them on its first run.
        self._later = {k: compute_later(ctx, (k.module, "direct.glsl"), defines) for k in kinds}
        self.progs: dict[LightKind, moderngl.ComputeShader] = {}
        if not self.LAZY:
            self.compile()
        self.radiance: moderngl.Texture | None = None  # the lights' sum, made when needed

    def compile(self) -> None:
        self.progs = {kind: build() for kind, build in self._later.items()}

    def compose_defines(self) -> dict[str, int]:
        return {}

    def sum_image(self) -> moderngl.Texture:
        if self.radiance is None:
            self.radiance = self.ctx.texture(self.size, 4, dtype="f4")
        return self.radiance

    def light(self, f, light: LightSetup, first: bool, extra: dict | None = None) -> None:
        """One light's dispatch; every light after the first adds what the ones before it
        wrote. `extra`: more uniforms and textures (the COMPOSE program's)."""
        if not self.progs:
            self.compile()
        prog = self.progs[light.kind]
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


class DirectStage(DirectLights):
    needs = ("gbuffer", "rsm", "lights")
    may_need = ("camera",)  # glossy surfaces' view direction
    makes = ("direct",)

    def execute(self, f) -> None:
        radiance = self.sum_image()
        radiance.bind_to_image(OUT_IMAGE, read=True, write=True)
        for i, light in enumerate(self.get(f, "lights").lights):
            self.light(f, light, i == 0)
        self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        self.put(f, "direct", radiance)
