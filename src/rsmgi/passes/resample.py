"""`--indirect-scale 0.5`: indirect light at half resolution.

downsample: G-buffer -> half-res position, normal, depth (point-sampled, never averaged)
upsample:   half-res irradiance + both G-buffers -> full-res irradiance, depth/normal aware
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl

from ..gpu import compute, program, set_uniforms
from .defines import DEFINES
from .fullscreen import bind_textures, draw_fullscreen, fullscreen_vao
from .gbuffer import GBuffer
from .setup import CameraSetup

PLANE_TOLERANCE = 0.02
NORMAL_COS = 0.9


@dataclass
class HalfGBuffer:
    position: moderngl.Texture
    normal: moderngl.Texture
    depth: moderngl.Texture


class DownsamplePass:
    def __init__(self, ctx: moderngl.Context, width: int, height: int) -> None:
        self.ctx = ctx
        size = ((width + 1) // 2, (height + 1) // 2)
        self.prog = program(ctx, "downsample.glsl", defines=DEFINES)
        self.vao = fullscreen_vao(ctx, self.prog)
        color = [ctx.texture(size, 4, dtype=d) for d in ("f4", "f2")]
        for t in color:
            t.filter = (moderngl.NEAREST, moderngl.NEAREST)
        depth = ctx.depth_texture(size)
        self.out = HalfGBuffer(*color, depth)
        self.fbo = ctx.framebuffer(color, depth)

    def execute(self, gbuf: GBuffer) -> HalfGBuffer:
        self.fbo.use()
        self.ctx.enable_only(moderngl.DEPTH_TEST)
        self.ctx.depth_func = "1"  # always: write every texel's depth
        bind_textures(
            self.prog, {"u_position": gbuf.position, "u_normal": gbuf.normal, "u_depth": gbuf.depth}
        )
        draw_fullscreen(self.vao)
        self.ctx.depth_func = "<"
        self.ctx.enable_only(moderngl.NOTHING)
        return self.out


class UpsamplePass:
    def __init__(self, ctx: moderngl.Context, width: int, height: int) -> None:
        self.ctx = ctx
        self.size = (width, height)
        self.prog = compute(ctx, "upsample.glsl", DEFINES)
        self.irradiance = ctx.texture(self.size, 4, dtype="f4")

    def execute(
        self, low: moderngl.Texture, half: HalfGBuffer, gbuf: GBuffer, camera: CameraSetup
    ) -> moderngl.Texture:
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
        self.irradiance.bind_to_image(0, read=False, write=True)
        w, h = self.size
        self.prog.run((w + 15) // 16, (h + 15) // 16)
        self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        return self.irradiance
