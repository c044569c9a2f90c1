"""Stage: the near field of the one bounce: what the VPLs' distance clamp leaves out,
added to their irradiance. `NearField` gathers it in screen space from the direct image
(shaders/nearfield.glsl), `RsmNearField` from the lights' RSM texels about each pixel's
own (shaders/nearfield_rsm.glsl, one dispatch per light): every lit surface is in the
RSM, so it also has the emitters that the camera does not see (--near-field).

needs: gbuffer (at the indirect's resolution), direct, vpls, camera, params, [rsm, lights:
RsmNearField], and far (the VPLs' clamped irradiance, added) when the VPLs are interleaved
too  ->  makes: irradiance (W/m²), for the interleave filter
"""

from __future__ import annotations

import moderngl

from ..gpu import compute, set_uniforms
from ..lights import LightKind, LightsSetup
from .defines import DEFINES, IMAGE_GROUP, OUT_IMAGE
from .fullscreen import bind_textures, groups
from .stage import Stage, StageSpec

TAPS = 12  # per pixel; docs/validation.md measures the choice
PATTERN = 4  # K of the filter after the near field when the VPLs are not interleaved


class _NearFieldStage(Stage):
    """What both near fields share: the output, the interleave pattern, the uniforms."""

    may_need = ("far",)  # added to the near field; without it the filter adds it later
    makes = ("irradiance",)

    def __init__(
        self, ctx: moderngl.Context, spec: StageSpec, width: int, height: int, k: int
    ) -> None:
        super().__init__(ctx, spec)
        self.size, self.k = (width, height), k
        # The near field is always interleaved (k ≥ 2: the VPLs' K, or PATTERN) and only
        # feeds the interleave filter, whose first pass writes half floats: half floats here
        # halve the bytes at no further loss of range (the signal is power-scaled,
        # LightsSetup.power_scale).
        self.irradiance = ctx.texture(self.size, 4, dtype="f2")
        self.defines = {**DEFINES, "OUT_FORMAT": "rgba16f"}

    def common_uniforms(self, f) -> dict:
        return {
            "u_add_far": self.has("far"),
            "u_k": self.k,
            "u_clamp2": f.clamp2,
            "u_clamp_cap2": f.clamp_cap2,
            "u_taps": TAPS,
            "u_seed": self.get(f, "params").seed,
        }

    def finish(self, f) -> None:
        self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        self.put(f, "irradiance", self.irradiance)


class NearField(_NearFieldStage):
    needs = ("gbuffer", "direct", "vpls", "camera", "params", "lights")

    def __init__(
        self, ctx: moderngl.Context, spec: StageSpec, width: int, height: int, k: int
    ) -> None:
        super().__init__(ctx, spec, width, height, k)
        self.prog = compute(ctx, "nearfield.glsl", self.defines)

    def execute(self, f) -> None:
        gbuf, camera, direct = self.get(f, "gbuffer"), self.get(f, "camera"), self.get(f, "direct")
        scale = 2 if direct.size[0] > self.size[0] else 1  # half-resolution indirect
        textures = {"u_position": gbuf.position, "u_normal": gbuf.normal, "u_direct": direct}
        if self.has("far"):
            textures["u_far"] = self.get(f, "far")
        bind_textures(self.prog, textures)
        set_uniforms(
            self.prog,
            {
                **self.common_uniforms(f),
                "u_direct_scale": scale,
                # the direct image in the frame's power units, as the VPLs' flux
                "u_power_scale": self.get(f, "lights").power_scale,
                "u_eye": camera.eye,
                "u_forward": -camera.view[2, :3],
                "u_pixel_angle": 2.0 / (camera.proj[1, 1] * self.size[1]),
            },
        )
        self.get(f, "vpls").bind()
        self.irradiance.bind_to_image(OUT_IMAGE, read=False, write=True)
        self.prog.run(*groups(self.size, IMAGE_GROUP))
        self.finish(f)


class RsmNearField(_NearFieldStage):
    needs = ("gbuffer", "vpls", "params", "rsm", "lights")

    def __init__(self, ctx: moderngl.Context, spec: StageSpec, kinds: tuple[LightKind, ...],
                 **size) -> None:  # fmt: skip
        super().__init__(ctx, spec, **size)
        self.progs = {kind: compute(ctx, (kind.module, "nearfield_rsm.glsl"), self.defines)
                      for kind in kinds}  # fmt: skip

    def execute(self, f) -> None:
        gbuf, rsm = self.get(f, "gbuffer"), self.get(f, "rsm")
        lights: LightsSetup = self.get(f, "lights")
        textures = {
            "u_position": gbuf.position,
            "u_normal": gbuf.normal,
            "u_rsm_position": rsm.position,
            "u_rsm_normal": rsm.normal,
            "u_rsm_flux": rsm.flux,
        }
        if self.has("far"):
            textures["u_far_irradiance"] = self.get(f, "far")
        self.get(f, "vpls").bind()
        self.irradiance.bind_to_image(OUT_IMAGE, read=True, write=True)
        for i, light in enumerate(lights.lights):
            prog = self.progs[light.kind]
            bind_textures(prog, textures)
            set_uniforms(prog, light.uniforms, optional=True)
            uniforms = {**self.common_uniforms(f), **lights.shadow_uniforms(light)}
            set_uniforms(prog, {**uniforms, "u_accumulate": i > 0})
            prog.run(*groups(self.size, IMAGE_GROUP))
            # The next light adds to what this one wrote.
            self.ctx.memory_barrier(moderngl.SHADER_IMAGE_ACCESS_BARRIER_BIT)
        self.finish(f)
