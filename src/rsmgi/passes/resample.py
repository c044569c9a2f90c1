"""Stages for `--indirect-scale 0.5`: indirect light at half resolution.

Downsample: gbuffer -> gbuffer-half (position, normal, depth; point-sampled, never averaged)
Upsample:   irradiance-half, gbuffer-half, gbuffer, camera -> irradiance, depth/normal aware
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl

from ..gpu import compute, program, set_uniforms
from .defines import DEFINES, IMAGE_GROUP, OUT_IMAGE
from .fullscreen import bind_textures, draw_fullscreen, fullscreen_vao, groups
from .stage import Stage, StageSpec

PLANE_TOLERANCE = 0.02
NORMAL_COS = 0.9


@dataclass
class HalfGBuffer:
    position: moderngl.Texture
    normal: moderngl.Texture
    depth: moderngl.Texture


class Downsample(Stage):
    needs = ("gbuffer",)
    makes = ("gbuffer-half",)

    def __init__(self, ctx: moderngl.Context, spec: StageSpec, width: int, height: int) -> None:
        super().__init__(ctx, spec)
        size = ((width + 1) // 2, (height + 1) // 2)
        self.prog = program(ctx, "downsample.glsl", defines=DEFINES)
        self.vao = fullscreen_vao(ctx, self.prog)
        color = [ctx.texture(size, 4, dtype=d) for d in ("f4", "f2")]
        for t in color:
            t.filter = (moderngl.NEAREST, moderngl.NEAREST)
        depth = ctx.depth_texture(size)
        self.out = HalfGBuffer(*color, depth)
        self.fbo = ctx.framebuffer(color, depth)

    def execute(self, f) -> None:
        gbuf = self.get(f, "gbuffer")
        depth = gbuf.depth  # first: reading it may draw it (GBuffer.depth)
        self.fbo.use()
        self.ctx.enable_only(moderngl.DEPTH_TEST)
        self.ctx.depth_func = "1"  # always: write every texel's depth
        bind_textures(
            self.prog, {"u_position": gbuf.position, "u_normal": gbuf.normal, "u_depth": depth}
        )
        draw_fullscreen(self.vao)
        self.ctx.depth_func = "<"
        self.ctx.enable_only(moderngl.NOTHING)
        self.put(f, "gbuffer-half", self.out)


class Upsample(Stage):
    needs = ("low", "gbuffer-half", "gbuffer", "camera")
    makes = ("irradiance",)

    def __init__(self, ctx: moderngl.Context, spec: StageSpec, width: int, height: int) -> None:
        super().__init__(ctx, spec)
        self.size = (width, height)
        self.prog = compute(ctx, "upsample.glsl", DEFINES)
        self.irradiance = ctx.texture(self.size, 4, dtype="f4")

    def execute(self, f) -> None:
        low, half = self.get(f, "low"), self.get(f, "gbuffer-half")
        gbuf, camera = self.get(f, "gbuffer"), self.get(f, "camera")
        bind_textures(
            self.prog,
            {
                "u_low_irradiance": low,
                "u_low_position": half.position,
                "u_low_normal": half.normal,
                "u_position": gbuf.position,
                "u_normal": gbuf.normal,
            },
        )
        set_uniforms(
            self.prog,
            {"u_eye": camera.eye, "u_plane_tolerance": PLANE_TOLERANCE, "u_normal_cos": NORMAL_COS},
        )
        self.irradiance.bind_to_image(OUT_IMAGE, read=False, write=True)
        self.prog.run(*groups(self.size, IMAGE_GROUP))
        self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        self.put(f, "irradiance", self.irradiance)
