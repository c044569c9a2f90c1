"""Further bounces against Mitsuba (docs/validation.md): rsmgi at --bounces 1–3 against
path depth 2 + bounces, indirect and combined mean ratios and relative L1.

    python3 bench/bounces.py [--size 96x72] [--spp 512] [--vpls 1024]
"""

from __future__ import annotations

import argparse

import numpy as np

from rsmgi import Renderer, RenderSettings
from rsmgi.gpu import create_context
from rsmgi.reference.compare import compare, render_references
from rsmgi.scene import load

CASES = [("whiteroom", "none"), ("whiteroom", "ism"), ("room", "ism"), ("cornell", "ism")]


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--size", default="96x72")
    p.add_argument("--spp", type=int, default=512)
    p.add_argument("--vpls", type=int, default=1024)
    a = p.parse_args()
    w, h = (int(v) for v in a.size.split("x"))
    ctx = create_context()
    print("| scene | visibility | bounces | Mitsuba depth | indirect ratio | indirect L1 | "
          "combined ratio | combined L1 |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|")
    for name, visibility in CASES:
        scene = load(name)
        for bounces in (1, 2, 3):
            ref = render_references(scene, w, h, a.spp, bounces)
            s = RenderSettings(width=w, height=h, vpls=a.vpls, bounces=bounces,
                               visibility=visibility, indirect="interleaved")  # fmt: skip
            with Renderer(ctx, s, scene=scene) as r:
                c = compare(r, scene, ref)["components"]
            i, t = c["indirect"], c["combined"]
            print(f"| {name} | {visibility} | {bounces} | {2 + bounces} | "
                  f"{np.mean(i['mean_ratio']):.3f} ± {np.mean(i['mean_ratio_noise']):.3f} | "
                  f"{i['rel_l1']:.3f} | {np.mean(t['mean_ratio']):.3f} | {t['rel_l1']:.3f} |",
                  flush=True)  # fmt: skip
    assert ctx.error == "GL_NO_ERROR"


if __name__ == "__main__":
    main()
