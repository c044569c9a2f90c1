"""Stages: the G-buffer through a visibility buffer (`--gbuffer visibility`).

A rasterizer finds only each pixel's triangle, and one compute pass rebuilds position,
normal, facet normal and albedo from the triangle (gbuffer_rebuild.glsl). Its outputs are
the full G-buffer's textures with the same conventions, so every later stage is unchanged.

- HardwareVisibility (`--raster hw`): the GPU's rasterizer writes triangle ids and texture
  colours, 8 bytes a pixel against the full G-buffer's 32 (on data-centre GPUs a render
  target costs in proportion to the bytes its fragments write, bench/raster_probe.py).
- ComputeVisibility (`--raster compute`): the compute rasterizer (passes/raster.py) writes
  ids and depths to a storage buffer, and the rebuild samples textures from the scene's
  texture array. The G-buffer's depth texture is drawn only when a later stage reads it.

needs: scene, geometry, camera  ->  makes: gbuffer (position, normal, albedo, depth)
"""

from __future__ import annotations

from collections.abc import Iterator

import moderngl

from ..gpu import compute, program, set_uniforms
from ..scene import Scene
from .defines import (
    DEFINES,
    IMAGE_GROUP,
    OUT_IMAGE,
    OUT_IMAGE_2,
    OUT_IMAGE_3,
    RASTER_TARGET_BINDING,
)
from .fullscreen import BackgroundClear, bind_textures, draw_fullscreen, fullscreen_vao, groups
from .gbuffer import GBuffer
from .geometry import SRGB8_ALPHA8, SceneGeometry
from .mesh_table import MeshTable
from .raster import ComputeRasterizer
from .stage import Stage, StageSpec, Stepped

# What the rebuild's outputs need before the stages after it read them
REBUILT = moderngl.TEXTURE_FETCH_BARRIER_BIT | moderngl.SHADER_IMAGE_ACCESS_BARRIER_BIT


class _Visibility(Stage):
    """The rebuild, shared by both rasterizers; a subclass rasterizes (HardwareVisibility
    `_raster`; ComputeVisibility in its `steps`) and names the rebuild's inputs (`_inputs`)."""

    needs = ("scene", "geometry", "camera")
    makes = ("gbuffer", "position", "normal", "albedo")
    compute_raster = 0

    def __init__(self, ctx: moderngl.Context, spec: StageSpec, width: int, height: int) -> None:
        super().__init__(ctx, spec)
        self.size = (width, height)
        self.rebuild = compute(
            ctx, "gbuffer_rebuild.glsl", {**DEFINES, "COMPUTE_RASTER": self.compute_raster}
        )
        self.out = GBuffer.allocate(ctx, self.size)
        self.table = MeshTable(ctx)

    def execute(self, f) -> None:
        scene, geometry, camera = self._frame(f)
        self._raster(scene, geometry, camera)
        self._rebuild(scene, geometry, camera)
        self.ctx.memory_barrier(REBUILT)
        self._put(f)

    def _frame(self, f) -> tuple[Scene, SceneGeometry, object]:
        """This frame's scene, geometry and camera, the mesh table written and bound."""
        scene: Scene = self.get(f, "scene")
        geometry: SceneGeometry = self.get(f, "geometry")
        self.table.bind(scene, geometry, self._layers(scene, geometry), f)
        return scene, geometry, self.get(f, "camera")

    def _rebuild(self, scene: Scene, geometry: SceneGeometry, camera) -> None:
        """The rebuild's dispatch, with everything it reads bound."""
        self.table.rebind()
        bind_textures(self.rebuild, self._inputs(scene, geometry))
        set_uniforms(
            self.rebuild,
            {
                "u_ray_matrix": camera.ray_matrix(),
                "u_eye": camera.eye,
                "u_meshes": len(scene.meshes),
            },
        )
        for unit, tex in zip((OUT_IMAGE, OUT_IMAGE_2, OUT_IMAGE_3), self._targets(), strict=True):
            tex.bind_to_image(unit, read=False, write=True)
        self.rebuild.run(*groups(self.size, IMAGE_GROUP))

    def _put(self, f) -> None:
        self.put(f, "gbuffer", self.out)
        for role in ("position", "normal", "albedo"):
            self.put(f, role, getattr(self.out, role))

    def _targets(self) -> tuple[moderngl.Texture, ...]:
        return self.out.position, self.out.normal, self.out.albedo

    def _layers(self, scene: Scene, geometry: SceneGeometry) -> list[tuple[int, int]]:
        # The rasterizer samples base colours: the array holds metallic-roughness alone.
        self.array, layers = geometry.texture_array(scene, albedo=False)
        return layers


