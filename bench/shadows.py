"""Shadow leaks and shadow acne of the direct light against exact visibility
(docs/validation.md, "Shadows").

    python3 bench/shadows.py [--size 256]

* leak: `skylight` (a closed room lit by a sun through a skylight). The exact direct
  light of every G-buffer pixel is ray cast (rsmgi.reference.raycast); leaked =
  Σ max(rsmgi − exact, 0) / Σ exact (in luminance), and the part of it more than 3 pixels
  from any truly lit pixel (the junctions); missing = Σ max(exact − rsmgi, 0) / Σ exact;
  at RSM 512, 1024 and 2048.
* acne: a 6 × 6 m plane under a sun at 10°–80° incidence, and a lone tessellated sphere;
  the share of their lit pixels below 0.9× the analytic irradiance.
"""

from __future__ import annotations

import sys

import numpy as np

sys.path.insert(0, "tests")
from helpers import direct_and_exact, gbuffer_arrays, lone_sphere, tilted_plane
from rsmgi import Renderer, RenderSettings
from rsmgi.gpu import create_context
from rsmgi.lights.base import LUMINANCE as LUM
from rsmgi.reference.raycast import leak_metrics
from rsmgi.scene import Scene, load


def leak(ctx, scene: Scene, size: int, rsm: int) -> dict:
    ours, exact, _ = direct_and_exact(ctx, scene, size, size * 3 // 4, rsm)
    return leak_metrics(ours @ LUM, exact @ LUM)


def acne(ctx, incidence: float, size: int, rsm: int = 512) -> float:
    ours, exact, _ = direct_and_exact(ctx, tilted_plane(incidence), size, size, rsm)
    lit = exact[..., 1] > 0
    return float((ours[..., 1][lit] < 0.9 * exact[..., 1][lit]).mean())


def sphere_acne(ctx, size: int, rsm: int = 512) -> float:
    """Share of the sphere's pixels lit at under 80° incidence that fall below 0.9× the
    unshadowed irradiance."""
    scene = lone_sphere()
    r = Renderer(ctx, RenderSettings(width=size, height=size, rsm_size=rsm, gi=False))
    r.render_frame(scene)
    gb = gbuffer_arrays(r)
    toward = -np.asarray(scene.light.direction)
    cos = (gb["normal"] @ toward) * gb["covered"]
    exact = gb["albedo"][..., 1] / np.pi * cos
    ours = r.read("direct")[..., 1]
    r.release()
    lit = cos > np.cos(np.radians(80))
    return float((ours[lit] < 0.9 * exact[lit]).mean())


def main() -> None:
    args = sys.argv[1:]
    size = int(args[args.index("--size") + 1]) if "--size" in args else 256
    ctx = create_context()
    print("| RSM | leaked at junctions | leaked in all | missing |\n|---|---|---|---|")
    for rsm in (512, 1024, 2048):
        m = leak(ctx, load("skylight"), size, rsm)
        print(
            f"| {rsm}² | {m['junctions']:.4f} | {m['leaked']:.4f} | {m['missing']:.4f} |",
            flush=True,
        )
    print("\n| surface, incidence | pixels below 0.9× analytic |\n|---|---|")
    for inc in (10, 30, 50, 70, 80):
        print(f"| plane, {inc}° | {acne(ctx, inc, size):.5f} |", flush=True)
    print(f"| sphere (up to 80°) | {sphere_acne(ctx, size):.5f} |", flush=True)


if __name__ == "__main__":
    main()
