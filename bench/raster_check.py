"""The compute rasterizer against the hardware's on this GPU (docs/benchmarks.md): the
same triangles and the same pictures, with 64-bit atomics where the driver has them and
with the 32-bit two-pass scheme. Run on the GPU machine; tests/test_raster.py and
tests/test_gbuffer.py check the same on llvmpipe (32-bit only).

    python3 bench/raster_check.py OUT.json [--width 1920 --height 1080]
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from rsmgi import Renderer, RenderSettings
from rsmgi.gpu import create_context
from rsmgi.passes import raster
from rsmgi.scene import Camera, load


def scenes() -> dict:
    inside = load("cornell")
    inside.camera = Camera(eye=(0.5, 1.5, 0.6), target=(-0.6, 0.3, -0.8), fov_y=100.0)
    return {"cornell": load("cornell"), "inside": inside, "atrium": load("atrium")}


def frame(ctx, scene, size, **settings) -> dict:
    s = RenderSettings(width=size[0], height=size[1], vpls=256, rsm_size=256, **settings)
    with Renderer(ctx, s, scene=scene) as r:
        r.render_frame(scene)
        image = r.read_display().astype(np.float64)
        stage = r.stage("gbuffer")
        if settings.get("raster") == "compute":
            t = np.frombuffer(stage.rasterizer.target.read(), np.uint32).reshape(-1, 2)
            ids, holes = t[:, 0], int(((t[:, 1] != 0xFFFFFFFF) & (t[:, 0] == 0xFFFFFFFF)).sum())
            ids = np.where(t[:, 1] == 0xFFFFFFFF, 0, ids)
        elif settings.get("gbuffer") == "visibility":
            ids, holes = np.frombuffer(stage.ids.read(), np.uint32), 0
        else:
            ids, holes = None, 0
    return {"image": image, "ids": ids, "holes": holes}


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("out")
    p.add_argument("--width", type=int, default=1920)
    p.add_argument("--height", type=int, default=1080)
    a = p.parse_args()
    ctx = create_context()
    size = (a.width, a.height)
    wide = raster.has_atomics_64(ctx)
    result = {"gpu": ctx.info["GL_RENDERER"], "driver": ctx.info["GL_VERSION"], "atomics64": wide}
    real = raster.has_atomics_64
    for name, scene in scenes().items():
        full = frame(ctx, scene, size, gbuffer="full")
        hw = frame(ctx, scene, size, gbuffer="visibility", raster="hw")
        rows = {}
        for scheme in ("64", "32") if wide else ("32",):
            raster.has_atomics_64 = real if scheme == "64" else (lambda ctx: False)
            cp = frame(ctx, scene, size, gbuffer="visibility", raster="compute")
            raster.has_atomics_64 = real
            d = np.abs(full["image"] - cp["image"])
            rows[scheme] = {
                "ids_same_as_hw": float((cp["ids"] == hw["ids"]).mean()),
                "image_mean_abs": float(d.mean()),
                "image_p99.5": float(np.percentile(d, 99.5)),
                "depth_without_id": cp["holes"],
            }
        rows["hw"] = {"image_mean_abs": float(np.abs(full["image"] - hw["image"]).mean())}
        result[name] = rows
        print(name, json.dumps(rows))
    result["error"] = ctx.error
    with open(a.out, "w") as f:
        json.dump(result, f, indent=1)


if __name__ == "__main__":
    main()
