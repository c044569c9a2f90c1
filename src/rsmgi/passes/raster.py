"""The compute rasterizer (shaders/raster.glsl): the scene's triangles into each pixel's
nearest (depth, triangle id), without the GPU's raster hardware, which data-centre GPUs
keep little of (bench/raster_probe.py). The G-buffer's compute path uses it
(`--raster compute`, passes/visibility.py).

Per frame: clear, set up every triangle (small ones rasterized by their own thread),
expand the large ones into (triangle, tile) pairs, rasterize the pairs a tile per work
group. With 64-bit atomics (GL_NV_shader_atomic_int64) one atomicMin resolves depth and
id together; without them (llvmpipe) a depth pass and an id pass do. The dispatch sizes
of the expand and tile kernels are computed on the GPU, by the last work group of the
kernel before each (no dispatch of their own): nothing is read back.
"""

from __future__ import annotations

from collections.abc import Iterator

import moderngl
import numpy as np

from ..gpu import compute, set_uniforms
from ..gpu.resources import release_all
from .defines import (
    DEFINES,
    MAX_GROUPS_X,
    RASTER_COUNTERS,
    RASTER_COUNTERS_BINDING,
    RASTER_KERNELS,
    RASTER_LARGE_BINDING,
    RASTER_LAST_WRITES_GROUPS,
    RASTER_MAX_VIEWS,
    RASTER_MODES,
    RASTER_PAIRS_BINDING,
    RASTER_SETUP_GROUP,
    RASTER_TARGET_BINDING,
    RASTER_TILE,
    RASTER_TRIS_BINDING,
)
from .fullscreen import groups
from .mesh_table import MeshTable
from .stage import run_steps

TRI_BYTES, LARGE_BYTES, PAIR_BYTES = 64, 16, 8  # raster.glsl's Tri, large entry, pair
PAIRS_PER_TILE = 32  # pair capacity per tile, and at least MIN_PAIRS: overflowing
MIN_PAIRS = 65536  # triangles are rasterized by their expand work group (slower)
# The large list's room: a draw's triangles in each of its views, up to this many entries
# (80 bytes each) where a view's triangles alone are fewer. Past it a setup thread
# rasterizes the large triangle alone, its whole box: a low-poly `atrium` (3936
# triangles, 7873 of them large across the RSM's 7 views) spent 13 ms there on the H100
# with room for one view's (docs/benchmarks.md, twenty-fourth session).
LARGE_LIST_ROOM = 1 << 18
ATOMICS_64 = ("GL_ARB_gpu_shader_int64", "GL_NV_shader_atomic_int64")
# What separates two of the rasterizer's kernels: the storage they write, and the dispatch
# sizes a kernel's last group writes for the next (run_indirect)
BARRIER = moderngl.SHADER_STORAGE_BARRIER_BIT | moderngl.COMMAND_BARRIER_BIT


def per_view(values, shape: tuple[int, ...]) -> np.ndarray:
    """`values` (one per view) padded with zeros to a RASTER_MAX_VIEWS uniform array."""
    out = np.zeros((RASTER_MAX_VIEWS, *shape))
    out[: len(values)] = values
    return out


def has_atomics_64(ctx: moderngl.Context) -> bool:
    return all(e in ctx.extensions for e in ATOMICS_64)


