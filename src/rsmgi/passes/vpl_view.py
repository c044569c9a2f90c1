"""Debug view `vpls`: each VPL's light volume shrunk to a small sphere over the image.

inputs: combined radiance, G-buffer depth, VPLs  ->  output: radiance with the VPLs drawn in
"""

from __future__ import annotations

import moderngl

from ..gpu import program, set_uniforms
from .defines import DEFINES
from .gbuffer import GBuffer
from .setup import CameraSetup
from .splat import enclosing_icosphere
from .vpl import VplBuffer

SHRINK = 0.015  # fraction of the light-volume radius drawn


class VplViewPass:
    def __init__(self, ctx: moderngl.Context, width: int, height: int, gbuf: GBuffer) -> None:
        self.ctx = ctx
        self.prog = program(ctx, "vpl_view.glsl", defines=DEFINES)
        self.sphere = ctx.buffer(enclosing_icosphere(2).tobytes())
        self.vao = ctx.vertex_array(self.prog, [(self.sphere, "3f", "in_position")])
        self.vertices = len(enclosing_icosphere(2))
        self.radiance = ctx.texture((width, height), 4, dtype="f4")
        # The scene's depth hides VPLs behind surfaces; it is only read (no depth writes),
        # so overlapping VPL spheres draw in buffer order.
        self.fbo = ctx.framebuffer([self.radiance], gbuf.depth)
        self.fbo.depth_mask = False
        self.source_fbo: moderngl.Framebuffer | None = None

    def execute(
        self, combined: moderngl.Texture, vpls: VplBuffer, camera: CameraSetup, exposure: float
    ) -> moderngl.Texture:
        if self.source_fbo is None:
            self.source_fbo = self.ctx.framebuffer([combined])
        self.ctx.copy_framebuffer(self.radiance, self.source_fbo)
        self.fbo.use()
        self.ctx.enable_only(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        self.ctx.depth_func = "<="
        set_uniforms(
            self.prog,
            {"u_view_proj": camera.view_proj, "u_shrink": SHRINK, "u_brightness": 1.5 / exposure},
        )
        vpls.bind()
        self.vao.render(moderngl.TRIANGLES, vertices=self.vertices, instances=vpls.count)
        self.ctx.enable_only(moderngl.NOTHING)
        return self.radiance
