"""Twenty-fourth session: what the imperfect shadow maps cost when every triangle of a
low-poly `atrium` (as shadow proxies would make it) is exact, at 32² and 64² maps; every
pass's median, which also showed the compute rasterizer's large-list overflow on it.

    python3 bench/experiments/proxy_cost.py OUT [--size 1920x1080] [--frames 20] [--cases a,b]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from rsmgi import RenderSettings
from rsmgi.bench import run_bench
from rsmgi.gpu import create_context
from rsmgi.scene import atrium as atrium_module
from rsmgi.scene import load


def lowpoly_atrium():
    """atrium with 12-sided straight columns, 8-segment arches and 4×6 banners."""
    saved = (atrium_module.column.__defaults__, atrium_module.arch.__defaults__,
             atrium_module.banner.__defaults__)  # fmt: skip
    atrium_module.column.__defaults__ = (12, 1)
    atrium_module.arch.__defaults__ = (8,)
    atrium_module.banner.__defaults__ = (1.1, 2.4, 4, 6, 0.0)
    try:
        return atrium_module.atrium()
    finally:
        (atrium_module.column.__defaults__, atrium_module.arch.__defaults__,
         atrium_module.banner.__defaults__) = saved  # fmt: skip


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--size", default="1920x1080")
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--vpls", type=int, default=1024)
    ap.add_argument("--cases", default="", help="comma-separated substrings: run only those")
    a = ap.parse_args()
    w, h = (int(v) for v in a.size.split("x"))
    ctx = create_context()
    low = lowpoly_atrium()
    n_low = sum(len(m.indices) for m in low.meshes)
    print("lowpoly triangles", n_low, file=sys.stderr)
    base = dict(width=w, height=h, vpls=a.vpls, indirect="interleaved", visibility="ism")
    cases = [
        ("warm-up (clocks)", load("atrium"), {}),
        ("atrium default", load("atrium"), {}),
        ("lowpoly 1024 tri 32", low, {}),
        ("lowpoly all 32", low, {"ism_triangles": n_low}),
        ("lowpoly all 64", low, {"ism_triangles": n_low, "ism_size": 64}),
        ("lowpoly 2048 tri 64", low, {"ism_triangles": 2048, "ism_size": 64}),
        ("cornell default", load("cornell"), {}),
        ("cornell 64", load("cornell"), {"ism_size": 64}),
        ("shelf default", load("shelf"), {}),
        ("shelf 64", load("shelf"), {"ism_size": 64}),
    ]
    wanted = [c for c in a.cases.split(",") if c]
    cases = [
        c for c in cases if not wanted or c[0].startswith("warm") or any(w in c[0] for w in wanted)
    ]
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for name, scene, extra in cases:
        r = run_bench(ctx, scene, RenderSettings(**base, **extra), a.frames, 5)
        passes = {k: round(v["median"], 3) for k, v in r["passes_ms"].items()}
        frame = (r["frame_gpu_ms"] or {}).get("median", r["frame_wall_ms"])
        keep = ("gpu", "driver", "date", "resolved")
        rows.append({"case": name, "frame_ms": frame, "passes_ms": passes}
                    | {k: r[k] for k in keep})  # fmt: skip
        print(f"| {name} | {frame:.3f} | {passes} |", flush=True)
    (out / "proxy_cost.json").write_text(json.dumps(rows, indent=1))


if __name__ == "__main__":
    main()
