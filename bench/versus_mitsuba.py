"""rsmgi against Mitsuba 3 on the same GPU (docs/benchmarks.md, issue 13): for each scene a
reference at REF spp; for each rsmgi setting its GPU frame time and the relative L1 of
its combined image against the reference; Mitsuba's time and error at 1, 2, 4, ... spp;
the spp and time Mitsuba needs to reach rsmgi's error, and the ratio of the two times.

    python3 bench/versus_mitsuba.py OUT_DIR [--width 1920 --height 1080] [--ref-spp 4096]
    python3 bench/versus_mitsuba.py OUT_DIR --plot    (the figure from the JSON, here)

Needs Mitsuba (on the GPU machine: ../shared/device/prepare_mitsuba_cuda.sh and
RSMGI_MITSUBA_VARIANT=cuda_ad_rgb). Writes OUT_DIR/versus_mitsuba.json, a Markdown table
on stdout and OUT_DIR/versus_mitsuba.png (time against error, both renderers).
"""

from __future__ import annotations

import argparse
import contextlib
import itertools
import json
import math
import tempfile
import time
from pathlib import Path

import numpy as np

from rsmgi import Renderer, RenderSettings
from rsmgi.bench import run_bench
from rsmgi.gpu import create_context
from rsmgi.reference.export import export_scene
from rsmgi.reference.mitsuba_backend import choose_variant, require_mitsuba, to_mitsuba
from rsmgi.scene import load

SETTINGS = {
    "interleaved 1024": {"indirect": "interleaved", "vpls": 1024},
    "interleaved 1024 + ISM": {"indirect": "interleaved", "vpls": 1024, "visibility": "ism"},
    "tiled 1024 + ISM": {"indirect": "tiled", "vpls": 1024, "visibility": "ism"},
    "interleaved 4096 + ISM": {
        "indirect": "interleaved",
        "vpls": 4096,
        "visibility": "ism",
        "rsm_size": 1024,
    },
}
LADDER = [1 << k for k in range(11)]  # 1 … 1024 spp


def rel_l1(image: np.ndarray, ref: np.ndarray, mask: np.ndarray) -> float:
    return float(np.abs(image[mask] - ref[mask]).sum() / ref[mask].sum())


@contextlib.contextmanager
def mitsuba_scene(scene, size):
    """The scene loaded in Mitsuba once (one bounce, as rsmgi's combined image), with a
    function rendering it at n spp that returns the image and the seconds it took."""
    mi = require_mitsuba()
    mi.set_variant(choose_variant())
    with tempfile.TemporaryDirectory(prefix="rsmgi-versus-") as tmp:
        loaded = mi.load_dict(to_mitsuba(export_scene(scene, *size, 1, "one", Path(tmp)), mi))

        def render(spp: int, seed: int) -> tuple[np.ndarray, float]:
            t0 = time.perf_counter()
            image = np.array(mi.render(loaded, spp=spp, seed=seed), np.float64)[..., :3]
            return image, time.perf_counter() - t0  # np.array waits for the GPU

        render(1, 99)  # the JIT's first compilation out of the way
        yield render


def mitsuba_ladder(render, ref, mask) -> list[dict]:
    rows = []
    for spp in LADDER:
        render(spp, 500 + spp)  # each spp count compiles its kernel once: time the second
        image, seconds = render(spp, 1000 + spp)
        rows.append({"spp": spp, "ms": seconds * 1e3, "rel_l1": rel_l1(image, ref, mask)})
        print(f"  mitsuba {spp:5d} spp {seconds * 1e3:9.1f} ms  L1 {rows[-1]['rel_l1']:.4f}")
    return rows


