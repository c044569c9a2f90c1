"""Throughput of `rsmgi batch` by executor and worker count (docs/scaling.md).

    python3 bench/batch_scaling.py OUT_DIR [--frames 24] [--size 320x240] [--vpls 256]
                                   [--workers 1,2] [--executors local,ray] [--scene cornell]

The job: one scene, --frames variants that differ in their seed (a dataset of
independent frames), interleaved gather. Per run: wall seconds including start-up, the
time to the first finished frame (process or actor start, context, shader compiles),
frames/s after it, and the per-frame seconds the manifest records.
"""

from __future__ import annotations

import argparse
import json
import shutil
import time
from pathlib import Path

from rsmgi.batch import MANIFEST, load_jobs, run


def job(path: Path, a) -> Path:
    w, h = a.size.split("x")
    lines = [
        f"[settings]\nwidth = {w}\nheight = {h}\nvpls = {a.vpls}\n",
        f'indirect = "interleaved"\n[[item]]\nsource = "{a.scene}"\n',
    ]
    lines += [f'[[item.variant]]\nname = "s{k}"\nseed = {k}\n' for k in range(a.frames)]
    path.write_text("".join(lines))
    return path


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("out", type=Path)
    p.add_argument("--frames", type=int, default=24)
    p.add_argument("--size", default="320x240")
    p.add_argument("--vpls", type=int, default=256)
    p.add_argument("--scene", default="cornell")
    p.add_argument("--workers", default="1,2")
    p.add_argument("--executors", default="local,ray")
    a = p.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    frames = load_jobs(job(a.out / "jobs.toml", a))
    rows = []
    for executor in a.executors.split(","):
        for n in (int(v) for v in a.workers.split(",")):
            out = a.out / f"{executor}-{n}"
            shutil.rmtree(out, ignore_errors=True)
            t0 = time.time()
            s = run(frames, out, n, executor)
            wall = time.time() - t0
            done = [p.stat().st_mtime for p in out.glob("*.png")]
            first = min(done) - t0
            rate = (len(done) - 1) / max(max(done) - min(done), 1e-9)
            per = [json.loads(x)["seconds"] for x in (out / MANIFEST).read_text().splitlines()]
            rows.append({"executor": executor, "workers": n, "frames": s.rendered,
                         "wall_s": wall, "first_s": first, "frames_per_s": rate,
                         "frame_s_median": sorted(per)[len(per) // 2]})  # fmt: skip
            print(f"| {executor} | {n} | {s.rendered} | {wall:.1f} | {first:.1f} | "
                  f"{rate:.2f} | {rows[-1]['frame_s_median']:.3f} |", flush=True)  # fmt: skip
    (a.out / "scaling.json").write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
