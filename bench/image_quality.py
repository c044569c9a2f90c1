"""Every built-in scene against Mitsuba with the defaults: means and splotches (issue 11).

    python3 bench/image_quality.py OUT.json [--size 128] [--spp 1024] [--vpls 1024]
        [KEY=VALUE ...] [SCENE ...]

One reference per scene (two halves of --spp per path depth, the aligned sampler of
rsmgi.reference: its indirect has none of the direct light's noise), then rsmgi with the
defaults and each visibility (none, ism). Per run, over the pixels where the combined
reference is above 1% of its mean (as `rsmgi compare`): the direct and indirect mean
ratios per channel with the reference's noise, the indirect relative L1 and its noise
floor, and "> 2×": the share of those pixels whose indirect luminance exceeds twice the
reference's plus 3σ, with σ per pixel (|a − b|/2 of the halves) and as its 5×5 RMS.
KEY=VALUE are further RenderSettings fields for rsmgi (e.g. ism_quality=fine);
KEY=A,B renders each value against the same reference. Prints a Markdown table; writes
every number to OUT.json.
"""

from __future__ import annotations

import itertools
import json
import sys
import time
from pathlib import Path

import numpy as np
from ism_quality import box_mean  # bench/ is the script's own directory

from rsmgi import Renderer, RenderSettings
from rsmgi.gpu import create_context
from rsmgi.lights.base import LUMINANCE
from rsmgi.reference.compare import compare, render_references
from rsmgi.scene import load
from rsmgi.scene.builtin import SCENES


def above_twice_masks(ours: np.ndarray, a: np.ndarray, b: np.ndarray) -> dict:
    """The pixels whose indirect luminance exceeds 2× the reference (halves a, b) + 3σ,
    with σ per pixel and as its 5×5 RMS."""
    lum = np.asarray(LUMINANCE, np.float64)
    o, ra, rb = (x.astype(np.float64) @ lum for x in (ours, a, b))
    ref, sigma = 0.5 * (ra + rb), 0.5 * np.abs(ra - rb)
    sigmas = {"pixel": sigma, "5x5": np.sqrt(np.maximum(box_mean(sigma**2, 2), 0))}
    return {name: o > 2 * ref + 3 * s for name, s in sigmas.items()}


def above_twice(ours: np.ndarray, a: np.ndarray, b: np.ndarray, mask: np.ndarray) -> dict:
    """Shares of `mask` whose indirect luminance exceeds 2× the reference + 3σ."""
    masks = above_twice_masks(ours, a, b)
    return {name: float((m & mask).sum() / max(mask.sum(), 1)) for name, m in masks.items()}


def arg(args: list[str], name: str, default: int) -> int:
    return int(args[args.index(name) + 1]) if name in args else default


def _value(text: str):
    """A KEY=VALUE value as the setting's type: a number where it reads as one."""
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def main() -> None:
    out = Path(sys.argv[1])
    args = sys.argv[2:]
    size, spp, vpls = arg(args, "--size", 128), arg(args, "--spp", 1024), arg(args, "--vpls", 1024)
    values = {args[i + 1] for i, a in enumerate(args) if a.startswith("--")}
    free = [a for a in args if not a.startswith("--") and a not in values]
    pairs = [a.split("=", 1) for a in free if "=" in a]
    variants = [dict(zip([k for k, _ in pairs], map(_value, combo), strict=True))
                for combo in itertools.product(*(v.split(",") for _, v in pairs))]  # fmt: skip
    names = [a for a in free if "=" not in a] or list(SCENES)
    ctx = create_context()
    records = []
    print(
        "| scene | settings | visibility | direct ratio R G B | indirect ratio R G B (±noise) | "
        "indirect rel L1 / noise | > 2× (σ per pixel / 5×5) |\n|---|---|---|---|---|---|---|"
    )
    for name in names:
        t0 = time.perf_counter()
        reference = render_references(load(name), size, size, spp)
        seconds = time.perf_counter() - t0
        for extra, visibility in itertools.product(variants, ("none", "ism")):
            settings = RenderSettings(
                width=size, height=size, vpls=vpls, visibility=visibility, **extra
            )
            scene = load(name)
            with Renderer(ctx, settings, scene=scene) as r:
                result = compare(r, scene, reference)
            ours, _ = result["images"]["indirect"]
            shares = above_twice(ours, *reference.component("indirect"), result["mask"])
            d, i = result["components"]["direct"], result["components"]["indirect"]
            records.append({
                "scene": name, "visibility": visibility, "size": size, "spp": reference.spp,
                "vpls": vpls, "settings": extra, "variant": reference.variant,
                "reference_s": seconds,
                "direct": d, "indirect": i, "above_2x": shares,
            })  # fmt: skip
            print(
                f"| {name} | {' '.join(f'{k}={v}' for k, v in extra.items()) or 'defaults'} "
                f"| {visibility} | {' '.join(f'{v:.3f}' for v in d['mean_ratio'])} | "
                f"{' '.join(f'{v:.3f}' for v in i['mean_ratio'])} "
                f"(±{max(i['mean_ratio_noise']):.3f}) | {i['rel_l1']:.3f} / "
                f"{i['rel_l1_noise']:.3f} | {100 * shares['pixel']:.2f}% / "
                f"{100 * shares['5x5']:.2f}% |",
                flush=True,
            )
        out.write_text(json.dumps(records, indent=1))


if __name__ == "__main__":
    main()
