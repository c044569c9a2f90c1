"""The figure of docs/validation.md's "Where issue 11 stands (twenty-first session)": the
indirect light before the near field of `shelf` (its board and the wall about it) and
`atrium`, with points only (--ism-triangles 0), with the default exact triangles, with
`--ism-exact cast` (since the twenty-sixth session) and with exact visibility for the
same VPLs, side by side at one exposure per scene.

    python3 bench/ism_triangles_figure.py OUT.png [--size 160] [--vpls 256]

`atrium`'s exact rays are cast by Embree (`pip install embreex trimesh`; not a dependency
of rsmgi).
"""

from __future__ import annotations

import sys

import ism_quality  # bench/ is the script's own directory
import numpy as np

from rsmgi import Renderer, RenderSettings
from rsmgi.gpu import create_context
from rsmgi.image_io import write_png
from rsmgi.pipeline import read_texture
from rsmgi.scene import load

PANELS = (
    ("points only", {"ism_triangles": 0}),
    ("exact triangles (defaults)", {}),
    ("--ism-exact cast", {"ism_exact": "cast"}),
)


def row(ctx, name: str, size: int, n: int) -> np.ndarray:
    scene = load(name)
    images = []
    for _label, extra in PANELS:
        settings = RenderSettings(width=size, height=size, vpls=n, visibility="ism", **extra)
        with Renderer(ctx, settings, scene=scene) as r:
            r.render_frame(scene)
            images.append(read_texture(r.frame["irradiance-far"]))
            exact, gb = ism_quality.exact_far(r, scene)
    images.append(exact)
    scale = np.percentile(exact[gb["covered"]], 99)
    out = np.concatenate([np.clip(im / scale, 0, 1) ** (1 / 2.2) for im in images], axis=1)
    return out


def main() -> None:
    args = sys.argv[1:]
    size = int(args[args.index("--size") + 1]) if "--size" in args else 160
    n = int(args[args.index("--vpls") + 1]) if "--vpls" in args else 256
    ism_quality.EMBREE = True
    ctx = create_context()
    shelf = row(ctx, "shelf", size, n)[int(0.25 * size) : int(0.65 * size)]
    atrium = row(ctx, "atrium", size, n)
    figure = np.concatenate([shelf, atrium], axis=0).repeat(2, axis=0).repeat(2, axis=1)
    write_png(args[0], (figure * 255 + 0.5).astype(np.uint8))
    print("left to right:", ", ".join(p[0] for p in PANELS), ", exact visibility")


if __name__ == "__main__":
    main()
