"""Stages: indirect light by gathering in compute shaders.

TiledGather: every pixel sums every VPL (the reference for the other modes).
InterleavedGather: each pixel of a K×K block sums a 1/K² subset of the VPLs, followed by
InterleaveFilter, a geometry-aware separable tent over (2K−1)² pixels.
With an `ism` input, every VPL–pixel pair is multiplied by the VPL's visibility.

needs: gbuffer (or its half-resolution copy), vpls, [ism]  ->  makes: irradiance (W/m²)
"""

from __future__ import annotations

import os

import moderngl

from ..errors import InputError
from ..gpu import compute, set_uniforms
from . import compact
from .defines import DEFINES, FILTER_LONG, FILTER_SHORT, MAX_GROUPS_X, OUT_IMAGE, OUT_IMAGE_2
from .fullscreen import bind_textures
from .stage import Stage, StageSpec


def tile_override(variable: str) -> tuple[int, int, int] | None:
    """A work-group shape "x,y,pixels" from the environment, for tuning. tile_box.glsl's
    tree reduction needs x·y a power of two: another shape would shrink the tile's box,
    and the cull would then drop VPLs that light it."""
    text = os.environ.get(variable)
    if not text:
        return None
    tile = tuple(int(v) for v in text.split(","))
    threads = tile[0] * tile[1] if len(tile) == 3 else 0
    if threads <= 0 or threads & (threads - 1) or tile[2] < 1:
        raise ValueError(f"{variable}={text}: want x,y,pixels with x·y a power of two")
    return tile


# Work-group shape: TILE_X × TILE_Y threads, PIXELS pixels each (a column of PIXELS rows),
# per variant, as measured fastest on an H100 (docs/benchmarks.md). RSMGI_GATHER_TILE=
# "x,y,p" overrides both for tuning (bench/sweep.py --tiles, bench/gather_tiles.sh).
_TILE_OVERRIDE = tile_override("RSMGI_GATHER_TILE")
FILTER_PLANE_TOLERANCE = 0.02  # neighbour's distance to this pixel's plane / camera distance
FILTER_NORMAL_COS = 0.9


def _groups(n: int, size: int) -> int:
    return (n + size - 1) // size


def _gbuffer_textures(stage: Stage, f, prog) -> dict:
    """The G-buffer textures a gather or filter reads: the compact G-buffer where the
    stage has one (its uniforms set here), else position and normal."""
    if stage.has("compact"):
        packed = stage.get(f, "compact")
        set_uniforms(prog, packed.uniforms())
        return {"u_compact": packed.texture}
    gbuf = stage.get(f, "gbuffer")
    return {"u_position": gbuf.position, "u_normal": gbuf.normal}


def gather_groups(size: tuple[int, int], k: int, tile: tuple[int, int, int]) -> tuple[int, int]:
    """The work groups of a gather over the VPLs: one per tile of one K×K sub-image and
    VPL subset, the K² subsets of a tile consecutive along x (gather_uniforms.glsl
    gather_group): subsets sharing a screen region's G-buffer reads run together."""
    (w, h), (tx, ty, px) = size, tile
    x = _groups(_groups(w, k), tx) * k * k
    if x > MAX_GROUPS_X:  # only narrow tuning shapes reach it (RSMGI_*_TILE)
        raise InputError(
            f"--width: a gather {w} pixels wide needs {x} work groups along x with K = {k} "
            f"and tiles {tx} threads wide, above GL's {MAX_GROUPS_X}; use a smaller width "
            "or wider tiles (RSMGI_GATHER_TILE, RSMGI_GLOSSY_TILE)"
        )
    return x, _groups(_groups(h, k), ty * px)


