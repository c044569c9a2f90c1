"""Pass 5, indirect light by gathering in compute shaders.

modes: `tiled` (every pixel sums every VPL: the reference for the other modes) and
`interleaved` (each pixel of a K×K block sums a 1/K² subset of the VPLs), followed for
interleaved by InterleaveFilterPass, a geometry-aware separable tent over (2K−1)² pixels.
inputs: G-buffer (position, normal), VPLs  ->  output: indirect irradiance (W/m², RGBA32F)
"""

from __future__ import annotations

import os

import moderngl
import numpy as np

from ..gpu import compute, set_uniforms
from .defines import DEFINES
from .fullscreen import bind_textures
from .setup import CameraSetup
from .vpl import VplBuffer

MODES = ("tiled", "interleaved")
# Work-group shape: TILE_X × TILE_Y threads, PIXELS pixels each (a column of PIXELS rows),
# per mode, as measured fastest on an H100 (docs/benchmarks.md). RSMGI_GATHER_TILE="x,y,p"
# overrides both for tuning (bench/sweep.py --tiles).
_OVERRIDE = os.environ.get("RSMGI_GATHER_TILE")
TILES = {"tiled": (16, 8, 2), "interleaved": (16, 16, 1)}
if _OVERRIDE:
    TILES = dict.fromkeys(TILES, tuple(int(v) for v in _OVERRIDE.split(",")))
FILTER_PLANE_TOLERANCE = 0.02  # neighbour's distance to this pixel's plane / camera distance
FILTER_NORMAL_COS = 0.9


def _groups(n: int, size: int) -> int:
    return (n + size - 1) // size


class GatherPass:
    def __init__(
        self,
        ctx: moderngl.Context,
        width: int,
        height: int,
        mode: str,
        k: int,
        tile: tuple[int, int, int] | None = None,
        ism: bool = False,
    ) -> None:
        self.ctx = ctx
        self.size = (width, height)
        self.k = k if mode == "interleaved" else 1
        self.tile = tile = tile or TILES[mode]
        tx, ty, px = tile
        defines = {
            **DEFINES,
            "TILE_X": tx,
            "TILE_Y": ty,
            "PIXELS": px,
            "OUT_FORMAT": "rgba16f" if self.k > 1 else "rgba32f",
            "ISM": int(ism),  # multiply each pair by its VPL's imperfect-shadow-map visibility
        }
        self.prog = compute(ctx, "gather.glsl", defines)
        # Interleaved output only feeds the filter: half floats halve its traffic.
        self.irradiance = ctx.texture(self.size, 4, dtype="f2" if self.k > 1 else "f4")

    def execute(
        self,
        gbuf,
        vpls: VplBuffer,
        camera: CameraSetup,
        clamp_distance: float,
        origin: np.ndarray,
        ism=None,
    ) -> moderngl.Texture:
        if vpls.k != self.k:
            raise ValueError(f"VPLs ordered for K={vpls.k}, gather expects K={self.k}")
        w, h = self.size
        k = self.k
        tx, ty, px = self.tile
        textures = {"u_position": gbuf.position, "u_normal": gbuf.normal}
        if ism is not None:
            textures["u_ism"] = ism.texture
            set_uniforms(self.prog, ism.uniforms())
        bind_textures(self.prog, textures)
        set_uniforms(
            self.prog,
            {
                "u_origin": origin,
                "u_k": k,
                "u_count": vpls.count,
                "u_inv_clamp2": 1.0 / clamp_distance**2,
            },
        )
        vpls.bind()
        self.irradiance.bind_to_image(0, read=False, write=True)
        # One work group per tile of one K×K sub-image (z = the VPL subset).
        self.prog.run(_groups(_groups(w, k), tx), _groups(_groups(h, k), ty * px), k * k)
        self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        return self.irradiance


class InterleaveFilterPass:
    """inputs: interleaved irradiance, G-buffer  ->  output: smooth irradiance"""

    def __init__(self, ctx: moderngl.Context, width: int, height: int, k: int) -> None:
        self.ctx = ctx
        self.size = (width, height)
        self.k = k
        # The horizontal pass writes half floats for the vertical one, which writes floats.
        self.progs = [
            compute(
                ctx, "gather_filter.glsl", {**DEFINES, "K": k, "HORIZONTAL": h, "OUT_FORMAT": fmt}
            )
            for h, fmt in ((1, "rgba16f"), (0, "rgba32f"))
        ]
        self.half = ctx.texture(self.size, 4, dtype="f2")
        self.irradiance = ctx.texture(self.size, 4, dtype="f4")

    def execute(self, raw: moderngl.Texture, gbuf, camera: CameraSetup) -> moderngl.Texture:
        w, h = self.size
        # Horizontal strips of 64×4 pixels, then vertical strips of 4×64.
        passes = (
            (raw, self.half, (_groups(w, 64), _groups(h, 4))),
            (self.half, self.irradiance, (_groups(w, 4), _groups(h, 64))),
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
            bind_textures(
                prog, {"u_irradiance": src, "u_position": gbuf.position, "u_normal": gbuf.normal}
            )
            dst.bind_to_image(0, read=False, write=True)
            prog.run(*grid)
            self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        return self.irradiance
