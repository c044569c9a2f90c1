"""Stage: imperfect shadow maps, visibility for every VPL (of every light), every frame.

Scene points are drawn once per mesh (uniform by area, object space) and moved with the
mesh's transform each frame; every VPL splats a different random subset of them into its
own small paraboloid depth map of one atlas, and pull-push closes the holes. Two
variants: IsmStage splats with compute atomics, RasterIsmStage as GL points with MIN
blending (the same maps).

With further bounces, the maps of the generations that the previous build (`previous`)
already made are copied from its atlas, and only the new generation's are splatted.

needs: scene, vpls, [previous: the ism of the generations before the last]
  ->  makes: ism (the filled atlas, R32F distances, -1 = nothing seen)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import moderngl

from ..errors import InputError
from ..gpu import compute, max_image_size, program, set_uniforms
from ..gpu.context import is_software
from ..scene import Scene
from .defines import (
    DEFINES,
    ISM_BUILD_MAX_SIZE,
    ISM_BUILD_UNROLL,
    ISM_LOOKUP_TRIANGLES_BINDING,
    ISM_POINT_RADIUS,
    ISM_WORLD_POINTS_BINDING,
    ISM_WORLD_TRIANGLES_BINDING,
    MAX_GROUPS_X,
    OUT_IMAGE,
    OUT_IMAGE_2,
    OUT_IMAGE_3,
    OUT_IMAGE_4,
    POINT_GROUP,
    PYRAMID_GROUP,
)
from .fullscreen import bind_textures
from .occluders import LargeTriangles
from .points import SurfacePoints
from .stage import Stage, StageSpec
from .vpl import VplBuffer

SUBSET_FRACTION = 4  # each VPL splats 1/4 of the point pool
# --ism-exact cast: a hit within this (relative) of a plane lies in it (its surface, not an
# occluder: ism_build.glsl's naming, ism_lookup.glsl's `own`), unless plane_eps() says more
ISM_PLANE_EPS = 1e-3


def id_bits(triangles: int) -> int:
    """Low bits of an exact hit that hold its triangle's index (ism_build.glsl)."""
    return max(1, (triangles - 1).bit_length())


def plane_eps(triangles: int) -> float:
    """How near (relative) a hit lies to a plane to lie in it, with --ism-exact cast:
    ISM_PLANE_EPS, or twice the distance's rounding where the triangles' indices leave it
    fewer bits (24 − id_bits of mantissa: 2e-3 at the largest budget, 65536)."""
    return max(ISM_PLANE_EPS, 2.0 ** (id_bits(triangles) - 23))


@dataclass(frozen=True)
class IsmLookup:
    """How --ism-quality compares a receiver with its VPL's map (ism_lookup.glsl): lit
    where its depth is no more than the map's × (1 + bias_rel) + bias_spacings spacings.
    Texels of exact triangles: × (1 + exact_rel) + exact_radii × the scene's radius, at
    the texel's centre."""

    bias_rel: float
    bias_spacings: float
    receiver_plane: bool  # the receiver's depth at the texel's centre, not its own
    exact_rel: float = 0.02
    exact_radii: float = 1e-3
    exact_plane: bool = True
    hybrid_spacings: float | None = None  # bias_spacings where triangles are exact too
    cast_radii: float = 2e-4  # --ism-exact cast: the cast ends this far short of its ends


