"""Stages: indirect light by splatting one light volume per VPL (additive blending).

SphereSplat (`splat`: instanced low-poly spheres) and QuadSplat (`splat-gs`: points
expanded to bounding quads by a geometry shader).

needs: gbuffer (or its half-resolution copy), vpls, camera, [ism]  ->  makes: irradiance
"""

from __future__ import annotations

from functools import lru_cache

import moderngl
import numpy as np

from ..gpu import program, set_uniforms
from .defines import DEFINES
from .fullscreen import BackgroundClear, bind_textures
from .stage import Stage, StageSpec


@lru_cache(maxsize=4)
def enclosing_icosphere(subdivisions: int = 1) -> np.ndarray:
    """Triangles (T*3, 3) of an icosphere scaled so that it contains the unit sphere.

    A polyhedron inscribed in the sphere would miss the caps between its faces; scaling by
    1/(distance of the nearest face plane) makes every face plane tangent or outside.
    """
    t = (1 + 5**0.5) / 2
    v = [
        (-1, t, 0),
        (1, t, 0),
        (-1, -t, 0),
        (1, -t, 0),
        (0, -1, t),
        (0, 1, t),
        (0, -1, -t),
        (0, 1, -t),
        (t, 0, -1),
        (t, 0, 1),
        (-t, 0, -1),
        (-t, 0, 1),
    ]
    f = [
        (0, 11, 5),
        (0, 5, 1),
        (0, 1, 7),
        (0, 7, 10),
        (0, 10, 11),
        (1, 5, 9),
        (5, 11, 4),
        (11, 10, 2),
        (10, 7, 6),
        (7, 1, 8),
        (3, 9, 4),
        (3, 4, 2),
        (3, 2, 6),
        (3, 6, 8),
        (3, 8, 9),
        (4, 9, 5),
        (2, 4, 11),
        (6, 2, 10),
        (8, 6, 7),
        (9, 8, 1),
    ]
    tris = np.array([[v[i] for i in face] for face in f], np.float64)
    tris /= np.linalg.norm(tris, axis=-1, keepdims=True)
    for _ in range(subdivisions):
        a, b, c = tris[:, 0], tris[:, 1], tris[:, 2]
        ab, bc, ca = (x / np.linalg.norm(x, axis=-1, keepdims=True) for x in (a + b, b + c, c + a))
        tris = np.concatenate(
            [np.stack(s, 1) for s in ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))]
        )
    normal = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    outward = (normal * tris.mean(1)).sum(-1) > 0
    tris[~outward] = tris[~outward][:, ::-1]  # counter-clockwise seen from outside
    normal = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    normal /= np.linalg.norm(normal, axis=-1, keepdims=True)
    inradius = (normal * tris[:, 0]).sum(-1).min()
    return (tris / inradius).reshape(-1, 3).astype(np.float32)


class SphereSplat(Stage):
    needs = ("gbuffer", "vpls", "camera")
    may_need = ("ism",)
    makes = ("irradiance",)

    def __init__(self, ctx: moderngl.Context, spec: StageSpec, width: int, height: int) -> None:
        super().__init__(ctx, spec)
        self.irradiance = ctx.texture((width, height), 4, dtype="f4")
        self.background = BackgroundClear(ctx)
        self.fbo: moderngl.Framebuffer | None = None
        self._depth_glo = None
        self._build_program({**DEFINES, **self.ism_defines()})

    def _build_program(self, defines: dict) -> None:
        self.prog = program(self.ctx, "splat.glsl", defines=defines)
        self.sphere = self.ctx.buffer(enclosing_icosphere().tobytes())
        self.vao = self.ctx.vertex_array(self.prog, [(self.sphere, "3f", "in_position")])
        self.sphere_vertices = len(enclosing_icosphere())

    def _draw(self, count: int) -> None:
        self.vao.render(moderngl.TRIANGLES, vertices=self.sphere_vertices, instances=count)

    def _framebuffer(self, depth: moderngl.Texture) -> moderngl.Framebuffer:
        # The G-buffer's depth (at the indirect resolution) is attached read-only for the
        # depth-bounds test; the depth mask also keeps the clear from wiping it. Made once.
        if self._depth_glo != depth.glo:
            if self.fbo is not None:
                self.fbo.release()
            self.fbo = self.ctx.framebuffer([self.irradiance], depth)
            self.fbo.depth_mask = False
            self._depth_glo = depth.glo
        return self.fbo

    def execute(self, f) -> None:
        gbuf, vpls, camera = self.get(f, "gbuffer"), self.get(f, "vpls"), self.get(f, "camera")
        self._framebuffer(gbuf.depth).use()
        self.background.draw()  # zero the accumulation buffer (depth is write-masked)
        ctx = self.ctx
        cull = 0 if self.quads else moderngl.CULL_FACE  # quads face the camera
        ctx.enable_only(moderngl.DEPTH_TEST | moderngl.BLEND | cull)
        ctx.depth_func = ">="
        ctx.cull_face = "front"
        ctx.blend_func = moderngl.ONE, moderngl.ONE
        ctx.blend_equation = moderngl.FUNC_ADD
        set_uniforms(
            self.prog,
            {
                "u_view_proj": camera.view_proj,
                "u_view": camera.view,
                "u_proj": camera.proj,
                "u_near": camera.near,
                "u_clamp2": f.clamp2,
                "u_clamp_cap2": f.clamp_cap2,
            },
            optional=("u_view", "u_proj", "u_near", "u_view_proj"),  # spheres vs quads
        )
        textures = {"u_position": gbuf.position, "u_normal": gbuf.normal}
        if self.has("ism"):
            ism = self.get(f, "ism")
            textures.update(ism.bind(self.prog))
        bind_textures(self.prog, textures)
        vpls.bind()
        self._draw(vpls.count)
        ctx.cull_face = "back"
        ctx.enable_only(moderngl.NOTHING)
        self.put(f, "irradiance", self.irradiance)

    quads = False


class QuadSplat(SphereSplat):
    """Points expanded to screen-space bounding quads by a geometry shader."""

    quads = True

    def _build_program(self, defines: dict) -> None:
        self.prog = program(self.ctx, "splat_gs.glsl", ("vertex", "geometry", "fragment"), defines)
        self.vao = self.ctx.vertex_array(self.prog, [])

    def _draw(self, count: int) -> None:
        self.vao.render(moderngl.POINTS, vertices=count)
