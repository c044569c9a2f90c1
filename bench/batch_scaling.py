"""Throughput of `rsmgi batch` by executor and worker count (docs/scaling.md).

    python3 bench/batch_scaling.py OUT_DIR [--frames 24] [--size 320x240] [--vpls 256]
                                   [--workers 1,2] [--executors local,ray] [--scene cornell]
                                   [--visibility none|ism]

The job: one scene, --frames variants that differ in their seed (a dataset of
independent frames), interleaved gather. Per run: wall seconds including start-up, the
time to the first finished frame (process or actor start, context, shader compiles),
frames/s after it, and the per-frame seconds the manifest records, with their medians
split into set-up / render and read-back / display image / PNG encode and write, and
which cards rendered the frames (the manifest's GL renderer, EGL device and PCI bus id,
with their frame counts: N workers on N GPUs must name N cards).
"""

from __future__ import annotations

import argparse
import json
import shutil
import statistics
import time
from collections import Counter
from pathlib import Path

from rsmgi.batch import MANIFEST, load_jobs, run

SPLIT = ("setup_s", "render_s", "display_s", "write_s")  # the manifest's timings


def job(path: Path, a) -> Path:
    w, h = a.size.split("x")
    lines = [
        f"[settings]\nwidth = {w}\nheight = {h}\nvpls = {a.vpls}\n",
        f'indirect = "interleaved"\nvisibility = "{a.visibility}"\n',
        f'[[item]]\nsource = "{a.scene}"\n',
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
    p.add_argument("--visibility", default="none")
    p.add_argument("--json", type=Path, help="where scaling.json goes (default OUT_DIR)")
    a = p.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    frames = load_jobs(job(a.out / "jobs.toml", a))
    rows = []
    result = a.json or a.out / "scaling.json"
    print(
        "| executor | workers | frames | wall (s) | to the first frame (s) | frames/s after it "
        "| seconds per frame | set-up / render / display / write | cards |",
        flush=True,
    )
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
            lines = [json.loads(x) for x in (out / MANIFEST).read_text().splitlines()]
            split = {k: statistics.median(x["timings"][k] for x in lines) for k in SPLIT}
            cards = Counter(f"{x['gpu']} @ {x.get('pci_bus_id')}" for x in lines)
            rows.append({"executor": executor, "workers": n, "frames": s.rendered,
                         "wall_s": wall, "first_s": first, "frames_per_s": rate,
                         "frame_s_median": statistics.median(x["seconds"] for x in lines),
                         "split_s_median": split, "cards": dict(cards)})  # fmt: skip
            print(f"| {executor} | {n} | {s.rendered} | {wall:.1f} | {first:.1f} | "
                  f"{rate:.2f} | {rows[-1]['frame_s_median']:.3f} | "
                  + " / ".join(f"{split[k]:.3f}" for k in SPLIT) + " | "
                  + "; ".join(f"{c}: {k}" for c, k in cards.items()) + " |",
                  flush=True)  # fmt: skip
            result.write_text(json.dumps(rows, indent=1))  # after each run: a cut-off keeps it


if __name__ == "__main__":
    main()