# `fast` (32², 65536 points) was tuned on `wall` against the leak and over-occlusion
# bounds (docs/technique.md). `fine` (64², 262144 points: texels of 3°, spacings of half
# the size) compares at the texel's centre, which frees the biases of the receiver's own
# slope: a 3 cm shelf board 4% in front of the wall it shades is resolved, and the means
# stay within 1–4% of exact visibility (bench/ism_quality.py; docs/validation.md: 4% + 2
# spacings came out at least as close as 5% + 1.5 on every scene and measure). At 32²
# the centre test reaches the board only with biases that leave junctions seen edge-on
# in a texel with a nearer surface (atrium's slab edge) 11% dark, so `fast` keeps its own.
# With exact triangles (their texels take their own test), the points stand for small
# triangles only, whose discs darkened `atrium` against Mitsuba to 0.939 0.971 1.030 at
# 3 spacings; 3.5 gives 0.952 0.980 1.039 (4: 0.966 0.990 1.048, with spheres' and wall's
# splotch shares up from 0.16% and 0.07% to 0.22% and 0.18%; docs/validation.md). Points
# alone keep 3 (at 3.5 `room` read 1.040 of exact visibility, 5.5% of it above 2×).
LOOKUPS = {
    "fast": IsmLookup(0.25, 3.0, False, hybrid_spacings=3.5),
    "fine": IsmLookup(0.04, 2.0, True),
}


@dataclass
class IsmAtlas:
    texture: moderngl.Texture  # filled depths (distance from the VPL), -1 = nothing seen
    map_size: int
    tiles_x: int
    bias_rel: float
    bias_abs: float
    receiver_plane: bool
    exact: bool = False  # some texels are exact triangles' (passes/occluders.py)
    exact_rel: float = 0.0
    exact_abs: float = 0.0
    exact_plane: bool = True
    ids: moderngl.Texture | None = None  # --ism-exact cast: each exact texel's named triangles
    triangles: moderngl.Buffer | None = None  # those triangles (passes/occluders.py)
    # --ism-exact cast: the lookups are compiled to ray cast exact texels' receivers (and
    # must bind the ids even where no texel is exact)
    cast_exact: bool = False
    cast_margin: float = 0.0  # m: the cast ends this far short of the receiver and the VPL
    plane_eps: float = ISM_PLANE_EPS  # plane_eps()

    def uniforms(self) -> dict:
        return {
            "u_ism_map_size": self.map_size,
            "u_ism_tiles_x": self.tiles_x,
            "u_ism_bias_rel": self.bias_rel,
            "u_ism_bias_abs": self.bias_abs,
            "u_ism_receiver_plane": self.receiver_plane,
            "u_ism_exact": self.exact,
            "u_ism_exact_rel": self.exact_rel,
            "u_ism_exact_abs": self.exact_abs,
            "u_ism_exact_plane": self.exact_plane,
        }

    def bind(self, prog) -> dict:
        """Set a looking-up program's uniforms and bind the depths; returns the textures
        it must bind as well."""
        set_uniforms(prog, self.uniforms())
        if not self.cast_exact:
            return {"u_ism": self.texture}
        set_uniforms(
            prog, {"u_ism_cast_margin": self.cast_margin, "u_ism_plane_eps": self.plane_eps}
        )
        self.triangles.bind_to_storage_buffer(ISM_LOOKUP_TRIANGLES_BINDING)
        return {"u_ism": self.texture, "u_ism_ids": self.ids}


def _coprime_stride(n: int) -> int:
    stride = int(n * 0.6180339887) | 1
    while math.gcd(stride, n) != 1:
        stride += 2
    return stride


# After a pass that writes the maps: the next samples them, or writes them again.
_MAPS_WRITTEN = moderngl.TEXTURE_FETCH_BARRIER_BIT | moderngl.SHADER_IMAGE_ACCESS_BARRIER_BIT

POOL_SEED = 0  # the point pool is drawn once per set of meshes, always the same way


def build_unroll(ctx: moderngl.Context) -> int:
    """Points a build thread reads before it splats any (ism_build.glsl): ISM_BUILD_UNROLL
    overlaps the reads' latency on a GPU (the H100's build 0.157 -> 0.134 ms, 2026-12-24,
    docs/benchmarks.md); llvmpipe runs a group's threads as loops on the CPU, where
    holding four points doubles the build, so it reads one at a time. The same maps."""
    return 1 if is_software(ctx) else ISM_BUILD_UNROLL


