"""Soak: thousands of frames with the scene rebuilt every frame (new Mesh objects, as
animation and a viewer make them), ISM on. Memory must stay flat.

    python bench/soak.py [--frames 2000] [--json out.json]

Prints the process's resident memory and the live GL objects (counted by GL itself) every
200 frames, and exits 1 if either grows after the first 200 frames: by more than 8 MB of
memory, or by any GL object. On llvmpipe the GPU's memory is the process's memory.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time

from rsmgi import Renderer, RenderSettings
from rsmgi.gpu import create_context
from rsmgi.gpu.resources import live_gl_objects
from rsmgi.scene import load, translate

MAX_GROWTH_MB = 8.0


def rss_mb() -> float:
    with open("/proc/self/statm") as f:
        pages = int(f.read().split()[1])
    return pages * resource.getpagesize() / 2**20


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--frames", type=int, default=2000)
    p.add_argument("--scene", default="spheres")
    p.add_argument("--json", default=None)
    args = p.parse_args()
    ctx = create_context()
    settings = RenderSettings(
        width=64, height=48, vpls=64, rsm_size=128, visibility="ism", ism_points=4096
    )
    rows = []
    t0 = time.perf_counter()
    with Renderer(ctx, settings, scene=load(args.scene)) as renderer:
        for frame in range(1, args.frames + 1):
            scene = load(args.scene)  # new meshes every frame
            scene.meshes[-1].transform = translate((0.001 * (frame % 100), 0.4, 0.35))
            renderer.render_frame(scene)
            if frame % 200 == 0:
                ctx.finish()
                rows.append({"frame": frame, "rss_mb": rss_mb(), "gl": live_gl_objects()})
                print(f"frame {frame:5d}  rss {rows[-1]['rss_mb']:8.1f} MB  gl {rows[-1]['gl']}")
    released = live_gl_objects()
    ctx.release()
    growth = rows[-1]["rss_mb"] - rows[0]["rss_mb"]
    gl_flat = all(r["gl"] == rows[0]["gl"] for r in rows)
    none_left = not any(released.values())
    seconds = time.perf_counter() - t0
    print(
        f"{args.frames} frames in {seconds:.1f} s: memory grew {growth:+.1f} MB after frame "
        f"{rows[0]['frame']} (limit {MAX_GROWTH_MB} MB); GL objects "
        f"{'flat' if gl_flat else 'GREW'}; after release: {released}"
    )
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"rows": rows, "growth_mb": growth, "released": released}, f, indent=2)
    return 0 if growth <= MAX_GROWTH_MB and gl_flat and none_left else 1


if __name__ == "__main__":
    sys.exit(main())
