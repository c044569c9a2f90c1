"""Pass 1, the reflective shadow map.

inputs: scene geometry, light  ->  outputs: position (xyz, light distance), normal, flux, depth
"""

from __future__ import annotations

from dataclasses import dataclass

import moderngl

from ..gpu import program, set_uniforms
from ..scene import Scene
from .defines import DEFINES
from .fullscreen import BackgroundClear
from .geometry import SceneGeometry
from .setup import LightSetup


@dataclass
class RsmOutputs:
    position: moderngl.Texture
    normal: moderngl.Texture
    flux: moderngl.Texture
    depth: moderngl.Texture


class RsmPass:
    def __init__(self, ctx: moderngl.Context, size: int) -> None:
        self.ctx = ctx
        self.prog = program(ctx, "rsm.glsl", defines=DEFINES)
        tex = [ctx.texture((size, size), 4, dtype="f4") for _ in range(3)]
        for t in tex:
            t.filter = (moderngl.NEAREST, moderngl.NEAREST)
            t.repeat_x = t.repeat_y = False  # the shadow filter clamps at the edges
        depth = ctx.depth_texture((size, size))
        self.out = RsmOutputs(*tex, depth)
        self.background = BackgroundClear(ctx)
        self.fbo = ctx.framebuffer(tex, depth)

    def execute(self, geometry: SceneGeometry, scene: Scene, light: LightSetup) -> RsmOutputs:
        self.fbo.use()
        self.background.draw()  # depth 1, targets 0
        self.ctx.enable_only(moderngl.DEPTH_TEST)  # both faces: every surface blocks light
        self.ctx.depth_func = "<"
        set_uniforms(self.prog, light.uniforms())
        geometry.draw(self.prog, scene, light.view_proj)
        return self.out
