"""The figure of docs/validation.md's "The receiver-plane test for `fine`": `shelf`'s
indirect light (before the near field) with --ism-quality fast, fine with the plain test
(the seventh session's 8% + 1), fine with the receiver-plane test, and exact visibility
for the same VPLs, side by side at one exposure.

    python3 bench/ism_figure.py OUT.png [--size 160] [--vpls 256] [--embree]
"""

from __future__ import annotations

import sys

import numpy as np
from ism_quality import exact_far  # bench/ is the script's own directory

from rsmgi import Renderer, RenderSettings
from rsmgi.gpu import create_context
from rsmgi.image_io import write_png
from rsmgi.passes import ism as ism_pass
from rsmgi.pipeline import read_texture
from rsmgi.scene import load

PANELS = (  # label, --ism-quality, the lookup to use for it
    ("fast", "fast", ism_pass.LOOKUPS["fast"]),
    ("fine, plain 8% + 1", "fine", ism_pass.IsmLookup(0.08, 1.0, False)),
    ("fine, receiver plane", "fine", ism_pass.LOOKUPS["fine"]),
)


def main() -> None:
    args = sys.argv[1:]
    size = int(args[args.index("--size") + 1]) if "--size" in args else 160
    n = int(args[args.index("--vpls") + 1]) if "--vpls" in args else 256
    ctx = create_context()
    scene = load("shelf")
    images = []
    for _label, quality, lookup in PANELS:
        ism_pass.LOOKUPS[quality] = lookup
        r = Renderer(ctx, RenderSettings(width=size, height=size, vpls=n, visibility="ism",
                                         ism_quality=quality), scene=scene)  # fmt: skip
        r.render_frame(scene)
        images.append(read_texture(r.frame["irradiance-far"]))
        if len(images) == 1:
            exact, gb = exact_far(r, scene)
        r.release()
    images.append(exact)
    scale = np.percentile(exact[gb["covered"]], 99)
    row = np.concatenate([np.clip(im / scale, 0, 1) ** (1 / 2.2) for im in images], axis=1)
    row = np.flipud(row)[int(0.4 * size) : int(0.8 * size)]  # the board and the wall about it
    row = row.repeat(2, axis=0).repeat(2, axis=1)  # nearest, so the texels stay visible
    write_png(args[0], (row * 255 + 0.5).astype(np.uint8))
    print("left to right:", ", ".join(p[0] for p in PANELS), ", exact visibility")


if __name__ == "__main__":
    main()