class ComputeRasterizer:
    """Rasterizes the triangles of a MeshTable (`run`'s or `draw`'s, bound again before each
    dispatch) into `target` (raster_buffer.glsl: an id and a depth word per pixel). `wide`:
    use 64-bit atomics (default: where the driver has them)."""

    def __init__(self, ctx: moderngl.Context, size: tuple[int, int], wide: bool | None = None):
        self.ctx = ctx
        self.size = size
        self.wide = has_atomics_64(ctx) if wide is None else wide
        self.modes = ("RASTER_MODE_64",) if self.wide else ("RASTER_MODE_DEPTH", "RASTER_MODE_ID")
        self.progs = {
            (kernel, mode): compute(
                ctx,
                "raster.glsl",
                {
                    **DEFINES,
                    "RASTER_KERNEL": RASTER_KERNELS[kernel],
                    "RASTER_MODE": RASTER_MODES[mode],
                },
            )
            for mode in self.modes
            for kernel in RASTER_KERNELS
            if mode != "RASTER_MODE_ID"
            or kernel in ("RASTER_SETUP", "RASTER_EXPAND", "RASTER_TILES")
        }
        tiles = groups(size, RASTER_TILE)
        self.pair_capacity = max(PAIRS_PER_TILE * tiles[0] * tiles[1], MIN_PAIRS)
        self.target = ctx.buffer(reserve=8 * size[0] * size[1])
        # raster.glsl's done counts start at 0, and every kernel leaves them so
        self.counters = ctx.buffer(bytes(4 * RASTER_COUNTERS))
        self.counts_zero = False  # CLEAR zeroed the counts: the next draw needn't
        self.pairs = ctx.buffer(reserve=PAIR_BYTES * self.pair_capacity)
        self.large_capacity = 0
        self.tris: moderngl.Buffer | None = None
        self.large: moderngl.Buffer | None = None
        self.table: MeshTable | None = None  # the last draw's

    def _fit(self, triangles: int, views: int) -> None:
        """Room for every triangle of every view of a draw to be large, up to
        LARGE_LIST_ROOM entries or one view's triangles, whichever is more (grown, never
        shrunk); beyond that setup threads rasterize them (raster.glsl)."""
        need = max(min(triangles * views, LARGE_LIST_ROOM), triangles, 1024)
        if need <= self.large_capacity:
            return
        release_all(self.tris, self.large)
        self.large_capacity = need
        self.tris = self.ctx.buffer(reserve=TRI_BYTES * self.large_capacity)
        self.large = self.ctx.buffer(reserve=LARGE_BYTES * self.large_capacity)

    def run(self, table: MeshTable, view_proj: np.ndarray, meshes: int) -> None:
        """Clear the target and draw the whole of it."""
        run_steps(self.ctx, self.run_steps(table, view_proj, meshes))

    def run_steps(self, table: MeshTable, view_proj: np.ndarray, meshes: int) -> Iterator[int]:
        """`run` a dispatch at a time, each followed by the barrier bits it needs (Stage.steps)."""
        yield from self.clear_steps()
        yield from self.draw_steps(table, [view_proj], meshes)

    def clear(self) -> None:
        run_steps(self.ctx, self.clear_steps())

    def clear_steps(self) -> Iterator[int]:
        self._run(
            "RASTER_CLEAR",
            self.modes[0],
            {"u_size": self.size, "u_stride": self.size[0]},
            *groups(self.size, RASTER_TILE),  # CLEAR: RASTER_TILE² groups
            table=False,  # CLEAR reads no mesh
        )
        self.counts_zero = True
        yield BARRIER

    def _bind(self, table: bool = True) -> None:
        if table and self.table is not None:
            self.table.rebind()
        for buf, binding in (
            (self.target, RASTER_TARGET_BINDING),
            (self.tris, RASTER_TRIS_BINDING),
            (self.large, RASTER_LARGE_BINDING),
            (self.pairs, RASTER_PAIRS_BINDING),
            (self.counters, RASTER_COUNTERS_BINDING),
        ):
            if buf is not None:
                buf.bind_to_storage_buffer(binding)

    def draw(
        self,
        table: MeshTable,
        view_projs: list[np.ndarray],
        meshes: int,
        origins: list[tuple[int, int]] | None = None,
        size: tuple[int, int] | None = None,
    ) -> None:
        """Rasterize `table`'s triangles as seen by each of `view_projs` into its
        viewport of the target: `size` (default: the target's) at its origin in
        `origins` (default: 0, 0), nearer than what is there already. Up to
        RASTER_MAX_VIEWS views go in one set of dispatches."""
        run_steps(self.ctx, self.draw_steps(table, view_projs, meshes, origins, size))

    def draw_steps(
        self,
        table: MeshTable,
        view_projs: list[np.ndarray],
        meshes: int,
        origins: list[tuple[int, int]] | None = None,
        size: tuple[int, int] | None = None,
    ) -> Iterator[int]:
        """`draw` a dispatch at a time, each followed by the barrier bits it needs; each
        binds the table and the rasterizer's buffers itself (Stage.steps)."""
        origins = origins or [(0, 0)] * len(view_projs)
        for first in range(0, len(view_projs), RASTER_MAX_VIEWS):
            views = slice(first, first + RASTER_MAX_VIEWS)
            yield from self._draw(table, view_projs[views], meshes, origins[views],
                                  size or self.size)  # fmt: skip

    def _draw(self, table: MeshTable, view_projs, meshes: int, origins, size) -> Iterator[int]:
        triangles, n = table.triangles, len(view_projs)
        self._fit(triangles, n)
        self.table = table
        matrices = per_view(view_projs, (4, 4))
        common = {"u_size": tuple(size), "u_offsets": per_view(origins, (2,)),
                  "u_stride": self.size[0],
                  "u_pair_capacity": self.pair_capacity,
                  "u_large_capacity": self.large_capacity}  # fmt: skip
        setup_groups = -(-triangles * n // RASTER_SETUP_GROUP)
        setup_grid = (min(setup_groups, MAX_GROUPS_X), -(-setup_groups // MAX_GROUPS_X))
        if not self.counts_zero:  # a draw after the first since the clear
            self._run("RASTER_ARGS", self.modes[0], {**common, "u_which": 2}, 1)
            yield BARRIER
        self.counts_zero = False
        # Few groups: the last of SETUP writes EXPAND's dispatch (and EXPAND's TILES').
        last = 0 < setup_groups <= RASTER_LAST_WRITES_GROUPS
        common["u_last_writes"] = last
        for mode in self.modes:
            again = mode == "RASTER_MODE_ID"  # reuses the depth pass's large list and pairs
            setup = {**common, "u_view_projs": matrices, "u_triangles": triangles,
                     "u_views": n, "u_meshes": meshes}  # fmt: skip
            if setup_groups:
                self._run("RASTER_SETUP", mode, setup, *setup_grid)
                yield BARRIER
            if not (last or again):
                self._run("RASTER_ARGS", mode, {**common, "u_which": 0}, 1)
                yield BARRIER
            self._indirect("RASTER_EXPAND", mode, common, 0)
            yield BARRIER  # EXPAND's last group writes TILES' dispatch
            if not (last or again):
                self._run("RASTER_ARGS", mode, {**common, "u_which": 1}, 1)
                yield BARRIER
            self._indirect("RASTER_TILES", mode, common, 16)
            yield BARRIER

    def _run(
        self, kernel: str, mode: str, uniforms: dict, x: int, y: int = 1, table: bool = True
    ) -> None:
        """A kernel's dispatch, its buffers (and with `table` the mesh table's) bound first:
        another rasterizer's steps may have bound theirs since."""
        self._bind(table)
        prog = self.progs[(kernel, mode)]
        set_uniforms(prog, uniforms, optional=True)  # not every kernel reads each
        prog.run(x, y)

    def _indirect(self, kernel: str, mode: str, uniforms: dict, offset: int) -> None:
        self._bind()
        prog = self.progs[(kernel, mode)]
        set_uniforms(prog, uniforms, optional=True)
        prog.run_indirect(self.counters, offset)

    def release(self) -> None:
        release_all(self.progs, self.target, self.counters, self.pairs, self.tris, self.large)
