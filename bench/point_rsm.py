"""Cube or dual paraboloid for a point light's RSM? (docs/technique.md)

    python bench/point_rsm.py [--spp 256] [--size 96]

For both `--point-rsm` variants, on the scene's own large triangles and on the same scene
with every triangle split into 256: the RSM's total flux in a closed box against the exact
4πIρ, the room's direct light (point light only) against Mitsuba, and the RSM stage's time.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

sys.path.insert(0, "tests")
from rsmgi import Renderer, RenderSettings
from rsmgi.gpu import create_context
from rsmgi.passes.stage import in_power_units
from rsmgi.pipeline import read_texture
from rsmgi.reference.mitsuba_backend import choose_variant, render_reference
from rsmgi.scene import Mesh, PointLight, load
from test_lights import closed_box


def split(mesh: Mesh, levels: int) -> Mesh:
    """Every triangle into 4^levels (midpoint subdivision)."""
    p, n, tris = list(mesh.positions.astype(np.float64)), list(mesh.normals), mesh.indices
    for _ in range(levels):
        out = []
        for a, b, c in tris:
            mids = []
            for u, v in ((a, b), (b, c), (c, a)):
                p.append((p[u] + p[v]) / 2)
                n.append(n[u])
                mids.append(len(p) - 1)
            ab, bc, ca = mids
            out += [[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]
        tris = np.array(out)
    m = Mesh(np.array(p), np.array(n), tris, mesh.material, name=mesh.name)
    m.transform = mesh.transform
    return m


def rsm_ms(r: Renderer, scene, frames: int = 5) -> float:
    r.render_frame(scene)
    r.ctx.finish()
    t0 = time.perf_counter()
    for _ in range(frames):
        r.stage("rsm").execute(r.frame)
    r.ctx.finish()
    return (time.perf_counter() - t0) * 1e3 / frames


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--spp", type=int, default=256)
    p.add_argument("--size", type=int, default=96)
    args = p.parse_args()
    ctx = create_context()
    room = load("room")
    room.lights = room.lights[:1]
    ref = render_reference(room, args.size, args.size, args.spp, "direct")
    mask = ref.mean(-1) > 0.01 * ref.mean()
    intensity, albedo = np.array([1.0, 2.0, 3.0]), np.array([0.6, 0.3, 0.9])
    print(f"{ctx.info['GL_RENDERER']}; Mitsuba {choose_variant()} {args.spp} spp")
    print("| triangles | RSM | box flux / 4πIρ | room direct ratio R G B | rel L1 | RSM ms |")
    print("|---|---|---|---|---|---|")
    for levels in (0, 4):
        for variant in ("cube", "paraboloid"):
            settings = RenderSettings(
                width=args.size, height=args.size, vpls=64, gi=False, point_rsm=variant
            )
            with Renderer(ctx, settings) as r:
                box = closed_box(PointLight((0.1, -0.2, 0.15), tuple(intensity)), tuple(albedo))
                box.meshes = [split(m, levels) for m in box.meshes]
                r.render_frame(box)
                flux = read_texture(r.frame.rsm.flux).reshape(-1, 3).astype(np.float64).sum(0)
                flux *= in_power_units(r.frame)  # the RSM holds power-scaled flux
                box_ratio = (flux / (4 * np.pi * intensity * albedo)).mean()
                scene = load("room")
                scene.lights = scene.lights[:1]
                scene.meshes = [split(m, levels) for m in scene.meshes]
                r.render_frame(scene)
                d = r.read("direct")
                ratio = d[mask].sum(0) / ref[mask].sum(0)
                l1 = np.abs(d - ref)[mask].sum() / ref[mask].sum()
                ms = rsm_ms(r, scene)
                tris = sum(len(m.indices) for m in scene.meshes)
            print(
                f"| {tris} | {variant} | {box_ratio:.3f} | "
                f"{' '.join(f'{v:.3f}' for v in ratio)} | {l1:.3f} | {ms:.1f} |"
            )


if __name__ == "__main__":
    main()
