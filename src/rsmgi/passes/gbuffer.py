"""Stage: the G-buffer from the camera.

needs: scene, geometry, camera  ->  makes: gbuffer (position, normal, albedo, depth)
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import moderngl

from ..gpu import program
from .defines import DEFINES
from .fullscreen import BackgroundClear
from .stage import Stage, StageSpec


@dataclass
class GBuffer:
    position: moderngl.Texture  # RGBA32F: world position, w = 1 where a surface is
    normal: moderngl.Texture  # RGBA16F: world normal facing the camera's side
    albedo: moderngl.Texture  # RGBA16F: linear albedo, 0 on one-sided back faces
    depth_texture: moderngl.Texture
    # Set by a G-buffer that makes its depth texture only when a stage reads it (the
    # compute rasterizer's): called once, by the first read of `depth` in the frame.
    fill_depth: Callable[[], None] | None = None

    @property
    def depth(self) -> moderngl.Texture:
        """The depth texture. Read it before setting GL state for a draw: filling it
        draws (and restores the bound framebuffer)."""
        if self.fill_depth is not None:
            fill, self.fill_depth = self.fill_depth, None
            fill()
        return self.depth_texture

    @classmethod
    def allocate(cls, ctx: moderngl.Context, size: tuple[int, int]) -> GBuffer:
        """The textures, point-sampled, the depth readable as plain depth (the
        half-resolution downsample reads it)."""
        color = [ctx.texture(size, 4, dtype=d) for d in ("f4", "f2", "f2")]
        for t in color:
            t.filter = (moderngl.NEAREST, moderngl.NEAREST)
        depth = ctx.depth_texture(size)
        depth.compare_func = ""
        return cls(*color, depth)


class GBufferStage(Stage):
    needs = ("scene", "geometry", "camera")
    makes = ("gbuffer", "position", "normal", "albedo")

    def __init__(self, ctx: moderngl.Context, spec: StageSpec, width: int, height: int) -> None:
        super().__init__(ctx, spec)
        self.prog = program(ctx, "gbuffer.glsl", defines=DEFINES)
        self.out = GBuffer.allocate(ctx, (width, height))
        self.background = BackgroundClear(ctx)
        o = self.out
        self.fbo = ctx.framebuffer([o.position, o.normal, o.albedo], o.depth)

    def execute(self, f) -> None:
        self.fbo.use()
        self.background.draw()  # depth 1, targets 0
        self.ctx.enable_only(moderngl.DEPTH_TEST)
        self.ctx.depth_func = "<"
        self.get(f, "geometry").draw(
            self.prog, self.get(f, "scene"), self.get(f, "camera").view_proj
        )
        self.put(f, "gbuffer", self.out)
        for role in ("position", "normal", "albedo"):
            self.put(f, role, getattr(self.out, role))
