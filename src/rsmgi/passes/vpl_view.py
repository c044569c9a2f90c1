"""View stage `vpls`: each VPL drawn as a small sphere over the combined image. A view
stage runs only when its view is read, after the frame.

needs: combined, gbuffer, vpls, camera, params  ->  makes: the `vpls` view (radiance)
"""

from __future__ import annotations

import moderngl

from ..gpu import program, set_uniforms
from .defines import DEFINES
from .splat import enclosing_icosphere
from .stage import Stage, StageSpec

SHRINK = 0.015  # fraction of the light-volume radius drawn


class VplOverlay(Stage):
    needs = ("combined", "gbuffer", "vpls", "camera", "params")
    makes = ("view",)

    def __init__(self, ctx: moderngl.Context, spec: StageSpec, width: int, height: int) -> None:
        super().__init__(ctx, spec)
        self.prog = program(ctx, "vpl_view.glsl", defines=DEFINES)
        self.sphere = ctx.buffer(enclosing_icosphere(2).tobytes())
        self.vao = ctx.vertex_array(self.prog, [(self.sphere, "3f", "in_position")])
        self.vertices = len(enclosing_icosphere(2))
        self.radiance = ctx.texture((width, height), 4, dtype="f4")
        self.fbo: moderngl.Framebuffer | None = None
        self.source_fbo: moderngl.Framebuffer | None = None

    def execute(self, f) -> None:
        combined, vpls = self.get(f, "combined"), self.get(f, "vpls")
        camera, exposure = self.get(f, "camera"), self.get(f, "params").exposure
        depth = self.get(f, "gbuffer").depth  # every frame: reading it may draw it
        if self.fbo is None:  # made on first use, from the frame's textures
            # The scene's depth hides VPLs behind surfaces; it is only read (no depth
            # writes), so overlapping VPL spheres draw in buffer order.
            self.fbo = self.ctx.framebuffer([self.radiance], depth)
            self.fbo.depth_mask = False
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
        self.put(f, "view", self.radiance)
