"""Stages: VPLs from the RSM atlas, on the GPU (nothing is read back). One class per
sampler: GridVpls (√N×√N cells over the atlas tiles in use), JitterVpls (a random texel
per cell, per-frame seed), ImportanceVpls (∝ the flux's largest channel over every light's
views by hierarchical warping down a pyramid, so lights share the budget by reflected
power), AutoVpls (grid for one light view, importance for several).

needs: rsm, lights, params  ->  makes: vpls (position, normal, flux, light-volume radius),
ordered by interleaving subset
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import moderngl
import numpy as np

from ..gpu import compute, set_uniforms
from ..gpu.allocation import guard
from ..gpu.resources import release_all
from ..lights import LightsSetup
from .albedo import budget_capacity, frame_per_subset, generation_shares, mean_albedo
from .defines import (
    DEFINES,
    OUT_IMAGE,
    PYRAMID_GROUP,
    PYRAMID_LEVELS,
    VPL_BINDING,
    VPL_LOCAL_SIZE,
    VPL_STATS_BINDING,
    VPL_STRIDE_VEC4,
)
from .fullscreen import bind_textures
from .rsm import RsmAtlas
from .stage import Stage, StageSpec

VPL_BYTES = VPL_STRIDE_VEC4 * 16


@dataclass
class VplBuffer:
    buffer: moderngl.Buffer
    count: int
    k: int  # interleaving pattern: subset s holds VPLs [s·N/k², (s+1)·N/k²)
    stats: moderngl.Buffer | None = None  # one vec4 (vpl_stats.glsl); made when None
    # VPLs per interleaving subset of each generation (light → surface, then each further
    # bounce): subset s holds them in that order (passes/bounce.py).
    generations: list[int] = field(default_factory=list)

    def __post_init__(self) -> None:
        if self.stats is None:
            self.stats = self.buffer.ctx.buffer(reserve=16)
        if not self.generations:
            self.generations = [self.count // (self.k * self.k)]

    def bind(self) -> None:
        self.buffer.bind_to_storage_buffer(VPL_BINDING)
        self.stats.bind_to_storage_buffer(VPL_STATS_BINDING)

    def mean_flux(self) -> float:
        """Φ̄, the mean flux luminance of the lit VPLs (for tests and tools)."""
        self.buffer.ctx.memory_barrier(moderngl.BUFFER_UPDATE_BARRIER_BIT)
        return float(np.frombuffer(self.stats.read(), np.float32)[0])

    def read(self) -> dict[str, np.ndarray]:
        """For tests and tools only; the frame itself never reads VPLs back. The flux, the
        incident power, the exitance and the mean flux are in the frame's power units, as
        the buffer holds them (× in_power_units(frame): watts)."""
        self.buffer.ctx.memory_barrier(moderngl.BUFFER_UPDATE_BARRIER_BIT)
        raw = self.buffer.read(self.count * VPL_BYTES)  # the buffer may hold room for more
        a = np.frombuffer(raw, np.float32).reshape(self.count, VPL_STRIDE_VEC4, 4)
        return {
            "position": a[:, 0, :3].copy(),
            "exitance": a[:, 0, 3].copy(),
            "mean_flux": self.mean_flux(),
            "normal": a[:, 1, :3].copy(),
            "lobe": a[:, 1, 3].copy(),
            "flux": a[:, 2, :3].copy(),
            "radius": a[:, 2, 3].copy(),
            "incident": a[:, 3, :3].copy(),
            "toward_light": a[:, 3, 3].copy(),
        }


class LuminancePyramid:
    """R32F mip chain of sums of the flux's largest channel over the atlas: level l = sum over
    2^l × 2^l texels. Sized to the atlas; regrown only when the atlas grows."""

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.prog = compute(ctx, "lum_pyramid.glsl", DEFINES)
        self.texture: moderngl.Texture | None = None

    def _fit(self, size: int) -> None:
        if self.texture is not None and self.texture.size[0] == size:
            return
        with guard(self.ctx, "--rsm-size", f"a {size}² luminance pyramid"):
            texture = self.ctx.texture((size, size), 1, dtype="f4")
            texture.build_mipmaps()  # allocates the chain; the sums overwrite it
        texture.filter = (moderngl.NEAREST_MIPMAP_NEAREST, moderngl.NEAREST)
        release_all(self.texture)
        self.texture, self.levels = texture, int(math.log2(size)) + 1

    def build(self, rsm: RsmAtlas) -> moderngl.Texture:
        self._fit(rsm.size)
        for base in range(0, self.levels, PYRAMID_LEVELS):
            n = rsm.size >> base
            src = rsm.flux if base == 0 else self.texture
            bind_textures(self.prog, {"u_src": src, "u_src_normal": rsm.normal})
            levels = min(PYRAMID_LEVELS, self.levels - base)
            uniforms = {"u_src_level": base - 1, "u_size": n, "u_levels": levels}
            set_uniforms(self.prog, uniforms)
            for k in range(PYRAMID_LEVELS):  # the units past the chain's top are never written
                level = base + min(k, levels - 1)
                self.texture.bind_to_image(OUT_IMAGE + k, read=False, write=True, level=level)
            groups = (max(n // 2, 1) + PYRAMID_GROUP - 1) // PYRAMID_GROUP
            self.prog.run(groups, groups)
            self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        return self.texture


class _Sampler:
    """One vpl_sample.glsl program (SAMPLER_* define) and what it reads."""

    define = ""

    def __init__(self, ctx: moderngl.Context, glossy: bool = False) -> None:
        defines = {**DEFINES, self.define: 1, "GLOSSY": int(glossy)}
        self.prog = compute(ctx, "vpl_sample.glsl", defines)

    def inputs(self, rsm: RsmAtlas, lights: LightsSetup) -> tuple[dict, dict]:
        """(textures, uniforms) beyond the RSM and the common uniforms."""
        return {}, {"u_region": lights.region}


class _Grid(_Sampler):
    define = "SAMPLER_GRID"


class _Jitter(_Sampler):
    define = "SAMPLER_JITTER"


class _Importance(_Sampler):
    define = "SAMPLER_IMPORTANCE"

    def __init__(self, ctx: moderngl.Context, glossy: bool = False) -> None:
        super().__init__(ctx, glossy)
        self.pyramid = LuminancePyramid(ctx)

    def inputs(self, rsm: RsmAtlas, lights: LightsSetup) -> tuple[dict, dict]:
        return {"u_lum_pyramid": self.pyramid.build(rsm)}, {}


class VplStage(Stage):
    """The first generation of VPLs, from the RSM. `count` is the frame's budget: with
    further bounces (`bounces` > 1, the scene as an input) this generation gets its share
    by power, 1/(1 + ρ̄ + … + ρ̄^(bounces−1)) of it this frame, and each further bounce
    ρ̄ times the one before (passes/bounce.py): the frame's VPLs stay about `count`."""

    needs = ("rsm", "lights", "params")
    may_need = ("scene",)
    makes = ("vpls",)
    SAMPLERS: tuple[type[_Sampler], ...] = ()

    def __init__(
        self,
        ctx: moderngl.Context,
        spec: StageSpec,
        count: int,
        k: int,
        glossy: bool = False,
        bounces: int = 1,
    ) -> None:
        super().__init__(ctx, spec)
        self.count, self.k, self.bounces = count, k, bounces
        self.samplers = [cls(ctx, glossy) for cls in self.SAMPLERS]
        self.out = VplBuffer(ctx.buffer(reserve=count * VPL_BYTES), count, k)
        self.stats_prog = compute(ctx, "vpl_stats.glsl", DEFINES)

    def sampler(self, lights: LightsSetup) -> _Sampler:
        return self.samplers[0]

    def first_count(self, f, sampler: _Sampler) -> int:
        """This frame's first generation: the whole budget, or its share by power, a whole
        number per interleaving subset (for the grids a square whose side is a multiple
        of K): of those near the share, the one that brings the frame's total nearest the
        budget, within `budget_capacity`."""
        if self.bounces == 1:
            return self.count
        rho = mean_albedo(self.get(f, "scene"))
        share = generation_shares(rho, self.bounces)[0]
        subsets = self.k * self.k
        cap = budget_capacity(self.count, self.bounces, subsets) // subsets
        if isinstance(sampler, _Importance):
            per = max(1, int(self.count * share) // subsets)
            options = [per, per + 1]  # per VPLs a subset
        else:  # sides K, 2K, … up to the budget's square: the squares are coarse
            sides = range(self.k, math.isqrt(self.count) + 1, self.k)
            options = [(s * s) // subsets for s in sides] or [1]

        def total(p: int) -> int:  # the frame's VPLs a subset, with p in the first
            return frame_per_subset(p, rho, self.bounces)

        fits = [p for p in options if p * subsets <= self.count and total(p) <= cap]
        best = min(fits or options[:1], key=lambda p: abs(total(p) * subsets - self.count))
        return best * subsets

    def execute(self, f) -> None:
        rsm: RsmAtlas = self.get(f, "rsm")
        lights: LightsSetup = self.get(f, "lights")
        params = self.get(f, "params")
        sampler = self.sampler(lights)
        count = self.first_count(f, sampler)
        self.out.count, self.out.generations = count, [count // (self.k * self.k)]
        textures, uniforms = sampler.inputs(rsm, lights)
        textures = {
            "u_rsm_position": rsm.position,
            "u_rsm_normal": rsm.normal,
            "u_rsm_flux": rsm.flux,
            **textures,
        }
        if rsm.incident is not None:
            textures.update(u_rsm_incident=rsm.incident, u_rsm_lobe=rsm.lobe)
        uniforms = {
            "u_count": count,
            "u_grid": math.isqrt(count),
            "u_k": self.k,
            "u_seed": params.seed,
            "u_e_cut": cut_irradiance(lights, f.sphere[1], params.splat_threshold, self.count),
            "u_radius_scale": params.radius_scale,
            **uniforms,
        }
        bind_textures(sampler.prog, textures, optional=("u_rsm_incident", "u_rsm_lobe"))
        # The grid has no seed, importance sampling no grid.
        set_uniforms(sampler.prog, uniforms, optional=("u_seed", "u_grid"))
        self.out.bind()
        sampler.prog.run(group_x=(count + VPL_LOCAL_SIZE - 1) // VPL_LOCAL_SIZE)
        self.ctx.memory_barrier(moderngl.SHADER_STORAGE_BARRIER_BIT)
        set_uniforms(self.stats_prog, {"u_count": count})
        self.stats_prog.run(1)
        self.ctx.memory_barrier(moderngl.SHADER_STORAGE_BARRIER_BIT)
        self.put(f, "vpls", self.out)


class GridVpls(VplStage):
    SAMPLERS = (_Grid,)


class JitterVpls(VplStage):
    SAMPLERS = (_Jitter,)


class ImportanceVpls(VplStage):
    SAMPLERS = (_Importance,)


class AutoVpls(VplStage):
    """The grid while one light view fills the atlas (the fewest VPLs wasted on empty
    tiles, no noise), importance sampling once several views share it."""

    SAMPLERS = (_Grid, _Importance)

    def sampler(self, lights: LightsSetup) -> _Sampler:
        return self.samplers[0] if lights.views == 1 else self.samplers[1]


def cut_irradiance(lights: LightsSetup, scene_radius: float, threshold: float, n: int) -> float:
    """E_cut (W/m²) = T · E_ref / N with E_ref = Y(Φ_lights) / (π R²), the irradiance of
    every light's power spread over a disc of the scene's radius: the N volumes together
    cut at most T·E_ref at any point (docs/technique.md). In the frame's power units, as
    the VPLs' flux it is compared with (LightsSetup.power_scale)."""
    e_ref = lights.emitted_luminance * lights.power_scale / (np.pi * scene_radius**2)
    return threshold * e_ref / n
