"""Which VPL sampler by default? (docs/validation.md, "VPL sampling")

    python3 bench/samplers.py [--size 128] [--vpls 1024]

For every built-in scene: the indirect light's mean (luminance, lit pixels) with --vpls N
placed on the grid, jittered and by importance (seeds 0–3 for the random two), against
the same estimator converged (65536 jittered VPLs), all without visibility, so that only
the placement differs.
"""

from __future__ import annotations

import sys

import numpy as np

from rsmgi import Renderer, RenderSettings
from rsmgi.gpu import create_context
from rsmgi.lights.base import LUMINANCE as LUM
from rsmgi.scene import SCENES, load


def indirect(ctx, scene, size: int, **settings) -> np.ndarray:
    with Renderer(ctx, RenderSettings(width=size, height=size, **settings), scene=scene) as r:
        r.render_frame(scene)
        return r.read("indirect") @ LUM


def main() -> None:
    args = sys.argv[1:]
    size = int(args[args.index("--size") + 1]) if "--size" in args else 128
    n = int(args[args.index("--vpls") + 1]) if "--vpls" in args else 1024
    ctx = create_context()
    print(f"| scene | grid {n} | jitter {n} (seeds 0–3) | importance {n} (seeds 0–3) |")
    print("|---|---|---|---|")
    for name in SCENES:
        scene = load(name)
        ref = indirect(ctx, scene, size, vpls=65536, vpl_sampling="jitter", rsm_size=512)
        lit = ref > 0.01 * ref.mean()

        def mean(img: np.ndarray, ref=ref, lit=lit) -> float:
            return img[lit].sum() / ref[lit].sum()

        cells = [f"{mean(indirect(ctx, scene, size, vpls=n, vpl_sampling='grid')):.3f}"]
        for sampler in ("jitter", "importance"):
            m = [
                mean(indirect(ctx, scene, size, vpls=n, vpl_sampling=sampler, seed=s))
                for s in range(4)
            ]
            cells.append(f"{np.mean(m):.3f} ± {np.std(m):.3f}")
        print(f"| {name} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
