"""The scene's albedo as the VPL budget needs it (passes/vpl.py, passes/bounce.py): each
mesh's mean linear albedo, the area-weighted mean ρ̄, and the shares of the budget that
each generation of VPLs gets from it."""

from __future__ import annotations

import math
import weakref

import numpy as np

from ..lights.base import LUMINANCE
from ..scene import Scene


def mean_albedo(scene: Scene) -> float:
    """ρ̄: the area-weighted luminance of the meshes' albedo (texture means included)."""
    areas = np.array([m.world_area() for m in scene.meshes])
    if not areas.sum() > 0.0:
        return 0.0  # no surface (every mesh degenerate): nothing to bounce from
    albedo = np.array([mesh_albedo(m) for m in scene.meshes])
    return float(np.dot(areas, albedo @ LUMINANCE) / areas.sum())


_texture_means: dict[int, tuple[weakref.ref, np.ndarray]] = {}  # by id() of the texture


def mesh_albedo(mesh) -> np.ndarray:
    """The mesh's mean linear albedo: the factor times its texture's mean colour (each
    texture's mean computed once)."""
    a = np.asarray(mesh.material.shading_albedo(), np.float64)
    t = mesh.material.texture
    if t is None:
        return a
    entry = _texture_means.get(id(t))
    if entry is None or entry[0]() is not t:
        c = t[..., :3].reshape(-1, 3)
        lut = np.arange(256) / 255.0  # the sRGB decode of every 8-bit value, once
        lut = np.where(lut <= 0.04045, lut / 12.92, ((lut + 0.055) / 1.055) ** 2.4)
        mean = np.array([np.bincount(c[:, i], minlength=256) @ lut for i in range(3)]) / len(c)
        entry = _texture_means[id(t)] = (weakref.ref(t), mean)
    return a * entry[1]


def next_generation(per: int, rho: float) -> int:
    """VPLs per interleaving subset of the generation after one of `per`: ρ̄ times as many
    (ρ̄ clipped to 1), at least one (passes/bounce.py)."""
    return max(1, round(per * min(max(rho, 0.0), 1.0)))


def frame_per_subset(first: int, rho: float, bounces: int) -> int:
    """The VPLs per subset of every generation together, the first having `first`."""
    total = per = first
    for _ in range(bounces - 1):
        per = next_generation(per, rho)
        total += per
    return total


GRID_SLACK = 1.25  # the grids' squares are coarse: a frame may hold up to this × --vpls


def budget_capacity(vpls: int, bounces: int, subsets: int) -> int:
    """The most VPLs a frame holds with the generations sharing `vpls` (passes/vpl.py
    keeps the frame within it): the grids' first generation is a square, and the
    nearest total may lie above `vpls`; and each further generation may round up, by at
    most one VPL per subset (ρ̄ = 0: the first has them all, each bounce one more)."""
    if bounces == 1:
        return vpls
    return math.ceil(GRID_SLACK * vpls) + (bounces - 1) * subsets


def generation_shares(rho: float, bounces: int) -> list[float]:
    """The share of `--vpls` that each generation gets: ∝ the power it carries, ρ̄ times
    the generation before's in a closed scene (ρ̄ clipped to 1), so every VPL carries
    about the same power and the frame's VPLs, and the gather's cost, stay `--vpls`."""
    rho = min(max(rho, 0.0), 1.0)
    weights = [rho**g for g in range(bounces)]
    return [w / sum(weights) for w in weights]
