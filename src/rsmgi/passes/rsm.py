"""Stage: the reflective shadow maps of every light, as square tiles of one atlas (a light
has one view, a point light six). Each light kind's program is its GLSL module
(shaders/lights/) followed by rsm.glsl.

needs: scene, geometry, lights  ->  makes: rsm (the atlas: position + distance, normal,
flux, depth; with `glossy`, incident power and direction, and the lobe), rsm-position,
rsm-normal, rsm-flux
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import moderngl

from ..errors import InputError
from ..gpu import compute, max_image_size, program, set_uniforms
from ..gpu.allocation import guard
from ..gpu.resources import release_all
from ..lights import LightKind, LightsSetup
from .defines import (
    DEFINES,
    IMAGE_GROUP,
    OUT_IMAGE,
    OUT_IMAGE_2,
    OUT_IMAGE_3,
    OUT_IMAGE_4,
    OUT_IMAGE_5,
    RASTER_MAX_VIEWS,
    RASTER_TARGET_BINDING,
)
from .fullscreen import BackgroundClear, groups
from .mesh_table import MeshTable
from .raster import ComputeRasterizer, per_view
from .stage import Stage, StageSpec, Stepped


@dataclass
class RsmAtlas:
    position: moderngl.Texture  # xyz world, w = the light's distance (shadows compare it)
    normal: moderngl.Texture  # xyz, w = 1 where a surface was seen
    flux: moderngl.Texture  # rgb watts reflected by each texel
    depth: moderngl.Texture
    size: int  # side of the atlas in texels
    # With glossy materials (rsm.glsl): rgb watts arriving, a = toward the light; and
    # x = the packed lobe (brdf.glsl pack_lobe). None without.
    incident: moderngl.Texture | None = None
    lobe: moderngl.Texture | None = None

    @property
    def targets(self) -> list[moderngl.Texture]:
        return [self.position, self.normal, self.flux, *self.glossy_targets]

    @property
    def glossy_targets(self) -> list[moderngl.Texture]:
        return [t for t in (self.incident, self.lobe) if t is not None]


class RsmStage(Stage):
    needs = ("scene", "geometry", "lights")
    makes = ("rsm", "rsm-position", "rsm-normal", "rsm-flux")

    def __init__(
        self,
        ctx: moderngl.Context,
        spec: StageSpec,
        rsm_size: int,
        kinds: tuple[LightKind, ...],
        glossy: bool = False,
    ) -> None:
        super().__init__(ctx, spec)
        self.rsm_size, self.glossy = rsm_size, glossy
        defines = {**DEFINES, "GLOSSY": int(glossy)}
        self.progs = {
            kind: program(ctx, (kind.module, "rsm.glsl"), defines=defines) for kind in kinds
        }
        self.background = BackgroundClear(ctx)
        self.atlas: RsmAtlas | None = None
        self.fbo: moderngl.Framebuffer | None = None
        # One view; more light views grow it once, on the first frame that has them (a
        # lazy allocation, like a few others on a stage's first frame: none per frame).
        self._allocate(rsm_size)

    def _allocate(self, size: int) -> None:
        """A new atlas of `size`²; the old one is released only once the new one exists, so
        a refused allocation leaves the renderer as it was."""
        made: list = []
        with guard(self.ctx, "--rsm-size", f"{size}² atlas ({size // self.rsm_size}² tiles)"):
            try:
                made = [self.ctx.texture((size, size), 4, dtype="f4") for _ in range(3)]
                made.append(self.ctx.depth_texture((size, size)))
                if self.glossy:
                    made.append(self.ctx.texture((size, size), 4, dtype="f4"))
                    made.append(self.ctx.texture((size, size), 1, dtype="f4"))
                atlas = RsmAtlas(*made[:4], size, *made[4:])
                fbo = self.ctx.framebuffer(atlas.targets, atlas.depth)
            except BaseException:
                release_all(made)
                raise
        for t in atlas.targets:
            t.filter = (moderngl.NEAREST, moderngl.NEAREST)
            t.repeat_x = t.repeat_y = False
        release_all(self.atlas, self.fbo)
        self.atlas = atlas
        self.fbo = fbo

    def _fit(self, lights: LightsSetup) -> None:
        """Grow the atlas (never shrink it: scenes that alternate light counts would
        reallocate every frame); the tiles in use always start at its origin."""
        size = lights.atlas_size
        if size <= self.atlas.size:
            return
        limit = max_image_size(self.ctx)
        if size > limit:
            raise InputError(
                f"--rsm-size: {lights.views} light views of {self.rsm_size}² need a "
                f"{size}² RSM atlas, above this GL's limit of {limit}; use a smaller "
                "--rsm-size or fewer lights"
            )
        self._allocate(size)

    def execute(self, f) -> None:
        lights: LightsSetup = self.get(f, "lights")
        scene, geometry = self.get(f, "scene"), self.get(f, "geometry")
        self._fit(lights)
        ctx, s = self.ctx, self.rsm_size
        self.fbo.use()
        self.fbo.scissor = None
        self.fbo.viewport = (0, 0, self.atlas.size, self.atlas.size)
        self.background.draw()  # depth 1, targets 0: empty tiles reflect nothing
        ctx.enable_only(moderngl.DEPTH_TEST)  # both faces: every surface blocks light
        ctx.depth_func = "<"
        for light in lights.lights:
            prog = self.progs[light.kind]
            set_uniforms(prog, light.uniforms, optional=True)  # not every kind reads each
            # A directional light's texels all carry the same power: it reads no tile.
            tile_uniforms = ("u_tile", "u_tile_size")
            set_uniforms(prog, {"u_tile_size": float(s)}, optional=tile_uniforms)
            for v, view_proj in enumerate(light.views):
                x, y = lights.tile_origin(light.first_tile + v)
                self.fbo.viewport = self.fbo.scissor = (x, y, s, s)
                set_uniforms(prog, {"u_tile": (float(x), float(y))}, optional=tile_uniforms)
                geometry.draw(prog, scene, view_proj)
        self.fbo.scissor = None
        self._put(f)

    def _put(self, f) -> None:
        a = self.atlas
        self.put(f, "rsm", a)
        for role, tex in (
            ("rsm-position", a.position),
            ("rsm-normal", a.normal),
            ("rsm-flux", a.flux),
        ):
            self.put(f, role, tex)


class ComputeRsmStage(Stepped, RsmStage):
    """The RSM through the compute rasterizer (`--raster compute`): each view into its
    atlas tile of one target, then each light's texels rebuilt in compute by its module
    (rsm_rebuild.glsl). Same outputs as RsmStage; light kinds with their own projection
    (LIGHT_CLIP: the paraboloid point light) are not supported (the factory keeps
    RsmStage for them)."""

    def __init__(
        self,
        ctx: moderngl.Context,
        spec: StageSpec,
        rsm_size: int,
        kinds: tuple[LightKind, ...],
        glossy: bool = False,
    ) -> None:
        Stage.__init__(self, ctx, spec)
        self.rsm_size, self.glossy = rsm_size, glossy
        defines = {**DEFINES, "GLOSSY": int(glossy)}
        self.progs = {
            kind: compute(ctx, (kind.module, "rsm_rebuild.glsl"), defines) for kind in kinds
        }
        self.atlas: RsmAtlas | None = None
        self.fbo = None
        self.table = MeshTable(ctx)
        self.rasterizer: ComputeRasterizer | None = None
        self._allocate(rsm_size)

    def _allocate(self, size: int) -> None:
        super()._allocate(size)
        release_all(self.rasterizer)
        self.rasterizer = ComputeRasterizer(self.ctx, (size, size))
        self._empty: set[tuple[int, int]] = set()  # tile origins known to hold nothing

    def _rebuild(self, views: list, meshes: int) -> None:
        """Rebuild the tiles of `views` (one light's) in one dispatch."""
        light, s = views[0][0], self.rsm_size
        prog = self.progs[light.kind]
        set_uniforms(prog, light.uniforms, optional=True)  # not every kind reads each
        set_uniforms(prog, {"u_view_projs": per_view([v[2] for v in views], (4, 4)),
                            "u_tiles": per_view([v[3] for v in views], (2,)),
                            "u_tile_size": float(s), "u_meshes": meshes,
                            "u_texture_array": 0})  # fmt: skip
        prog.run(*groups((s, s), IMAGE_GROUP), len(views))

    def steps(self, f) -> Iterator[int]:
        """The rasterizer's dispatches, then the rebuilds' (Stage.steps)."""
        lights: LightsSetup = self.get(f, "lights")
        scene, geometry = self.get(f, "scene"), self.get(f, "geometry")
        self._fit(lights)
        array, layers = geometry.texture_array(scene)
        self.table.bind(scene, geometry, layers, f)
        s, meshes = self.rsm_size, len(scene.meshes)
        yield from self.rasterizer.clear_steps()
        views = [
            (light, v, view_proj, lights.tile_origin(light.first_tile + v))
            for light in lights.lights
            for v, view_proj in enumerate(light.views)
        ]
        # Every view in one set of dispatches, each into its tile.
        yield from self.rasterizer.draw_steps(self.table, [v[2] for v in views], meshes,
                                              [v[3] for v in views], (s, s))  # fmt: skip
        self.table.rebind()
        a = self.atlas
        self.rasterizer.target.bind_to_storage_buffer(RASTER_TARGET_BINDING)
        units = (OUT_IMAGE, OUT_IMAGE_2, OUT_IMAGE_3, OUT_IMAGE_4, OUT_IMAGE_5)
        for unit, tex in zip(units, a.targets, strict=False):
            tex.bind_to_image(unit, read=False, write=True)
        array.use(0)
        # Tiles that no view draws this frame (fewer lights than the atlas has room for):
        # rebuilt from the cleared target, they hold nothing, as after the raster RSM's
        # clear of the whole atlas. Once: an idle tile stays empty until a view uses it.
        used = {origin for *_, origin in views}
        side = self.atlas.size // s
        idle = [(tx * s, ty * s) for ty in range(side) for tx in range(side)]
        idle = [o for o in idle if o not in used]
        first = lights.lights[0]
        views += [(first, 0, first.views[0], o) for o in idle if o not in self._empty]
        self._empty = set(idle)
        by_light: dict[int, list] = {}  # a dispatch per light: its views along z
        for view in views:
            by_light.setdefault(id(view[0]), []).append(view)
        for group in by_light.values():
            for first_view in range(0, len(group), RASTER_MAX_VIEWS):
                self._rebuild(group[first_view : first_view + RASTER_MAX_VIEWS], meshes)
        yield moderngl.TEXTURE_FETCH_BARRIER_BIT | moderngl.SHADER_IMAGE_ACCESS_BARRIER_BIT
        self._put(f)