def to_reach(rows: list[dict], error: float) -> dict:
    """The spp and time at which Mitsuba's error falls to `error` (log-log interpolation
    between the ladder's rungs; bounds outside it)."""
    if rows[0]["rel_l1"] <= error:
        return {"spp": f"<= {rows[0]['spp']}", "ms": rows[0]["ms"], "bound": "at most"}
    for lo, hi in itertools.pairwise(rows):
        if hi["rel_l1"] <= error:
            f = math.log(lo["rel_l1"] / error) / math.log(lo["rel_l1"] / hi["rel_l1"])
            spp = lo["spp"] * (hi["spp"] / lo["spp"]) ** f
            ms = lo["ms"] + (hi["ms"] - lo["ms"]) * (spp - lo["spp"]) / (hi["spp"] - lo["spp"])
            return {"spp": round(spp, 1), "ms": ms, "bound": "interpolated"}
    return {"spp": f"> {rows[-1]['spp']}", "ms": rows[-1]["ms"], "bound": "at least"}


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("out", type=Path)
    p.add_argument("--plot", action="store_true", help="only plot OUT/versus_mitsuba.json")
    p.add_argument("--width", type=int, default=1920)
    p.add_argument("--height", type=int, default=1080)
    p.add_argument("--ref-spp", type=int, default=4096)
    p.add_argument("--scenes", nargs="+", default=["cornell", "atrium"])
    a = p.parse_args()
    if a.plot:
        plot(json.loads((a.out / "versus_mitsuba.json").read_text()), a.out / "versus_mitsuba.png")
        return
    a.out.mkdir(parents=True, exist_ok=True)
    size = (a.width, a.height)
    ctx = create_context()
    info = ctx.info
    result = {"size": size, "ref_spp": a.ref_spp, "variant": choose_variant(),
              "gpu": info["GL_RENDERER"], "driver": info["GL_VERSION"], "scenes": {}}  # fmt: skip
    for name in a.scenes:
        scene = load(name)
        with mitsuba_scene(scene, size) as render:
            passes = [render(min(256, a.ref_spp - k), 1 + k) for k in range(0, a.ref_spp, 256)]
            ref = sum(im * min(256, a.ref_spp - 256 * i) for i, (im, _) in enumerate(passes))
            ref = ref / a.ref_spp
            ref_ms = 1e3 * sum(t for _, t in passes)
            mask = ref.mean(-1) > 0.01 * ref.mean()
            print(f"{name}: reference {a.ref_spp} spp in {ref_ms / 1e3:.1f} s")
            ladder = mitsuba_ladder(render, ref, mask)
        ours = {}
        for label, extra in SETTINGS.items():
            s = RenderSettings(width=size[0], height=size[1], **extra)
            with Renderer(ctx, s, scene=scene) as r:
                r.render_frame(scene)
                error = rel_l1(r.read("combined"), ref, mask)
            b = run_bench(ctx, scene, s, frames=20, warmup=3)
            frame = b["frame_gpu_ms"]["median"] if b["frame_gpu_ms"] else b["frame_wall_ms"]
            reach = to_reach(ladder, error)
            ours[label] = {"frame_ms": frame, "rel_l1": error, "mitsuba": reach,
                           "ratio": reach["ms"] / frame}  # fmt: skip
            print(f"  rsmgi {label:24s} {frame:7.3f} ms  L1 {error:.4f}  Mitsuba "
                  f"{reach['spp']} spp {reach['ms']:.1f} ms ({reach['bound']}): "
                  f"{reach['ms'] / frame:.0f}x")  # fmt: skip
        result["scenes"][name] = {"reference_ms": ref_ms, "mitsuba": ladder, "rsmgi": ours}
    result["error"] = ctx.error
    (a.out / "versus_mitsuba.json").write_text(json.dumps(result, indent=1))
    try:
        plot(result, a.out / "versus_mitsuba.png")
    except ImportError as exc:  # no matplotlib on the GPU machine: --plot JSON later
        print(f"no plot ({exc}): python3 bench/versus_mitsuba.py --plot {a.out}")


def plot(result: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    scenes = result["scenes"]
    fig, axes = plt.subplots(1, len(scenes), figsize=(5.5 * len(scenes), 4.2), squeeze=False)
    for ax, (name, s) in zip(axes[0], scenes.items(), strict=True):
        ax.loglog([r["ms"] for r in s["mitsuba"]], [r["rel_l1"] for r in s["mitsuba"]], "o-",
                  label=f"Mitsuba {result['variant']} (1–1024 spp)")  # fmt: skip
        for label, o in s["rsmgi"].items():
            ax.loglog([o["frame_ms"]], [o["rel_l1"]], "s", label=f"rsmgi {label}")
        ax.set_xlabel("time per image (ms)")
        ax.set_ylabel(f"relative L1 against {result['ref_spp']} spp")
        ax.set_title(f"{name}, {result['size'][0]}×{result['size'][1]}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"{result['gpu']}")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
