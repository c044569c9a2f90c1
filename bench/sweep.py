"""Benchmark sweep for docs/benchmarks.md: many configs in one process and one context.

    python3 bench/sweep.py OUT_DIR [--quick] [--tiles]

Writes OUT_DIR/sweep.json (every `rsmgi bench` result, rewritten after each config so a
time-out keeps what was measured) and OUT_DIR/sweep.md (a table). --tiles instead times
the tiled gather for several work-group shapes (RSMGI_GATHER_TILE) in subprocesses.
"""

from __future__ import annotations

import itertools
import json
import os
import subprocess
import sys
from pathlib import Path

from rsmgi import RenderSettings
from rsmgi.bench import run_bench
from rsmgi.gpu import create_context, describe
from rsmgi.scene import load

PASSES = (
    "rsm",
    "gbuffer",
    "rsm+gbuffer",  # the two together with the compute rasterizer (docs/architecture.md)
    "direct",
    "vpls",
    "downsample",
    "indirect",
    "filter",
    "upsample",
    "compose",
)


def table(results: list[dict]) -> str:
    lines = [
        "| scene | size | VPLs | indirect | " + " | ".join(PASSES) + " | frame GPU | frame wall |",
        "|" + "---|" * (len(PASSES) + 6),
    ]
    for r in results:
        s, p = r["settings"], r["passes_ms"]
        cells = [f"{p[k]['median']:.3f}" if k in p else "–" for k in PASSES]
        gpu = r["frame_gpu_ms"]["median"] if r["frame_gpu_ms"] else float("nan")
        mode = s["indirect"]
        if s["indirect_scale"] != 1:
            mode += f" ×{s['indirect_scale']:g} res"
        if s["vpl_sampling"] != "grid":
            mode += f", {s['vpl_sampling']}"
        if s["indirect"] == "interleaved" and s["interleave"] != 4:
            mode += f", K={s['interleave']}"
        lines.append(
            f"| {r['scene']} | {s['width']}×{s['height']} | {s['vpls']} | "
            f"{mode} | " + " | ".join(cells) + f" | {gpu:.3f} | {r['frame_wall_ms']:.3f} |"
        )
    return "\n".join(lines) + "\n"


def sweep(out: Path, quick: bool) -> None:
    ctx = create_context()
    sizes = [(320, 240)] if quick else [(1280, 720), (1920, 1080)]
    counts = [256] if quick else [1024, 4096, 16384]
    # The compute modes first: a time-out then costs only splat rows.
    configs = [
        (scene, size, n, mode, {})
        for modes in (("interleaved", "tiled"), ("splat", "splat-gs"))
        for scene, size, n, mode in itertools.product(("cornell", "spheres"), sizes, counts, modes)
    ]
    # A few variants at the headline setting.
    extras = [{"indirect_scale": 0.5}, {"vpl_sampling": "importance"}, {"interleave": 8}]
    for i, extra in enumerate(extras):
        for mode in ("interleaved",) if "interleave" in extra else ("interleaved", "tiled"):
            configs.insert(
                2 * len(sizes) * len(counts) * 2 + 2 * i,
                ("cornell", sizes[-1], counts[0], mode, extra),
            )
    results = []
    for scene_name, (w, h), n, mode, extra in configs:
        splat = mode.startswith("splat")
        pairs = n * w * h
        frames = (1 if pairs > 8e9 else 2 if pairs > 2e9 else 5) if splat else 20
        s = RenderSettings.from_kwargs(width=w, height=h, vpls=n, indirect=mode, **extra)
        r = run_bench(ctx, load(scene_name), s, frames=frames, warmup=1 if splat else 3)
        results.append(r)
        p = r["passes_ms"]
        print(
            f"{scene_name} {w}x{h} {n} {mode}: indirect {p['indirect']['median']:.3f} ms "
            f"frame GPU {(r['frame_gpu_ms'] or {}).get('median', float('nan')):.3f} ms",
            flush=True,
        )
        (out / "sweep.json").write_text(
            json.dumps({"info": describe(ctx), "runs": results}, indent=2)
        )
        (out / "sweep.md").write_text(table(results))


def tiles(out: Path) -> None:
    shapes = ["16,8,2", "16,16,1", "8,8,4", "16,8,4", "32,4,2", "16,4,4", "32,8,1"]
    rows = []
    for shape in shapes:
        for mode in ("tiled", "interleaved"):
            env = {**os.environ, "RSMGI_GATHER_TILE": shape}
            json_path = out / "tile.json"
            cmd = [
                sys.executable,
                "-m",
                "rsmgi",
                "bench",
                "--scene",
                "cornell",
                "--width",
                "1920",
                "--height",
                "1080",
                "--vpls",
                "1024",
                "--indirect",
                mode,
                "--frames",
                "20",
                "--json",
                str(json_path),
            ]
            subprocess.run(cmd, env=env, check=True, capture_output=True)
            r = json.loads(json_path.read_text())
            ms = r["passes_ms"]["indirect"]["median"]
            rows.append(f"| {shape} | {mode} | {ms:.3f} |")
            print(rows[-1], flush=True)
    (out / "tiles.md").write_text(
        "| TILE_X,TILE_Y,PIXELS | mode | indirect ms |\n|---|---|---|\n" + "\n".join(rows) + "\n"
    )


if __name__ == "__main__":
    target = Path(sys.argv[1])
    target.mkdir(parents=True, exist_ok=True)
    if "--tiles" in sys.argv:
        tiles(target)
    else:
        sweep(target, "--quick" in sys.argv)
