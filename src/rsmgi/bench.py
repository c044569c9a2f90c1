"""`rsmgi bench`: per-pass GPU milliseconds over many frames of one scene."""

from __future__ import annotations

import datetime
import platform
import statistics
import time

import moderngl

from .gpu import describe
from .pipeline import Renderer
from .scene import Scene
from .settings import RenderSettings


def run_bench(
    ctx: moderngl.Context, scene: Scene, settings: RenderSettings, frames: int, warmup: int
) -> dict:
    renderer = Renderer(ctx, settings)
    timer = renderer.timer
    for _ in range(warmup):
        renderer.render_frame(scene)
    ctx.finish()
    timer.enabled = True
    timer.reset()
    frame_ms = []
    for _ in range(frames):
        ctx.finish()
        t0 = time.perf_counter()
        renderer.render_frame(scene)
        ctx.finish()
        frame_ms.append((time.perf_counter() - t0) * 1e3)
        timer.collect()  # between frames: no stall inside a timed frame
    passes = {name: _stats(v) for name, v in timer.samples.items()}
    info = describe(ctx)
    return {
        "date": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "scene": scene.name,
        "settings": settings.as_dict(),
        "frames": frames,
        "warmup": warmup,
        "timing": timer.method,
        "gpu": info["renderer"],
        "driver": info["version"],
        "host": platform.node(),
        "passes_ms": passes,
        "passes_sum_ms": sum(p["median"] for p in passes.values()),
        "frame_wall_ms": _stats(frame_ms),
    }


def _stats(v: list[float]) -> dict:
    return {"median": statistics.median(v), "min": min(v), "max": max(v)}


def format_table(result: dict) -> str:
    s = result["settings"]
    lines = [
        f"{result['gpu']} | {result['driver']} | {result['timing']}",
        f"scene {result['scene']} {s['width']}x{s['height']} vpls {s['vpls']} "
        f"indirect {s['indirect']} rsm {s['rsm_size']} frames {result['frames']}",
        f"{'pass':<12}{'median ms':>12}{'min':>10}{'max':>10}",
    ]
    for name, p in result["passes_ms"].items():
        lines.append(f"{name:<12}{p['median']:>12.3f}{p['min']:>10.3f}{p['max']:>10.3f}")
    lines.append(f"{'sum':<12}{result['passes_sum_ms']:>12.3f}")
    f = result["frame_wall_ms"]
    lines.append(f"{'frame wall':<12}{f['median']:>12.3f}{f['min']:>10.3f}{f['max']:>10.3f}")
    return "\n".join(lines)
