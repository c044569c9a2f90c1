"""What the light that the imperfect shadow maps let through is made of (docs/validation.md,
"Where issue 11 stands (2026-12-25, twenty-second session)").

    python3 bench/ism_leaks.py [SCENE] [--size 96] [--vpls 256]

Over the pixels lit above 2× of exact visibility for the same VPLs (bench/ism_quality.py's
"> 2×"), every pixel–VPL pair that an exact ray finds blocked (Embree through trimesh:
`pip install embreex`) but that the map's plain depth test lets through (its texel's
depth × (1 + bias) + the absolute bias, passes/ism.py; the receiver-plane test, which can
only light more, is left out). That energy is split by who made the texel (an exact
triangle or points), whether the occluder that the ray met is among the exact triangles,
and whether the receiver lies on one; and for points' texels, how far in front of the
receiver the map's depth lies, in metres and in points' spacings.
"""

from __future__ import annotations

import argparse
import sys

import ism_quality  # bench/ is the script's own directory
import numpy as np

sys.path.insert(0, "tests")
from helpers import ism_basis, vpl_clamp2
from rsmgi import Renderer, RenderSettings
from rsmgi.gpu import create_context
from rsmgi.lights.base import LUMINANCE as LUM
from rsmgi.passes.ism import LOOKUPS
from rsmgi.passes.occluders import largest_triangles
from rsmgi.passes.stage import CLAMP_CAP
from rsmgi.pipeline import read_texture
from rsmgi.reference.raycast import scene_triangles
from rsmgi.scene import load
from rsmgi.scene.sampling import triangle_areas


