"""Temporal stability of the indirect light under a moving light (docs/validation.md,
"Flicker"), with a plot.

    python3 bench/stability.py OUT_DIR [--size 96] [--frames 30] [--ref-vpls 16384]

A light turns by 0.5° a frame (cornell's spot, tilting; skylight's sun, sweeping); every
pixel's geometry stays put. Per frame t: flicker = mean |I_t − I_{t−1}| / mean I_t over the
lit pixels, for rsmgi's defaults and for the same motion converged (tiled, --ref-vpls
jittered VPLs, a fixed seed): the reference's flicker is the light's real change. rsmgi
keeps no state between frames, so after a jump of the light the very next frame is its
new steady state.
"""

from __future__ import annotations

import sys
from dataclasses import replace
from itertools import pairwise
from pathlib import Path

import numpy as np

from rsmgi import Renderer, RenderSettings
from rsmgi.gpu import create_context
from rsmgi.lights.base import LUMINANCE as LUM
from rsmgi.scene import load


def turned(direction, degrees: float, axis=(0.0, 0.0, 1.0)) -> tuple:
    """`direction` rotated by `degrees` about `axis` (Rodrigues)."""
    d, k = np.asarray(direction, float), np.asarray(axis, float) / np.linalg.norm(axis)
    a = np.radians(degrees)
    r = d * np.cos(a) + np.cross(k, d) * np.sin(a) + k * (k @ d) * (1 - np.cos(a))
    return tuple(r)


def sequence(ctx, name: str, frames: int, size: int, **settings) -> list[np.ndarray]:
    scene = load(name)
    base = scene.light.direction
    out = []
    with Renderer(ctx, RenderSettings(width=size, height=size, **settings), scene=scene) as r:
        for t in range(frames):
            scene.lights = [replace(scene.light, direction=turned(base, 0.5 * t))]
            r.render_frame(scene)
            out.append(r.read("indirect") @ LUM)
    return out


def flicker(images: list[np.ndarray]) -> np.ndarray:
    lit = images[0] > 0.01 * images[0].mean()
    return np.array([np.abs(b - a)[lit].mean() / b[lit].mean() for a, b in pairwise(images)])


def main() -> None:
    out = Path(sys.argv[1])
    args = sys.argv[2:]
    size = int(args[args.index("--size") + 1]) if "--size" in args else 96
    frames = int(args[args.index("--frames") + 1]) if "--frames" in args else 30
    ref_n = int(args[args.index("--ref-vpls") + 1]) if "--ref-vpls" in args else 16384
    out.mkdir(parents=True, exist_ok=True)
    ctx = create_context()
    curves = {}
    print("| scene | rsmgi | flicker (mean per frame) | reference | ratio |\n|---|---|---|---|---|")
    for name in ("cornell", "skylight"):
        ref = flicker(sequence(ctx, name, frames, size, vpls=ref_n, vpl_sampling="jitter"))
        for label, settings in (
            ("defaults (importance)", {}),
            ("grid", {"vpl_sampling": "grid"}),
            ("interleaved", {"indirect": "interleaved"}),
        ):
            ours = flicker(sequence(ctx, name, frames, size, **settings))
            curves[(name, label)] = ours
            print(
                f"| {name} | {label} | {ours.mean():.4f} | {ref.mean():.4f} | "
                f"{ours.mean() / ref.mean():.2f} |",
                flush=True,
            )
        curves[(name, "reference")] = ref
    plot(curves, out / "flicker.png")


def plot(curves: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = sorted({n for n, _ in curves})
    fig, axes = plt.subplots(1, len(names), figsize=(5 * len(names), 3.2), squeeze=False)
    for ax, name in zip(axes[0], names, strict=True):
        for (n, label), y in curves.items():
            if n == name:
                ax.plot(
                    np.arange(1, len(y) + 1), y, label=label, lw=2 if label == "reference" else 1
                )
        ax.set_title(f"{name}: light turning 0.5° a frame")
        ax.set_xlabel("frame")
        ax.set_ylabel("mean |I_t − I_t−1| / mean I")
        ax.set_yscale("log")
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)


if __name__ == "__main__":
    main()
