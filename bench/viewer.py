"""The viewer's cost over a bare frame (docs/benchmarks.md, "The viewer").

    python3 bench/viewer.py OUT.json [--size 1920x1080] [--frames 100] [--scene cornell]
                            [--panel on|off] [rsmgi render flags ...]

On one EGL context (no window: the GPU machine has no display, so the viewer draws into
an offscreen framebuffer of the window's size, `rsmgi view --offscreen`): `rsmgi bench`'s
measurement of the bare frame, then the viewer's frames with its panel and timing graph
shown: the GPU time of each pass (GL timer queries read two frames late, as the viewer
reads them), one query around each whole viewer frame, and back-to-back wall clock.
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
from rsmgi.bench import GpuPad, pad_ms_for, run_bench
from rsmgi.cli import _settings, build_parser
from rsmgi.gpu.context import is_software
from rsmgi.gpu.window import OffscreenSurface
from rsmgi.scene import load
from rsmgi.viewer.app import Viewer

DT = 1.0 / 60.0


def viewer_frames(viewer: Viewer, frames: int, warmup: int) -> dict:
    """The viewer's passes and whole frames. On a GPU each timed frame follows a pad of
    dummy GPU work that outlasts its submission (as `rsmgi bench` does), so the queries
    measure the GPU's work and not its waits for Python's commands; the wall clock of
    back-to-back frames is measured without it."""
    ctx = viewer.ctx
    submit = []
    for _ in range(warmup):
        ctx.finish()
        t0 = time.perf_counter()
        viewer.draw(DT)
        submit.append((time.perf_counter() - t0) * 1e3)
    ctx.finish()
    viewer.keep_s = 1e9
    viewer.history.clear()
    viewer.frames = 0  # a software renderer times every 10th frame from here
    software = is_software(ctx)
    pad = None if software else GpuPad(ctx, pad_ms_for(submit))
    for _ in range(frames):
        if pad:
            pad.run()
        viewer.draw(DT)
    ctx.finish()
    viewer._collect_timings()
    viewer.renderer.timer.collect_late(0)
    passes = viewer.pass_history()
    out = {"passes_ms": {n: statistics.median(v.tolist()) for n, v in passes.items()}}
    out["submit_ms"] = statistics.median(submit[1:]) if len(submit) > 1 else None
    if pad:
        if (error := ctx.error) != "GL_NO_ERROR":
            raise RuntimeError(f"{error} while timing the viewer's passes")
        qs = [ctx.query(time=True) for _ in range(frames)]
        viewer.time_passes = False  # a frame's query cannot hold the passes' own
        try:
            for q in qs:
                pad.run()
                with q:
                    viewer.draw(DT)
            ctx.finish()
        finally:
            viewer.time_passes = True
        if (error := ctx.error) != "GL_NO_ERROR":
            raise RuntimeError(f"{error} while timing whole viewer frames")
        out["frame_gpu_ms"] = statistics.median(q.elapsed / 1e6 for q in qs)
    ctx.finish()
    t0 = time.perf_counter()
    for _ in range(frames):
        viewer.draw(DT)
    ctx.finish()
    out["frame_wall_ms"] = (time.perf_counter() - t0) * 1e3 / frames
    return out


REBUILDS = ({"vpls": 256}, {"vpls": 4096}, {"visibility": "ism"}, {"indirect": "interleaved"},
            {"visibility": "none", "indirect": "tiled", "vpls": 1024})  # fmt: skip


def rebuilds(viewer: Viewer) -> list[dict]:
    """Build-time widget changes: the new stages and their first frame, each."""
    out = []
    for change in REBUILDS:
        t0 = time.perf_counter()
        for name, value in change.items():
            viewer.set(name, value)
        viewer.draw(DT)
        viewer.ctx.finish()
        total = (time.perf_counter() - t0) * 1e3
        out.append({"change": change, "rebuild_ms": viewer.rebuild_ms, "with_frame_ms": total})
    return out


def main() -> None:
    argv = sys.argv[1:]
    out_path = Path(argv.pop(0))

    def take(flag: str, default: str) -> str:
        if flag in argv:
            i = argv.index(flag)
            value = argv[i + 1]
            del argv[i : i + 2]
            return value
        return default

    w, h = (int(v) for v in take("--size", "1920x1080").split("x"))
    frames, panel = int(take("--frames", "100")), take("--panel", "on") == "on"
    args = build_parser().parse_args(["render", *argv, "--width", str(w), "--height", str(h),
                                      "--out", "unused.png"])  # fmt: skip
    args.argv = argv
    settings = _settings(args)
    surface = OffscreenSurface((w, h))
    result = {"size": [w, h], "panel": panel, "settings": settings.as_dict()}
    scene = load(args.model or args.scene)
    result["bench"] = run_bench(surface.ctx, scene, settings, frames, 10)
    viewer = Viewer(surface, args.model or args.scene, settings)
    viewer.options.panel = panel
    result["viewer"] = viewer_frames(viewer, frames, 10)
    result["rebuild_ms"] = rebuilds(viewer)
    viewer.release()
    surface.destroy()
    b, v = result["bench"], result["viewer"]
    print(f"bare frame: GPU {b['frame_gpu_ms'] and b['frame_gpu_ms']['median']} ms, "
          f"wall {b['frame_wall_ms']:.3f} ms; passes sum {b['passes_sum_ms']:.3f}")  # fmt: skip
    print(f"viewer:     GPU {v.get('frame_gpu_ms')} ms, wall {v['frame_wall_ms']:.3f} ms, "
          f"submit {v['submit_ms']} ms")  # fmt: skip
    print("viewer passes: " + ", ".join(f"{k} {x:.3f}" for k, x in v["passes_ms"].items()))
    for r in result["rebuild_ms"]:
        print(
            f"rebuild {r['change']}: {r['rebuild_ms']:.0f} ms (+ frame: {r['with_frame_ms']:.0f})"
        )
    out_path.parent.mkdir(parents=True, exist_ok=True)
    out_path.write_text(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