def bind_vpl_sum(stage: Stage, f, prog, textures: dict, size: tuple[int, int], k: int) -> None:
    """What a per-pixel sum over the VPLs reads (gather_uniforms.glsl): `textures`, the
    stage's imperfect shadow maps where it has them, the VPLs and their uniforms."""
    if stage.has("ism"):
        ism = stage.get(f, "ism")
        textures = {**textures, **ism.bind(prog)}
    bind_textures(prog, textures)
    vpls = stage.get(f, "vpls")
    set_uniforms(
        prog,
        {
            "u_origin": f.sphere[0],
            "u_image_size": size,
            "u_k": k,
            "u_count": vpls.count,
            "u_clamp2": f.clamp2,
            "u_clamp_cap2": f.clamp_cap2,
        },
    )
    vpls.bind()


class TiledGather(Stage):
    needs = ("gbuffer", "vpls")
    may_need = ("ism", "compact")
    makes = ("irradiance",)
    TILE = (16, 8, 2)

    def __init__(
        self,
        ctx: moderngl.Context,
        spec: StageSpec,
        width: int,
        height: int,
        k: int = 1,
        skip_glossy: bool = False,
    ) -> None:
        super().__init__(ctx, spec)
        self.size = (width, height)
        self.k = k
        self.tile = tx, ty, px = _TILE_OVERRIDE or self.TILE
        self.groups = gather_groups(self.size, k, self.tile)  # too many fail here, not mid-frame
        defines = {
            **DEFINES,
            "TILE_X": tx,
            "TILE_Y": ty,
            "PIXELS": px,
            "OUT_FORMAT": "rgba16f" if k > 1 else "rgba32f",
            **self.ism_defines(),  # visibility: one fact, the stage's `ism` input
            # --glossy-scale 0.5: glossy receivers left 0 (their light is gathered at half
            # resolution, passes/glossy.py GlossyDeltaGather)
            "SKIP_GLOSSY": int(skip_glossy),
            **(compact.defines(k) if self.has("compact") else {}),
        }
        self.prog = compute(ctx, "gather.glsl", defines)
        # Interleaved output only feeds the filter: half floats halve its traffic.
        self.irradiance = ctx.texture(self.size, 4, dtype="f2" if k > 1 else "f4")

    def execute(self, f) -> None:
        k = self.k
        bind_vpl_sum(self, f, self.prog, _gbuffer_textures(self, f, self.prog), self.size, k)
        self.irradiance.bind_to_image(OUT_IMAGE, read=False, write=True)
        self.prog.run(*self.groups)
        self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        self.put(f, "irradiance", self.irradiance)


class InterleavedGather(TiledGather):
    """The same pass with K > 1: 16×8 threads of 2 pixels, as the tiled gather, measured
    fastest once a tile's K² subsets ran as consecutive groups (16×16×1 before;
    docs/benchmarks.md, nineteenth session)."""