class IsmStage(Stage):
    needs = ("scene", "vpls")
    may_need = ("previous",)
    makes = ("ism", "ism-maps")
    can_fuse = True  # splat and pull-push in one dispatch (ism_build.glsl) where maps fit

    def __init__(
        self,
        ctx: moderngl.Context,
        spec: StageSpec,
        vpl_count: int,
        points: int,
        map_size: int,
        quality: str = "fast",
        triangles: int = 0,
        cast_exact: bool = False,
    ) -> None:
        super().__init__(ctx, spec)
        self.points, self.map_size, self.cast_exact = points, map_size, cast_exact
        self.lookup = LOOKUPS[quality]
        self.tiles_x = math.ceil(math.sqrt(vpl_count))
        tiles_y = math.ceil(vpl_count / self.tiles_x)
        size = (self.tiles_x * map_size, tiles_y * map_size)
        limit = max_image_size(ctx)
        if max(size) > limit:
            raise InputError(
                f"--ism-size: {vpl_count} maps of {map_size}² need a {size[0]}×{size[1]} atlas, "
                f"above this GL's limit of {limit}; use a smaller --ism-size or fewer --vpls"
            )
        self.levels = int(math.log2(map_size)) + 1
        self.depth = ctx.texture(size, 1, dtype="f4")
        self.depth.build_mipmaps(0, self.levels - 1)
        self.depth.filter = (moderngl.NEAREST_MIPMAP_NEAREST, moderngl.NEAREST)
        # stored in the order of the stride, so that each VPL's subset is contiguous
        self.pool = SurfacePoints(ctx, points, POOL_SEED, stride=_coprime_stride(points))
        self.prog_splat = compute(ctx, "ism_splat.glsl", DEFINES)
        self.prog_pull = compute(ctx, "ism_pullpush.glsl", DEFINES)
        # Maps up to ISM_BUILD_MAX_SIZE are built in shared memory by one work group per
        # VPL; larger ones (and the raster splat) by the multi-pass build.
        self.fused = self.can_fuse and map_size <= ISM_BUILD_MAX_SIZE
        if self.fused:
            self.prog_build = compute(
                ctx,
                "ism_build.glsl",
                {
                    **DEFINES,
                    "ISM_BUILD_SIZE": map_size,
                    "ISM_BUILD_UNROLL": build_unroll(ctx),
                    "ISM_CAST": int(cast_exact),
                },
            )
        else:  # the multi-pass build splats into this, then pull-pushes into `depth`
            self.atlas = ctx.texture(size, 1, dtype="u4")
        # the triangles each exact texel names (the fused build's, with --ism-exact cast)
        self.ids = ctx.texture(size if self.fused and cast_exact else (1, 1), 4, dtype="u4")
        self.ids.filter = (moderngl.NEAREST, moderngl.NEAREST)
        # Only the fused build draws exact triangles (the others splat points only).
        self.triangles = LargeTriangles(ctx, triangles if self.fused else 0)
        self.bias_abs = self.point_radius = self.exact_abs = 0.0
        self.per_vpl = 0  # points each VPL splats (_sample)

    def _sample(self, scene: Scene) -> None:
        """Choose the exact triangles and draw the point pool over the rest, once for this
        set of meshes, and size the splats for them."""
        # The same meshes: the pool is theirs too, unless its draw failed after theirs.
        if not self.triangles.sample(scene) and self.pool.current(scene):
            return
        total = sum(m.world_area() for m in scene.meshes)
        area = sum(self.triangles.remaining) if self.triangles.count else total
        # --ism-points is a density: the pool lies on the other triangles only, and a VPL
        # splats their share of its quarter, spaced as far apart as over the whole scene.
        share = area / total if total > 0 else 1.0
        self.per_vpl = round(self.points / SUBSET_FRACTION * share) if share > 1e-6 else 0
        self.pool.sample(scene, self.triangles if self.per_vpl else None)
        # A VPL's subset spaces its points about this far apart on every surface.
        spacing = math.sqrt(total / (self.points / SUBSET_FRACTION))
        self.point_radius = ISM_POINT_RADIUS * spacing  # discs that overlap their neighbours
        lookup = self.lookup
        hybrid = self.triangles.count > 0 and lookup.hybrid_spacings is not None
        self.bias_abs = (lookup.hybrid_spacings if hybrid else lookup.bias_spacings) * spacing

    def execute(self, f) -> None:
        scene: Scene = self.get(f, "scene")
        vpls: VplBuffer = self.get(f, "vpls")
        self._sample(scene)
        # the exact texels' bias and the rays' offset follow the scene's size as it moves
        self.exact_abs = self.lookup.exact_radii * f.sphere[1]
        self.pool.move(scene)  # 1. points to world space, with this frame's transforms
        self.triangles.move(scene)
        # 2. splat: each VPL its own subset of the pool
        per_vpl = self.per_vpl
        uniforms = {
            "u_pool": self.points,
            "u_per_vpl": per_vpl,
            "u_map_size": self.map_size,
            "u_tiles_x": self.tiles_x,
            "u_point_radius": self.point_radius,
            "u_atlas_size": tuple(float(v) for v in self.depth.size),
        }
        vpls.bind()
        self.pool.world.bind_to_storage_buffer(ISM_WORLD_POINTS_BINDING)
        if self.fused:
            self.triangles.world.bind_to_storage_buffer(ISM_WORLD_TRIANGLES_BINDING)
            count = self.triangles.count
            exact = {
                "u_triangles": count,
                "u_ray_offset": 0.5 * self.exact_abs,
            }
            if self.cast_exact:  # the same maps for any count
                budget = self.triangles.budget
                exact |= {"u_id_bits": id_bits(budget), "u_plane_eps": plane_eps(budget)}
            self._build({**uniforms, **exact, **self._reuse(f, vpls)}, vpls.count)
        else:
            self._splat(uniforms, per_vpl, vpls.count)
            self._pull_push()  # 3. pull-push
        lookup = self.lookup
        atlas = IsmAtlas(self.depth, self.map_size, self.tiles_x,
                         lookup.bias_rel, self.bias_abs, lookup.receiver_plane,
                         self.triangles.count > 0, lookup.exact_rel, self.exact_abs,
                         lookup.exact_plane, self.ids, self.triangles.world,
                         self.cast_exact, lookup.cast_radii * f.sphere[1],
                         plane_eps(self.triangles.budget))  # fmt: skip
        self.put(f, "ism", atlas)
        self.put(f, "ism-maps", self.depth)

    def _reuse(self, f, vpls: VplBuffer) -> dict:
        """Which maps the previous build made (the fused build copies them): in each
        interleaving subset, the VPLs before the last generation's (passes/bounce.py)."""
        per = max(vpls.count // (vpls.k * vpls.k), 1)
        if not self.has("previous"):  # its own atlas is bound there, and never read
            self.depth.bind_to_image(OUT_IMAGE_2, read=True, write=False)
            self.ids.bind_to_image(OUT_IMAGE_4, read=True, write=False)
            return {"u_subset_per": per, "u_reuse_per": 0, "u_reuse_tiles_x": 1}
        previous: IsmAtlas = self.get(f, "previous")
        previous.texture.bind_to_image(OUT_IMAGE_2, read=True, write=False)
        previous.ids.bind_to_image(OUT_IMAGE_4, read=True, write=False)
        reuse = per - vpls.generations[-1]
        return {"u_subset_per": per, "u_reuse_per": reuse, "u_reuse_tiles_x": previous.tiles_x}

    def _build(self, uniforms: dict, count: int) -> None:
        """Splat and pull-push, one work group per VPL (ism_build.glsl)."""
        set_uniforms(self.prog_build, uniforms, optional=("u_atlas_size", "u_map_size"))
        self.depth.bind_to_image(OUT_IMAGE, read=False, write=True)
        self.ids.bind_to_image(OUT_IMAGE_3, read=False, write=True)
        for first in range(0, count, MAX_GROUPS_X):
            set_uniforms(self.prog_build, {"u_first_vpl": first})
            self.prog_build.run(min(MAX_GROUPS_X, count - first))
        self.ctx.memory_barrier(_MAPS_WRITTEN)

    def _splat(self, uniforms: dict, per_vpl: int, count: int) -> None:
        self._run_stage(3, 0)  # all bits set = empty (binds images only)
        set_uniforms(self.prog_splat, uniforms, optional=("u_atlas_size",))
        self.atlas.bind_to_image(OUT_IMAGE, read=True, write=True)
        # One row of work groups per VPL, at most 65535 rows (GL's minimum limit) a go.
        for first in range(0, count, MAX_GROUPS_X):
            set_uniforms(self.prog_splat, {"u_first_vpl": first})
            self.prog_splat.run(
                (per_vpl + POINT_GROUP - 1) // POINT_GROUP, min(MAX_GROUPS_X, count - first)
            )
        self.ctx.memory_barrier(moderngl.SHADER_IMAGE_ACCESS_BARRIER_BIT)

    def _pull_push(self) -> None:
        self._run_stage(0, 0)
        self._pull_push_levels()

    def _pull_push_levels(self) -> None:
        for level in range(1, self.levels):
            self._run_stage(1, level)
        for level in range(self.levels - 2, -1, -1):
            self._run_stage(2, level)

    def _run_stage(self, stage: int, level: int, target=None, bind: bool = True) -> None:
        w, h = self.depth.size
        n = (max(w >> level, 1), max(h >> level, 1))
        set_uniforms(self.prog_pull, {"u_stage": stage, "u_level": level})
        if bind:
            bind_textures(self.prog_pull, {"u_pyramid": self.depth}, optional=("u_pyramid",))
        (target or self.depth).bind_to_image(OUT_IMAGE, read=True, write=True, level=level)
        self.atlas.bind_to_image(OUT_IMAGE_2, read=True, write=True)
        g = PYRAMID_GROUP
        self.prog_pull.run((n[0] + g - 1) // g, (n[1] + g - 1) // g)
        self.ctx.memory_barrier(_MAPS_WRITTEN)


class RasterIsmStage(IsmStage):
    """The same splats as GL points with MIN blending into an R32F atlas."""

    can_fuse = False

    def __init__(self, ctx: moderngl.Context, spec: StageSpec, **options) -> None:
        super().__init__(ctx, spec, **options)
        self.raster_atlas = ctx.texture(self.depth.size, 1, dtype="f4")
        self.raster_atlas.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self.raster_fbo = ctx.framebuffer([self.raster_atlas])
        self.prog_raster = program(ctx, "ism_splat_raster.glsl", defines=DEFINES)
        self.raster_vao = ctx.vertex_array(self.prog_raster, [])

    def _splat(self, uniforms: dict, per_vpl: int, count: int) -> None:
        ctx = self.ctx
        self._run_stage(4, 0, target=self.raster_atlas)  # 1e30 = empty
        self.raster_fbo.use()
        ctx.enable_only(moderngl.BLEND | moderngl.PROGRAM_POINT_SIZE)
        ctx.blend_func = moderngl.ONE, moderngl.ONE
        ctx.blend_equation = moderngl.MIN
        set_uniforms(self.prog_raster, uniforms, optional=("u_pool", "u_per_vpl"))
        self.raster_vao.render(moderngl.POINTS, vertices=per_vpl, instances=count)
        ctx.blend_equation = moderngl.FUNC_ADD
        ctx.enable_only(moderngl.NOTHING)
        ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)

    def _pull_push(self) -> None:
        bind_textures(
            self.prog_pull, {"u_pyramid": self.depth, "u_raster_atlas": self.raster_atlas}
        )
        self._run_stage(5, 0, bind=False)
        self._pull_push_levels()
