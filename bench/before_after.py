"""Frame costs of two source trees on the same GPU, in one run (docs/benchmarks.md).

    python3 bench/before_after.py OUT_DIR BEFORE_SRC [--frames 20] -- CONFIG [-- CONFIG ...]

Each CONFIG is a list of `rsmgi bench` flags; every config runs on BEFORE_SRC (its `src`
directory, e.g. from `git archive REV src`) and on this checkout (or AFTER_SRC, where that
variable names another tree), alternating, and the
per-stage medians land in OUT_DIR/before_after.json and a Markdown table on stdout:
config, tree, sum of the passes' medians, the frame GPU median (– on llvmpipe), passes.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path


def bench(src: str, flags: list[str], frames: int, out: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": f"{src}:{os.environ.get('PYTHONPATH', '')}"}
    cmd = [
        sys.executable,
        "-m",
        "rsmgi",
        "bench",
        *flags,
        "--frames",
        str(frames),
        "--json",
        str(out),
    ]
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL)
    return json.loads(out.read_text())


def main() -> None:
    out = Path(sys.argv[1])
    before = sys.argv[2]
    args = sys.argv[3:]
    frames = int(args[args.index("--frames") + 1]) if "--frames" in args else 20
    configs, current = [], None
    for a in args:
        if a == "--":
            current = []
            configs.append(current)
        elif current is not None:
            current.append(a)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for i, flags in enumerate(configs):
        after = os.environ.get("AFTER_SRC", str(Path("src").resolve()))
        for label, src in (("before", before), ("after", after)):
            r = bench(src, flags, frames, out / f"{i}-{label}.json")
            passes = {k: v["median"] for k, v in r["passes_ms"].items()}
            rows.append(
                {"config": " ".join(flags), "tree": label, "passes_ms": passes, "gpu": r["gpu"]}
            )
            line = " ".join(f"{k} {v:.3f}" for k, v in passes.items())
            frame = (r.get("frame_gpu_ms") or {}).get("median")  # None on llvmpipe
            rows[-1]["frame_gpu_ms"] = frame
            whole = f"{frame:.3f}" if frame is not None else "–"
            print(
                f"| {' '.join(flags)} | {label} | {sum(passes.values()):.3f} | {whole} | {line} |",
                flush=True,
            )
    (out / "before_after.json").write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
