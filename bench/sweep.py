"""Benchmark sweep for docs/benchmarks.md: every config in one process, one context.

    python3 bench/sweep.py OUT_DIR [--quick]

Writes OUT_DIR/sweep.json (every `rsmgi bench` result) and OUT_DIR/sweep.md (a table),
and renders each built-in scene to OUT_DIR/<scene>.exr for a cross-driver comparison.
"""

from __future__ import annotations

import itertools
import json
import sys
from pathlib import Path

from rsmgi import Renderer, RenderSettings
from rsmgi.bench import run_bench
from rsmgi.gpu import create_context, describe
from rsmgi.image_io import write_exr
from rsmgi.scene import load


def main() -> None:
    out = Path(sys.argv[1])
    quick = "--quick" in sys.argv
    out.mkdir(parents=True, exist_ok=True)
    ctx = create_context()
    sizes = [(320, 240)] if quick else [(1280, 720), (1920, 1080)]
    vpls = [256] if quick else [1024, 4096]
    results = []
    for scene_name, (w, h), n, mode in itertools.product(
        ("spheres", "cornell"), sizes, vpls, ("splat", "splat-gs")
    ):
        s = RenderSettings.from_kwargs(width=w, height=h, vpls=n, indirect=mode)
        r = run_bench(ctx, load(scene_name), s, frames=5 if quick else 20, warmup=2)
        results.append(r)
        p = r["passes_ms"]
        print(
            f"{scene_name} {w}x{h} {n} {mode}: indirect {p['indirect']['median']:.2f} ms, "
            f"frame {r['frame_wall_ms']['median']:.2f} ms",
            flush=True,
        )
    (out / "sweep.json").write_text(json.dumps({"info": describe(ctx), "runs": results}, indent=2))
    lines = [
        "| scene | size | VPLs | indirect | rsm | gbuffer | direct | vpls | indirect ms |"
        " compose | passes sum | frame wall |",
        "|" + "---|" * 12,
    ]
    for r in results:
        s, p = r["settings"], r["passes_ms"]
        cells = [
            p[k]["median"] for k in ("rsm", "gbuffer", "direct", "vpls", "indirect", "compose")
        ]
        lines.append(
            f"| {r['scene']} | {s['width']}×{s['height']} | {s['vpls']} | "
            f"{s['indirect']} | "
            + " | ".join(f"{c:.3f}" for c in cells)
            + f" | {r['passes_sum_ms']:.3f} | {r['frame_wall_ms']['median']:.3f} |"
        )
    (out / "sweep.md").write_text("\n".join(lines) + "\n")
    for name in ("spheres", "cornell", "wall"):
        renderer = Renderer(ctx, RenderSettings(width=160, height=120, vpls=256))
        renderer.render_frame(load(name))
        write_exr(out / f"{name}.exr", renderer.read())


if __name__ == "__main__":
    main()
