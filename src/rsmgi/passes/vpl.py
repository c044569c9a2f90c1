"""Pass 4, VPLs from the RSM, on the GPU (nothing is read back).

inputs: RSM  ->  output: VPL buffer (position, normal, flux, volume radius)
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import moderngl
import numpy as np

from ..gpu import compute, set_uniforms
from .defines import DEFINES, VPL_BINDING, VPL_LOCAL_SIZE, VPL_STRIDE_VEC4
from .fullscreen import bind_textures
from .rsm import RsmOutputs

VPL_BYTES = VPL_STRIDE_VEC4 * 16


@dataclass
class VplBuffer:
    buffer: moderngl.Buffer
    count: int

    def bind(self) -> None:
        self.buffer.bind_to_storage_buffer(VPL_BINDING)

    def read(self) -> dict[str, np.ndarray]:
        """For tests and tools only; the frame itself never reads VPLs back."""
        a = np.frombuffer(self.buffer.read(), np.float32).reshape(self.count, VPL_STRIDE_VEC4, 4)
        return {
            "position": a[:, 0, :3].copy(),
            "normal": a[:, 1, :3].copy(),
            "flux": a[:, 2, :3].copy(),
            "radius": a[:, 2, 3].copy(),
        }


class VplGridPass:
    def __init__(self, ctx: moderngl.Context, count: int) -> None:
        self.ctx = ctx
        self.grid = math.isqrt(count)
        assert self.grid * self.grid == count
        self.prog = compute(ctx, "vpl_grid.glsl", DEFINES)
        self.out = VplBuffer(ctx.buffer(reserve=count * VPL_BYTES), count)

    def execute(self, rsm: RsmOutputs, e_cut: float, radius_scale: float) -> VplBuffer:
        bind_textures(
            self.prog,
            {"u_rsm_position": rsm.position, "u_rsm_normal": rsm.normal, "u_rsm_flux": rsm.flux},
        )
        set_uniforms(
            self.prog, {"u_grid": self.grid, "u_e_cut": e_cut, "u_radius_scale": radius_scale}
        )
        self.out.bind()
        self.prog.run(group_x=(self.out.count + VPL_LOCAL_SIZE - 1) // VPL_LOCAL_SIZE)
        self.ctx.memory_barrier(moderngl.SHADER_STORAGE_BARRIER_BIT)
        return self.out
