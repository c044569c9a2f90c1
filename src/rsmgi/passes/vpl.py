"""Pass 4, VPLs from the RSM, on the GPU (nothing is read back).

samplers: grid, jitter (stratified, per-frame seed), importance (∝ flux luminance, by
hierarchical warping down a luminance pyramid). inputs: RSM  ->  output: VPL buffer
(position, normal, flux, light-volume radius), ordered by interleaving subset.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import moderngl
import numpy as np

from ..gpu import compute, set_uniforms
from .defines import (
    DEFINES,
    VPL_BINDING,
    VPL_LOCAL_SIZE,
    VPL_MODE_GRID,
    VPL_MODE_IMPORTANCE,
    VPL_MODE_JITTER,
    VPL_STRIDE_VEC4,
)
from .fullscreen import bind_textures
from .rsm import RsmOutputs

VPL_BYTES = VPL_STRIDE_VEC4 * 16
SAMPLERS = {"grid": VPL_MODE_GRID, "jitter": VPL_MODE_JITTER, "importance": VPL_MODE_IMPORTANCE}


@dataclass
class VplBuffer:
    buffer: moderngl.Buffer
    count: int
    k: int  # interleaving pattern: subset s holds VPLs [s·N/k², (s+1)·N/k²)

    def bind(self) -> None:
        self.buffer.bind_to_storage_buffer(VPL_BINDING)

    def read(self) -> dict[str, np.ndarray]:
        """For tests and tools only; the frame itself never reads VPLs back."""
        self.buffer.ctx.memory_barrier(moderngl.BUFFER_UPDATE_BARRIER_BIT)
        a = np.frombuffer(self.buffer.read(), np.float32).reshape(self.count, VPL_STRIDE_VEC4, 4)
        return {
            "position": a[:, 0, :3].copy(),
            "normal": a[:, 1, :3].copy(),
            "flux": a[:, 2, :3].copy(),
            "radius": a[:, 2, 3].copy(),
        }


class LuminancePyramid:
    """R32F mip chain of flux-luminance sums: level l texel = sum over 2^l × 2^l texels."""

    def __init__(self, ctx: moderngl.Context, size: int) -> None:
        self.ctx = ctx
        self.levels = int(math.log2(size)) + 1
        self.texture = ctx.texture((size, size), 1, dtype="f4")
        self.texture.build_mipmaps()  # allocates the chain; the sums overwrite it
        self.texture.filter = (moderngl.NEAREST_MIPMAP_NEAREST, moderngl.NEAREST)
        self.prog = compute(ctx, "lum_pyramid.glsl", DEFINES)

    def build(self, rsm: RsmOutputs) -> moderngl.Texture:
        size = self.texture.size[0]
        for level in range(self.levels):
            n = max(size >> level, 1)
            if level == 0:
                bind_textures(self.prog, {"u_src": rsm.flux, "u_src_normal": rsm.normal})
            else:
                bind_textures(self.prog, {"u_src": self.texture, "u_src_normal": rsm.normal})
            set_uniforms(self.prog, {"u_src_level": level - 1})
            self.texture.bind_to_image(0, read=False, write=True, level=level)
            self.prog.run((n + 7) // 8, (n + 7) // 8)
            self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        return self.texture


class VplSamplePass:
    def __init__(
        self, ctx: moderngl.Context, count: int, sampler: str, k: int, rsm_size: int
    ) -> None:
        self.ctx = ctx
        self.count, self.mode, self.k = count, SAMPLERS[sampler], k
        self.grid = math.isqrt(count)
        self.prog = compute(ctx, "vpl_sample.glsl", DEFINES)
        self.pyramid = LuminancePyramid(ctx, rsm_size) if sampler == "importance" else None
        self.out = VplBuffer(ctx.buffer(reserve=count * VPL_BYTES), count, k)

    def execute(self, rsm: RsmOutputs, e_cut: float, radius_scale: float, seed: int) -> VplBuffer:
        textures = {
            "u_rsm_position": rsm.position,
            "u_rsm_normal": rsm.normal,
            "u_rsm_flux": rsm.flux,
        }
        if self.pyramid:
            textures["u_lum_pyramid"] = self.pyramid.build(rsm)
        bind_textures(self.prog, textures)
        set_uniforms(
            self.prog,
            {
                "u_mode": self.mode,
                "u_count": self.count,
                "u_grid": self.grid,
                "u_k": self.k,
                "u_seed": seed & 0xFFFFFFFF,
                "u_e_cut": e_cut,
                "u_radius_scale": radius_scale,
            },
        )
        self.out.bind()
        self.prog.run(group_x=(self.count + VPL_LOCAL_SIZE - 1) // VPL_LOCAL_SIZE)
        self.ctx.memory_barrier(moderngl.SHADER_STORAGE_BARRIER_BIT)
        return self.out
