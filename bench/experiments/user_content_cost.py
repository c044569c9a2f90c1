"""Twenty-fourth session: frames of scenes shaped like users' content rather than the
built-in ones, looking for cliffs like the compute rasterizer's large-list overflow: many
small meshes (static, and with one of them moving every frame), one very dense mesh, and
a low-poly `atrium`.

    python3 bench/experiments/user_content_cost.py OUT [--size 1920x1080] [--frames 30]

Each case: the GPU frame of rsmgi.bench.run_bench (static), and the wall-clock frame of
back-to-back frames with glFinish after each, in which every moving mesh moves (CPU
submission included: what a viewer's user waits for).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
from proxy_cost import lowpoly_atrium  # bench/experiments is the script's own directory

from rsmgi import Renderer, RenderSettings
from rsmgi.bench import run_bench
from rsmgi.gpu import create_context
from rsmgi.scene import (
    Camera,
    DirectionalLight,
    Material,
    PointLight,
    Scene,
    box,
    quad,
    translate,
    uv_sphere,
)


def room(meshes: list, name: str) -> Scene:
    white = Material((0.75, 0.75, 0.75))
    walls = [
        quad((-5, 0, 5), (10, 0, 0), (0, 0, -10), white, "floor"),
        quad((-5, 0, -5), (10, 0, 0), (0, 4, 0), Material((0.7, 0.3, 0.2)), "back"),
        quad((-5, 0, 5), (0, 0, -10), (0, 4, 0), Material((0.2, 0.6, 0.3)), "left"),
    ]
    return Scene(
        walls + meshes,
        Camera(eye=(4.0, 2.5, 6.0), target=(0.0, 0.8, 0.0), fov_y=60.0),
        [
            DirectionalLight(direction=(-0.4, -1.0, -0.3), irradiance=(3.0, 3.0, 3.0)),
            PointLight(position=(2.0, 3.0, 2.0), intensity=(4.0, 4.0, 4.0)),
        ],
        name=name,
    )


def boxes(n: int) -> Scene:
    rng = np.random.default_rng(0)
    out = []
    for k in range(n):
        m = box((0.3, 0.3, 0.3), Material(tuple(rng.uniform(0.2, 0.9, 3))), f"box{k}")
        m.transform = translate((rng.uniform(-4.5, 4.5), 0.15, rng.uniform(-4.5, 4.5)))
        out.append(m)
    return room(out, f"boxes{n}")


def dense(segments: int) -> Scene:
    s = uv_sphere(1.0, Material((0.8, 0.8, 0.8)), segments, segments // 2, "dense")
    s.transform = translate((0.0, 1.0, 0.0))
    return room([s], f"sphere{len(s.indices)}")


def wall_clock(ctx, scene: Scene, settings: RenderSettings, frames: int, moving: int) -> float:
    r = Renderer(ctx, settings, scene=scene)
    movers = scene.meshes[-moving:] if moving else []
    base = [m.transform.copy() for m in movers]
    for _ in range(3):
        r.render_frame(scene)
    ctx.finish()
    t0 = time.perf_counter()
    for f in range(frames):
        for m, b in zip(movers, base, strict=True):
            m.transform = b @ translate((0.01 * np.sin(f), 0.0, 0.0))
        r.render_frame(scene)
        ctx.finish()
    ms = (time.perf_counter() - t0) * 1e3 / frames
    r.release()
    return ms


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--size", default="1920x1080")
    ap.add_argument("--frames", type=int, default=30)
    ap.add_argument("--vpls", type=int, default=1024)
    ap.add_argument("--skip-dense", action="store_true", help="without the 2M-triangle sphere")
    a = ap.parse_args()
    w, h = (int(v) for v in a.size.split("x"))
    ctx = create_context()
    settings = RenderSettings(width=w, height=h, vpls=a.vpls, indirect="interleaved",
                              visibility="ism")  # fmt: skip
    cases = [
        ("400 boxes", boxes(400), 0),
        ("400 boxes, one moving", boxes(400), 1),
        ("400 boxes, all moving", boxes(400), 400),
        ("2M-triangle sphere", dense(1448), 0),
        ("low-poly atrium", lowpoly_atrium(), 0),
    ]
    if a.skip_dense:
        cases = [c for c in cases if not c[0].startswith("2M")]
    rows = []
    for name, scene, moving in cases:
        static = run_bench(ctx, scene, settings, a.frames, 5) if not moving else None
        gpu = static and (static["frame_gpu_ms"] or {}).get("median")
        submit = static and static["cpu_submit_ms"]["median"]
        wall = wall_clock(ctx, scene, settings, a.frames, moving)
        passes = static and {k: round(v["median"], 3) for k, v in static["passes_ms"].items()}
        rows.append({"case": name, "gpu_ms": gpu, "submit_ms": submit, "wall_ms": wall,
                     "passes_ms": passes})  # fmt: skip
        print(f"| {name} | {gpu} | {submit} | {wall:.3f} | {passes} |", flush=True)
    (Path(a.out) / "user_content.json").parent.mkdir(parents=True, exist_ok=True)
    (Path(a.out) / "user_content.json").write_text(json.dumps(rows, indent=1))
    print(sys.argv, file=sys.stderr)


if __name__ == "__main__":
    main()
