"""Stages for `--indirect-scale 0.5` (indirect light at half resolution) and for
`--glossy-scale 0.5` (its glossy part alone there).

Downsample: gbuffer -> gbuffer-half (position, normal, and with `albedo` the albedo for the
            glossy part, with `depth` the depth for the splats' depth test;
            point-sampled, never averaged)
Upsample:   irradiance-half, gbuffer-half, gbuffer, camera -> irradiance, depth/normal aware
UpsamplePair: the same for the irradiance and the glossy radiance, with the same weights
(--glossy-scale 0.5's glossy part is upsampled in the interleave filter's vertical pass:
passes/gather.py InterleaveFilterUpsample)
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl

from ..gpu import compute, program, set_uniforms
from .defines import DEFINES, IMAGE_GROUP, OUT_IMAGE, OUT_IMAGE_2, OUT_IMAGE_3
from .fullscreen import bind_textures, draw_fullscreen, fullscreen_vao, groups
from .gather import FILTER_NORMAL_COS, FILTER_PLANE_TOLERANCE
from .stage import Stage, StageSpec

# A sample counts where it lies on the pixel's surface by the interleave filter's test: one
# test, so that the filter can upsample in its vertical pass (InterleaveFilterUpsample).
PLANE_TOLERANCE, NORMAL_COS = FILTER_PLANE_TOLERANCE, FILTER_NORMAL_COS


@dataclass
class HalfGBuffer:
    position: moderngl.Texture
    normal: moderngl.Texture  # w: roughness, as the G-buffer's
    depth: moderngl.Texture | None  # for the splats only
    albedo: moderngl.Texture | None = None  # a: metallic; for the glossy part only


class Downsample(Stage):
    needs = ("gbuffer",)
    makes = ("gbuffer-half",)

    def __init__(
        self,
        ctx: moderngl.Context,
        spec: StageSpec,
        width: int,
        height: int,
        albedo: bool = False,
        depth: bool = True,
        prefer_glossy: bool = False,
    ) -> None:
        super().__init__(ctx, spec)
        self.size = size = ((width + 1) // 2, (height + 1) // 2)
        self.albedo, self.depth = albedo, depth
        # --glossy-scale 0.5: each block's glossy pixel, where it has one (compute only)
        assert not (prefer_glossy and depth), "the drawn downsample takes pixel 2j"
        defines = {**DEFINES, "ALBEDO": int(albedo), "PREFER_GLOSSY": int(prefer_glossy)}
        color = [ctx.texture(size, 4, dtype=d) for d in ("f4", "f2", "f2")[: 2 + albedo]]
        for t in color:
            t.filter = (moderngl.NEAREST, moderngl.NEAREST)
        # The splats' depth test needs a depth texture, which only a draw can write. The
        # gathers need none, and a compute pass writes the rest: on the data-centre GPUs
        # a draw's raster output costs by the byte (H100, 1080p: 0.43 ms drawn).
        if depth:
            self.prog = program(ctx, "downsample.glsl", defines=defines)
            self.vao = fullscreen_vao(ctx, self.prog)
            z = ctx.depth_texture(size)
            self.fbo = ctx.framebuffer(color, z)
        else:
            self.prog, z = compute(ctx, "downsample.glsl", defines), None
        self.color = color
        self.out = HalfGBuffer(color[0], color[1], z, color[2] if albedo else None)

    def execute(self, f) -> None:
        gbuf = self.get(f, "gbuffer")
        textures = {"u_position": gbuf.position, "u_normal": gbuf.normal}
        if self.albedo:
            textures["u_albedo"] = gbuf.albedo
        if self.depth:
            textures["u_depth"] = gbuf.depth  # first: reading it may draw it (GBuffer.depth)
            self.fbo.use()
            self.ctx.enable_only(moderngl.DEPTH_TEST)
            self.ctx.depth_func = "1"  # always: write every texel's depth
            bind_textures(self.prog, textures)
            draw_fullscreen(self.vao)
            self.ctx.depth_func = "<"
            self.ctx.enable_only(moderngl.NOTHING)
        else:
            bind_textures(self.prog, textures)
            for unit, image in zip((OUT_IMAGE, OUT_IMAGE_2, OUT_IMAGE_3), self.color, strict=False):
                image.bind_to_image(unit, read=False, write=True)
            self.prog.run(*groups(self.size, IMAGE_GROUP))
            self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        self.put(f, "gbuffer-half", self.out)


class Upsample(Stage):
    needs = ("low", "gbuffer-half", "gbuffer", "camera")
    makes = ("irradiance",)

    def __init__(
        self,
        ctx: moderngl.Context,
        spec: StageSpec,
        width: int,
        height: int,
    ) -> None:
        super().__init__(ctx, spec)
        self.size = (width, height)
        self.second = len(self.makes) == 2  # UpsamplePair: low2 -> radiance as well
        defines = {**DEFINES, "SECOND": int(self.second), "OUT_FORMAT": "rgba32f",
                   "MATERIAL_CLASSES": 0}  # fmt: skip
        self.prog = compute(ctx, "upsample.glsl", defines)
        self.images = [ctx.texture(self.size, 4, dtype="f4") for _ in self.makes]

    def execute(self, f) -> None:
        half = self.get(f, "gbuffer-half")
        gbuf, camera = self.get(f, "gbuffer"), self.get(f, "camera")
        textures = {
            "u_low_irradiance": self.get(f, "low"),
            "u_low_position": half.position,
            "u_low_normal": half.normal,
            "u_position": gbuf.position,
            "u_normal": gbuf.normal,
        }
        if self.second:
            textures["u_low_second"] = self.get(f, "low2")
        bind_textures(self.prog, textures)
        set_uniforms(
            self.prog,
            {"u_eye": camera.eye, "u_plane_tolerance": PLANE_TOLERANCE, "u_normal_cos": NORMAL_COS},
        )
        for unit, image in zip((OUT_IMAGE, OUT_IMAGE_2), self.images, strict=False):
            image.bind_to_image(unit, read=False, write=True)
        self.prog.run(*groups(self.size, IMAGE_GROUP))
        self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        for role, image in zip(self.makes, self.images, strict=True):
            self.put(f, role, image)


class UpsamplePair(Upsample):
    """The irradiance and the glossy radiance, each pixel's weights computed once.
    needs: low, low2, gbuffer-half, gbuffer, camera  ->  makes: irradiance, radiance"""

    needs = ("low", "low2", "gbuffer-half", "gbuffer", "camera")
    makes = ("irradiance", "radiance")