class InterleaveFilter(Stage):
    """needs: the interleaved irradiance, gbuffer, camera  ->  makes: smooth irradiance"""

    needs = ("raw", "gbuffer", "camera")
    # add: added after filtering (the smooth VPL sum under the near field; --glossy-scale
    # 0.5's glossy part is added by InterleaveFilterUpsample); compact: the compact
    # G-buffer, read instead of position and normal
    may_need = ("add", "compact")
    makes = ("irradiance",)

    def __init__(
        self,
        ctx: moderngl.Context,
        spec: StageSpec,
        width: int,
        height: int,
        k: int,
        material_classes: bool = False,
    ) -> None:
        super().__init__(ctx, spec)
        self.size = (width, height)
        self.k = k
        packed = compact.defines(k) if "compact" in spec.inputs else {}
        add = int("add" in spec.inputs)
        # InterleaveFilterPair: a second signal ("raw2" -> "radiance") with the same weights
        self.second = "raw2" in self.needs
        # InterleaveFilterUpsample: the half-resolution glossy part upsampled in the
        # vertical pass ("low" added, "low2" -> "radiance")
        self.upsample = "low" in self.needs
        # material_classes (--glossy-scale 0.5): glossy and Lambertian neighbours apart
        base = {**DEFINES, "K": k, "SECOND": int(self.second), **packed,
                "MATERIAL_CLASSES": int(material_classes)}  # fmt: skip
        # The horizontal pass writes half floats for the vertical one. That writes floats
        # where it adds a full-precision signal (the tiled gather's smooth sum under the
        # near field), else half floats too: the signal has passed through them already
        # (the interleaved gather's output, the horizontal pass), and compose then reads 8
        # bytes a pixel instead of 16. (InterleaveFilterUpsample adds in the pass what it
        # upsamples from half floats.)
        out = "f4" if add else "f2"
        fmt = {"f2": "rgba16f", "f4": "rgba32f"}
        up = int(self.upsample)
        self.progs = [
            compute(
                ctx,
                "gather_filter.glsl",
                {**base, "HORIZONTAL": h, "OUT_FORMAT": fmt[f], "ADD": a, "UPSAMPLE": u},
            )
            for h, f, a, u in ((1, "f2", 0, 0), (0, out, add, up))
        ]
        filtered = 1 + self.second
        self.half = [ctx.texture(self.size, 4, dtype="f2") for _ in range(filtered)]
        self.out = [ctx.texture(self.size, 4, dtype=out) for _ in self.makes]

    def execute(self, f) -> None:
        raw = [self.get(f, role) for role in ("raw", "raw2")[: 1 + self.second]]
        camera = self.get(f, "camera")
        w, h = self.size
        # Horizontal strips of 64×4 pixels, then vertical strips of 4×64.
        passes = (
            (raw, self.half, (_groups(w, FILTER_LONG), _groups(h, FILTER_SHORT))),
            (self.half, self.out, (_groups(w, FILTER_SHORT), _groups(h, FILTER_LONG))),
        )
        for prog, (src, dst, grid) in zip(self.progs, passes, strict=True):
            set_uniforms(
                prog,
                {
                    "u_eye": camera.eye,
                    "u_plane_tolerance": FILTER_PLANE_TOLERANCE,
                    "u_normal_cos": FILTER_NORMAL_COS,
                },
            )
            textures = {"u_irradiance": src[0], **_gbuffer_textures(self, f, prog)}
            if self.second:
                textures["u_second"] = src[1]
                dst[1].bind_to_image(OUT_IMAGE_2, read=False, write=True)
            if dst is self.out and self.has("add"):
                textures["u_add"] = self.get(f, "add")
            if dst is self.out and self.upsample:
                textures.update(self._low_textures(f))
                dst[1].bind_to_image(OUT_IMAGE_2, read=False, write=True)
            bind_textures(prog, textures)
            dst[0].bind_to_image(OUT_IMAGE, read=False, write=True)
            prog.run(*grid)
            self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        for role, texture in zip(self.makes, self.out, strict=True):
            self.put(f, role, texture)

    def _low_textures(self, f) -> dict:
        half = self.get(f, "gbuffer-half")
        return {
            "u_low_irradiance": self.get(f, "low"),
            "u_low_second": self.get(f, "low2"),
            "u_low_position": half.position,
            "u_low_normal": half.normal,
        }


class InterleaveFilterPair(InterleaveFilter):
    """The filter of two interleaved signals of the same pixels, in one pass each way
    (the diffuse irradiance and the glossy radiance): the weights and the G-buffer's
    taps are shared.  needs: raw, raw2, gbuffer, camera  ->  makes: irradiance, radiance"""

    needs = ("raw", "raw2", "gbuffer", "camera")
    makes = ("irradiance", "radiance")


class InterleaveFilterUpsample(InterleaveFilter):
    """The filter of the interleaved irradiance that also upsamples a half-resolution pair
    (--glossy-scale 0.5's glossy part) in its vertical pass, with the upsample's weights
    (upsample_taps.glsl): the upsampled irradiance ("low") added to the filtered one, the
    upsampled radiance ("low2") its second output. One read of the full-resolution
    G-buffer for both, and the upsampled irradiance never stored.
    needs: raw, low, low2, gbuffer-half, gbuffer, camera  ->  makes: irradiance, radiance"""

    needs = ("raw", "low", "low2", "gbuffer-half", "gbuffer", "camera")
    makes = ("irradiance", "radiance")
