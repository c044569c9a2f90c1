"""Stage: one further bounce (`--bounces` 2–4): a new generation of VPLs on the surfaces
that the previous generation lights (bounce.glsl).

Candidates are points drawn once per set of meshes, uniformly by area, and moved with
their meshes every frame (passes/points.py, as the ISM's points). Each gathers its
irradiance from every VPL of the previous generation, with that generation's imperfect
shadow maps where the frame has them, and the same distance clamp as the gather; the
flux its patch reflects is Φ_c = ρ_c E_c a_c, a_c its mesh's area over its mesh's
candidates. The new VPLs are importance-sampled from the candidates by Φ_c's
largest channel, each carrying Φ_c / (N_g p_c): an unbiased estimate of the bounce given
the clamp.

The budget: the new generation has ρ̄ times the previous one's VPLs per interleaving
subset (at least one), where ρ̄ is the scene's area-weighted albedo luminance, computed
on the CPU from the scene each frame. In a closed scene each generation carries about ρ̄
times the power of the one before, so every VPL carries about the same power. The first
generation got 1/(1 + ρ̄ + … + ρ̄^(B−1)) of --vpls (passes/vpl.py), so the generations
together stay about --vpls.

needs: scene, vpls (the generations so far), params, [ism: their shadow maps]
  ->  makes: vpls (one generation more)
"""

from __future__ import annotations

import moderngl
import numpy as np

from ..gpu import compute, set_uniforms
from ..gpu.resources import release_all
from ..scene import Scene
from .albedo import mean_albedo, mesh_albedo, next_generation
from .defines import (
    BOUNCE_ALBEDO_BINDING,
    BOUNCE_CANDIDATES_BINDING,
    BOUNCE_KERNELS,
    BOUNCE_NEXT_BINDING,
    DEFINES,
    ISM_WORLD_POINTS_BINDING,
    MAX_GROUPS_X,
    VPL_LOCAL_SIZE,
)
from .fullscreen import bind_textures
from .points import SurfacePoints
from .stage import Stage, StageSpec
from .vpl import VPL_BYTES, VplBuffer, cut_irradiance

CANDIDATES_PER_VPL = 4  # candidates per VPL of the budget (--vpls)
MAX_CANDIDATES = 1 << 16
POOL_SEED = 7


class Bounce(Stage):
    needs = ("scene", "vpls", "params")
    may_need = ("ism",)
    makes = ("vpls",)

    def __init__(self, ctx: moderngl.Context, spec: StageSpec, first: int, k: int) -> None:
        """`first`: the frame's VPL budget (--vpls), which the generations share."""
        super().__init__(ctx, spec)
        self.k, self.budget = k, first
        self.candidates = min(CANDIDATES_PER_VPL * first, MAX_CANDIDATES)
        ism = self.ism_defines()
        self.progs = {
            name: compute(ctx, "bounce.glsl", {**DEFINES, **ism, "BOUNCE_KERNEL": value})
            for name, value in BOUNCE_KERNELS.items()
        }
        self.pool = SurfacePoints(ctx, self.candidates, POOL_SEED)
        self.flux = ctx.buffer(reserve=16 * self.candidates)
        self.albedo = ctx.buffer(reserve=16)
        self.next: VplBuffer | None = None

    def execute(self, f) -> None:
        scene: Scene = self.get(f, "scene")
        prev: VplBuffer = self.get(f, "vpls")
        params = self.get(f, "params")
        self.pool.sample(scene)
        subsets = self.k * self.k
        prev_per = prev.count // subsets
        gen_per = prev.generations[-1]
        # Per mesh, this frame: linear albedo, world area, and the area each of its
        # candidates stands for (its area over its count: a mesh's points are uniform
        # over it, and the split between meshes is rounded).
        areas = np.array([m.world_area() for m in scene.meshes])
        albedo = np.zeros((len(scene.meshes), 4), np.float32)
        albedo[:, :3] = [mesh_albedo(m) for m in scene.meshes]
        counts = self.pool.counts(len(scene.meshes))
        albedo[:, 3] = np.where(counts > 0, areas / np.maximum(counts, 1), 0.0)
        new_per = next_generation(gen_per, mean_albedo(scene))
        per = prev_per + new_per
        if self.next is None or self.next.buffer.size < subsets * per * VPL_BYTES:
            release_all(self.next.buffer if self.next else None)
            # Room for this generation at its largest (ρ̄ = 1): no reallocation per frame.
            most = subsets * (prev_per + gen_per) * VPL_BYTES
            self.next = VplBuffer(self.ctx.buffer(reserve=most), 0, self.k, prev.stats)
        out = self.next
        out.count, out.stats = subsets * per, prev.stats
        out.generations = [*prev.generations, new_per]
        self.pool.move(scene)
        uniforms = {
            "u_candidates": self.candidates,
            "u_k": self.k,
            "u_prev_per": prev_per,
            "u_gen_per": gen_per,
            "u_new_per": new_per,
            "u_clamp2": f.clamp2,
            "u_clamp_cap2": f.clamp_cap2,
            # Every generation's volumes cut as the first's: the frame holds about the
            # budget's VPLs, and E_cut is for N of them (cut_irradiance).
            "u_e_cut": cut_irradiance(
                f["lights"], f.sphere[1], params.splat_threshold, self.budget
            ),
            "u_radius_scale": params.radius_scale,
            "u_seed": params.seed,
        }
        prev.bind()
        out.buffer.bind_to_storage_buffer(BOUNCE_NEXT_BINDING)
        self.pool.world.bind_to_storage_buffer(ISM_WORLD_POINTS_BINDING)
        self.flux.bind_to_storage_buffer(BOUNCE_CANDIDATES_BINDING)
        if self.albedo.size < albedo.nbytes:
            self.albedo.orphan(albedo.nbytes)
        self.albedo.write(albedo.tobytes())
        self.albedo.bind_to_storage_buffer(BOUNCE_ALBEDO_BINDING)
        if self.has("ism"):
            ism = self.get(f, "ism")
            prog = self.progs["BOUNCE_CANDIDATES"]
            bind_textures(prog, ism.bind(prog))
        self._run("BOUNCE_CANDIDATES", uniforms, min(self.candidates, MAX_GROUPS_X))
        self._run("BOUNCE_SCAN", uniforms, 1)
        self._run("BOUNCE_EMIT", uniforms, -(-out.count // VPL_LOCAL_SIZE))
        self.put(f, "vpls", out)

    def _run(self, kernel: str, uniforms: dict, groups: int) -> None:
        prog = self.progs[kernel]
        set_uniforms(prog, uniforms, optional=True)  # each kernel reads a few
        prog.run(groups)
        self.ctx.memory_barrier(moderngl.SHADER_STORAGE_BARRIER_BIT)