def on_triangles(p: np.ndarray, tris: np.ndarray, tol: float = 2e-3) -> np.ndarray:
    """Whether each point lies on one of the triangles (within tol of its plane)."""
    out = np.zeros(len(p), bool)
    for v0, v1, v2 in tris.astype(np.float64):
        e1, e2 = v1 - v0, v2 - v0
        n = np.cross(e1, e2)
        n /= np.linalg.norm(n) + 1e-30
        w = p - v0
        d00, d01, d11 = e1 @ e1, e1 @ e2, e2 @ e2
        d20, d21 = w @ e1, w @ e2
        den = d00 * d11 - d01 * d01
        b, c = (d11 * d20 - d01 * d21) / den, (d00 * d21 - d01 * d20) / den
        out |= (np.abs(w @ n) < tol) & (b >= -1e-4) & (c >= -1e-4) & (b + c <= 1 + 1e-4)
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scene", nargs="?", default="atrium")
    p.add_argument("--size", type=int, default=96)
    p.add_argument("--vpls", type=int, default=256)
    a = p.parse_args()
    scene = load(a.scene)
    settings = RenderSettings(width=a.size, height=a.size, vpls=a.vpls, visibility="ism")
    r = Renderer(create_context(), settings, scene=scene)
    r.render_frame(scene)
    ours = read_texture(r.frame["irradiance-far"]) @ LUM
    ism_quality.EMBREE = True
    exact, gb = ism_quality.exact_far(r, scene)
    exact = exact @ LUM
    cov = gb["covered"]
    over = (ours > 2 * exact + 0.05 * exact[cov].mean()) & cov
    atlas = r.frame["ism"]
    w, h = atlas.texture.size
    depth = np.frombuffer(atlas.texture.read(), np.float32).reshape(h, w)
    # the exact triangles, chosen as passes/occluders.py chooses them
    chosen = largest_triangles([triangle_areas(m) for m in scene.meshes], settings.ism_triangles)
    exact_tris = np.concatenate([m.world_positions()[m.indices[c]]
                                 for m, c in zip(scene.meshes, chosen, strict=True)])  # fmt: skip
    keys = {tuple(np.round(t, 4).ravel()) for t in exact_tris}
    tris = scene_triangles(scene)
    caster = ism_quality.embree_caster(tris)
    vpls = r.frame.vpls.read()
    d_min2 = vpl_clamp2(vpls, cap=CLAMP_CAP * scene.bounding_sphere()[1])
    P, N = gb["position"][over], gb["normal"][over]
    on_exact = on_triangles(P, exact_tris)
    size, tiles_x = atlas.map_size, atlas.tiles_x
    rows = []  # energy, exact texel, occluder exact, receiver exact, gap (m)
    columns = (vpls["position"], vpls["normal"], vpls["flux"] @ LUM)
    for i, (y, n, flux) in enumerate(zip(*columns, strict=True)):
        if flux <= 0:
            continue
        dv = P - y
        dist = np.linalg.norm(dv, axis=1)
        toward = -dv / dist[:, None]
        cos_x = np.maximum((N * toward).sum(1), 0)
        cos_y = np.maximum((dv / dist[:, None]) @ n, 0)
        term = flux * cos_x * cos_y / (np.pi * np.maximum(dist**2, d_min2[i]))
        live = np.flatnonzero(term > 0)
        if not len(live):
            continue
        o = P[live] + N[live] * 1e-4  # as rsmgi.reference.raycast casts
        loc, ray, hit = caster.intersects_location(o, toward[live], multiple_hits=False)
        t_hit = np.full(len(live), np.inf)
        t_hit[ray] = np.linalg.norm(loc - o[ray], axis=1)
        occluder = np.full(len(live), -1)
        occluder[ray] = hit
        t, b = ism_basis(n)
        for k in np.flatnonzero(t_hit < dist[live] - 3e-4):
            j = live[k]
            uv = np.array([dv[j] @ t, dv[j] @ b]) / (dist[j] + max(dv[j] @ n, 0))
            q = np.array([i % tiles_x, i // tiles_x]) * size + np.clip(
                ((uv * 0.5 + 0.5) * size).astype(int), 0, size - 1
            )
            stored = depth[q[1], q[0]]
            is_exact = bool(stored.view(np.uint32) & 1) and atlas.exact
            rel, bias = (
                (atlas.exact_rel, atlas.exact_abs) if is_exact else (atlas.bias_rel, atlas.bias_abs)
            )
            if stored >= 0 and dist[j] > stored * (1 + rel) + bias:
                continue  # shadowed, as exact visibility has it
            occ = tuple(np.round(tris[occluder[k]], 4).ravel()) in keys
            rows.append((term[j], is_exact, occ, on_exact[j], dist[j] - stored))
    s = np.array(rows, float)
    e, total = s[:, 0], s[:, 0].sum()
    points, rx = s[:, 1] == 0, s[:, 3] == 1
    fast = LOOKUPS["fast"]
    spacing = atlas.bias_abs / (fast.hybrid_spacings if atlas.exact else fast.bias_spacings)
    print(f"{a.scene}: {100 * over.sum() / cov.sum():.2f}% of pixels above 2x of exact; "
          f"{len(s)} wrongly lit pairs there")  # fmt: skip
    print(f"  in points' texels: {e[points].sum() / total:.0%} of their energy "
          f"(exact triangles' texels {e[~points].sum() / total:.0%})")  # fmt: skip
    print(f"  occluder among the exact triangles: {e[s[:, 2] == 1].sum() / total:.0%}")
    print(f"  points' texels, receiver on an exact triangle: {e[points & rx].sum() / total:.0%}")
    gap = np.percentile(s[points & rx, 4], [10, 50, 90])
    metres = " / ".join(f"{g:.2f}" for g in gap)
    spacings = " / ".join(f"{g / spacing:.1f}" for g in gap)
    print(f"  there, the map's depth lies {metres} m in front of the receiver (10th / 50th / "
          f"90th percentile; {spacings} spacings of {spacing:.3f} m); the points' bias: "
          f"{atlas.bias_rel:.0%} + {atlas.bias_abs:.2f} m")  # fmt: skip
    r.release()


if __name__ == "__main__":
    main()
