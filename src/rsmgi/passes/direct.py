"""Stage: direct light, deferred (compute), one dispatch per light into one image: the
light kind's module (shaders/lights/) + direct.glsl, shadows from its RSM views; with
`glossy`, glTF materials shaded with their BRDF toward the camera.

needs: gbuffer, rsm, lights, [camera: glossy]  ->  makes: direct (radiance, RGBA32F)
"""

from __future__ import annotations

import moderngl

from ..gpu import compute, set_uniforms
from ..lights import LightKind, LightsSetup
from .defines import DEFINES, IMAGE_GROUP, OUT_IMAGE
from .fullscreen import bind_textures, groups
from .stage import Stage, StageSpec


class DirectStage(Stage):
    needs = ("gbuffer", "rsm", "lights")
    may_need = ("camera",)  # glossy surfaces' view direction
    makes = ("direct",)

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
        defines = {**DEFINES, "GLOSSY": int(glossy)}
        self.progs = {kind: compute(ctx, (kind.module, "direct.glsl"), defines) for kind in kinds}
        self.radiance = ctx.texture(self.size, 4, dtype="f4")

    def execute(self, f) -> None:
        gbuf, rsm = self.get(f, "gbuffer"), self.get(f, "rsm")
        lights: LightsSetup = self.get(f, "lights")
        self.radiance.bind_to_image(OUT_IMAGE, read=True, write=True)
        for i, light in enumerate(lights.lights):
            prog = self.progs[light.kind]
            set_uniforms(prog, light.uniforms, optional=True)
            set_uniforms(prog, {**lights.shadow_uniforms(light), "u_accumulate": i > 0})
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
                },
            )
            prog.run(*groups(self.size, IMAGE_GROUP))
            # The next light reads what this one wrote.
            self.ctx.memory_barrier(moderngl.SHADER_IMAGE_ACCESS_BARRIER_BIT)
        self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        self.put(f, "direct", self.radiance)
