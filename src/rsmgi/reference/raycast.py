"""Exact visibility by ray casting in numpy: closed-form references for the shadow tests
and benchmarks (direct light of point-like lights needs only one ray per pixel)."""

from __future__ import annotations

import numpy as np

from ..scene import Scene


def scene_triangles(scene: Scene) -> np.ndarray:
    """Every triangle of the scene in world space, (T, 3, 3) float64."""
    tris = [m.world_positions()[m.indices].astype(np.float64) for m in scene.meshes]
    return np.concatenate(tris) if tris else np.zeros((0, 3, 3))


def blocked(o: np.ndarray, d: np.ndarray, t_max, tris: np.ndarray, eps: float = 1e-4):
    """Whether rays o + t·d (d unit), eps < t < t_max − eps, hit any triangle
    (Möller–Trumbore, one triangle at a time over all rays)."""
    hit = np.zeros(len(o), bool)
    t_max = np.broadcast_to(np.asarray(t_max, np.float64), (len(o),))
    for tri in tris:
        e1, e2 = tri[1] - tri[0], tri[2] - tri[0]
        p = np.cross(d, e2)
        det = p @ e1
        ok = np.abs(det) > 1e-12
        inv = np.where(ok, 1 / np.where(ok, det, 1), 0)
        s = o - tri[0]
        u = (s * p).sum(-1) * inv
        q = np.cross(s, e1)
        v = (d * q).sum(-1) * inv
        t = (q @ e2) * inv
        hit |= ok & (u >= 0) & (v >= 0) & (u + v <= 1) & (t > eps) & (t < t_max - eps)
    return hit


def sun_direct(scene: Scene, position, normal, albedo, covered) -> np.ndarray:
    """Exact direct radiance (W/(m² sr)) of the scene's directional lights at G-buffer
    pixels: albedo/π · E · cosθ · V, V by one ray per pixel toward each sun."""
    tris = scene_triangles(scene)
    out = np.zeros(position.shape, np.float64)
    P, N = position[covered], normal[covered]
    for light in scene.lights:
        if light.kind != "directional":
            raise ValueError("sun_direct: only directional lights")
        toward = -np.asarray(light.direction, np.float64)
        toward /= np.linalg.norm(toward)
        cos = np.maximum(N @ toward, 0.0)
        lit = cos > 0
        vis = np.zeros(len(P), bool)
        origin = P[lit] + N[lit] * 1e-5
        vis[lit] = ~blocked(origin, np.broadcast_to(toward, origin.shape), 1e9, tris, eps=1e-6)
        E = np.asarray(light.irradiance, np.float64) * (cos * vis)[:, None]
        out[covered] += albedo[covered] / np.pi * E
    return out


def near(mask: np.ndarray, radius: int) -> np.ndarray:
    """Pixels within `radius` pixels (Chebyshev) of a pixel of `mask`."""
    out = mask.copy()
    padded = np.pad(mask, radius)
    h, w = mask.shape
    for dy in range(2 * radius + 1):
        for dx in range(2 * radius + 1):
            out |= padded[dy : dy + h, dx : dx + w]
    return out


def leak_metrics(ours: np.ndarray, exact: np.ndarray, edge_px: int = 3) -> dict:
    """Shares of the true direct energy: light where the truth is dark (`leaked`), split
    into `junctions` (more than `edge_px` pixels from any truly lit pixel: light through
    the geometry) and the rest (the filtered edges of true shadows, where as much light is
    `missing` on the lit side)."""
    total = exact.sum()
    excess = np.maximum(ours - exact, 0)
    far = ~near(exact > 0, edge_px)
    return {
        "leaked": float(excess.sum() / total),
        "junctions": float(excess[far].sum() / total),
        "missing": float(np.maximum(exact - ours, 0).sum() / total),
    }


def vpl_irradiance(position, normal, vpls: dict, d_min2, tris: np.ndarray | None = None):
    """Σ over VPLs of Φ cosθ_x cosθ_y / (π max(d², d_min²)) at points (P, 3) with normals,
    with exact visibility against `tris` (one ray per pair), or none if `tris` is None.
    `d_min2`: one clamp² per VPL."""
    E = np.zeros(position.shape, np.float64)
    for y, n_y, flux, clamp2 in zip(
        vpls["position"], vpls["normal"], vpls["flux"], d_min2, strict=True
    ):
        if not flux.any():
            continue
        d = y - position
        d2 = (d * d).sum(-1)
        dist = np.sqrt(np.maximum(d2, 1e-20))
        w = d / dist[:, None]
        cos_x = np.maximum((normal * w).sum(-1), 0)
        cos_y = np.maximum(-(w @ n_y), 0)
        term = cos_x * cos_y / (np.pi * np.maximum(d2, clamp2))
        live = term > 0
        if tris is not None and live.any():
            origin = position[live] + normal[live] * 1e-4
            hit = blocked(origin, w[live], dist[live] - 2e-4, tris)
            term[np.flatnonzero(live)[hit]] = 0.0
        E += flux * term[:, None]
    return E