class HardwareVisibility(_Visibility):
    def __init__(self, ctx: moderngl.Context, spec: StageSpec, width: int, height: int) -> None:
        super().__init__(ctx, spec, width, height)
        self.raster = program(ctx, "visibility.glsl", defines=DEFINES)
        self.ids = ctx.texture(self.size, 1, dtype="u4")
        self.ids.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self.texel = ctx.texture(self.size, 4, internal_format=SRGB8_ALPHA8)
        self.texel.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self.fbo = ctx.framebuffer([self.ids, self.texel], self.out.depth)
        self.background = BackgroundClear(ctx)

    def _raster(self, scene: Scene, geometry: SceneGeometry, camera) -> None:
        self.fbo.use()
        self.background.draw()  # depth 1, targets 0 (id 0 = nothing)
        self.ctx.enable_only(moderngl.DEPTH_TEST)
        self.ctx.depth_func = "<"
        bases = MeshTable.triangle_bases(scene)
        geometry.draw(
            self.raster,
            scene,
            camera.view_proj,
            per_mesh=lambda i: {"u_triangle_base": int(bases[i])},
            optional=("u_normal_matrix", "u_albedo", "u_two_sided"),  # the rebuild's
        )
        self.ctx.enable_only(moderngl.NOTHING)

    def _inputs(self, scene: Scene, geometry: SceneGeometry) -> dict:
        return {"u_ids": self.ids, "u_depth": self.out.depth, "u_texel": self.texel,
                "u_texture_array": self.array}  # fmt: skip


class ComputeVisibility(Stepped, _Visibility):
    compute_raster = 1

    def __init__(self, ctx: moderngl.Context, spec: StageSpec, width: int, height: int) -> None:
        super().__init__(ctx, spec, width, height)
        self.rasterizer = ComputeRasterizer(ctx, self.size)
        self.depth_prog = program(ctx, "raster_depth.glsl", defines=DEFINES)
        self.depth_vao = fullscreen_vao(ctx, self.depth_prog)
        self.depth_fbo = ctx.framebuffer(depth_attachment=self.out.depth)

    def _layers(self, scene: Scene, geometry: SceneGeometry) -> list[tuple[int, int]]:
        self.array, layers = geometry.texture_array(scene)
        return layers

    def steps(self, f) -> Iterator[int]:
        """The rasterizer's dispatches, then the rebuild's (Stage.steps)."""
        scene, geometry, camera = self._frame(f)
        yield from self.rasterizer.run_steps(self.table, camera.view_proj, len(scene.meshes))
        self.out.fill_depth = self._fill_depth  # the depth texture, when a stage reads it
        self._rebuild(scene, geometry, camera)
        yield REBUILT
        self._put(f)

    def _inputs(self, scene: Scene, geometry: SceneGeometry) -> dict:
        self.rasterizer.target.bind_to_storage_buffer(RASTER_TARGET_BINDING)
        return {"u_texture_array": self.array}

    def _fill_depth(self) -> None:
        """Draw the rasterizer's depths into the G-buffer's depth texture (restoring the
        framebuffer that was bound, if any; the depth test is left off: GBuffer.depth
        says to read it before setting state)."""
        before = self.ctx.fbo  # None on a fresh standalone context
        self.rasterizer.target.bind_to_storage_buffer(RASTER_TARGET_BINDING)
        set_uniforms(self.depth_prog, {"u_size": self.size})
        self.depth_fbo.use()
        self.ctx.enable_only(moderngl.DEPTH_TEST)
        self.ctx.depth_func = "1"  # always: write every pixel's depth
        draw_fullscreen(self.depth_vao)
        self.ctx.depth_func = "<"
        self.ctx.enable_only(moderngl.NOTHING)
        if before is not None:
            before.use()
