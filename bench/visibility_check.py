"""How much of rsmgi's indirect error is missing VPL visibility? (docs/validation.md)

    python3 bench/visibility_check.py [--size 96] [--vpls 1024] [--spp 512]

Reads back rsmgi's G-buffer and VPLs, sums the VPL estimator in numpy once as rsmgi does
(no visibility) and once with exact visibility (ray casting every pixel–VPL pair against
the scene's triangles; spheres analytically), and compares both with Mitsuba's indirect.
"""

from __future__ import annotations

import sys

import numpy as np

sys.path.insert(0, "tests")
from helpers import brute_force_irradiance, gbuffer_arrays
from rsmgi import Renderer, RenderSettings
from rsmgi.gpu import create_context
from rsmgi.passes.stage import in_power_units
from rsmgi.reference.compare import render_references
from rsmgi.reference.raycast import blocked as triangles_block
from rsmgi.scene import load


def occluders(scene):
    tris, spheres = [], []
    for m in scene.meshes:
        if m.name.endswith("sphere"):
            c = m.transform[:3, 3].astype(np.float64)
            # Slightly inside the tessellated surface, so that its own points are outside.
            spheres.append((c, 0.99 * float(np.linalg.norm(m.positions, axis=1).min())))
        else:
            tris.append(m.world_positions()[m.indices].astype(np.float64))
    return (np.concatenate(tris) if tris else np.zeros((0, 3, 3))), spheres


def blocked(o, d, t_max, tris, spheres):
    """Rays o + t·d, 0 < t < t_max, hitting any triangle or sphere."""
    hit = triangles_block(o, d, t_max, tris)
    for c, r in spheres:
        oc = o - c
        b = (oc * d).sum(-1)
        disc = b * b - ((oc * oc).sum(-1) - r * r)
        sq = np.sqrt(np.maximum(disc, 0))
        for t in (-b - sq, -b + sq):
            hit |= (disc > 0) & (t > 1e-4) & (t < t_max - 1e-4)
    return hit


def visible_irradiance(gb, vpls, clamp, tris, spheres):
    P = gb["position"][gb["covered"]] + gb["normal"][gb["covered"]] * 1e-3
    E = np.zeros_like(P)
    for pos, nrm, flux, _radius in zip(
        vpls["position"], vpls["normal"], vpls["flux"], vpls["radius"], strict=True
    ):
        if not flux.any():
            continue
        y = pos + nrm * 1e-3
        d = y - P
        dist = np.linalg.norm(d, axis=1)
        w = d / dist[:, None]
        n = gb["normal"][gb["covered"]]
        cos_x = np.maximum((n * w).sum(-1), 0)
        cos_v = np.maximum(-(w * nrm).sum(-1), 0)
        live = (cos_x > 0) & (cos_v > 0)
        vis = np.zeros(len(P), bool)
        vis[live] = ~blocked(P[live], w[live], dist[live], tris, spheres)
        term = cos_x * cos_v / (np.pi * np.maximum(dist**2, clamp**2)) * vis
        E += flux * term[:, None]
    out = np.zeros_like(gb["position"])
    out[gb["covered"]] = E
    return out


def main() -> None:
    args = sys.argv[1:]
    size = int(args[args.index("--size") + 1]) if "--size" in args else 96
    n = int(args[args.index("--vpls") + 1]) if "--vpls" in args else 1024
    spp = int(args[args.index("--spp") + 1]) if "--spp" in args else 512
    ctx = create_context()
    print("| scene | rsmgi indirect / reference | same VPLs + exact visibility / reference |")
    print("|---|---|---|")
    for name in ("cornell", "wall"):
        scene = load(name)
        ref = render_references(scene, size, size, spp).component("indirect")
        ref = 0.5 * (ref[0] + ref[1])
        # The global clamp that the numpy sums use (and no near field), so that the first
        # sum is rsmgi's own image.
        clamp = 0.02 * scene.bounding_sphere()[1]
        settings = RenderSettings(width=size, height=size, vpls=n, clamp_distance=clamp)
        r = Renderer(ctx, settings, scene=scene)
        r.render_frame(scene)
        gb, vpls = gbuffer_arrays(r), r.frame.vpls.read()
        vpls["flux"] = vpls["flux"] * in_power_units(r.frame)  # the buffer's are power-scaled
        albedo = gb["albedo"] / np.pi
        plain = albedo * brute_force_irradiance(gb, vpls, clamp, cut=False)  # tiled: no cut
        tris, spheres = occluders(scene)
        seen = albedo * visible_irradiance(gb, vpls, clamp, tris, spheres)
        rsmgi_img = r.read("indirect")
        assert np.allclose(plain, rsmgi_img, rtol=1e-3, atol=1e-4 * plain.max())
        a, b = (x.sum((0, 1)) / ref.sum((0, 1)) for x in (plain, seen))
        fmt = lambda v: " ".join(f"{x:.3f}" for x in v)  # noqa: E731
        print(f"| {name} | {fmt(a)} | {fmt(b)} |", flush=True)


if __name__ == "__main__":
    main()
