"""The CPU's cost of submitting one frame, without the GPU's: every dispatch and draw is
stubbed out, so what remains is Python, numpy and the GL calls that set state (uniforms,
bindings, barriers). On a GPU this is the floor under the frame time that `rsmgi bench`
reports as `CPU submit`; here it is measured on any machine, llvmpipe included.

    python3 bench/cpu_cost.py [SCENE] [--frames 50] [KEY=VALUE ...]

KEY=VALUE are RenderSettings fields (e.g. visibility=ism gbuffer=visibility
raster=compute); the image is 16×16 so the GL calls that do remain cost nothing.
"""

from __future__ import annotations

import argparse
import time

import moderngl

from rsmgi import Renderer, RenderSettings
from rsmgi.gpu import create_context
from rsmgi.scene import load


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene", nargs="?", default="atrium")
    ap.add_argument("settings", nargs="*", help="KEY=VALUE RenderSettings fields")
    ap.add_argument("--frames", type=int, default=50)
    a = ap.parse_args()
    extra = {}
    for item in a.settings:
        key, value = item.split("=", 1)
        extra[key] = int(value) if value.isdigit() else value
    settings = RenderSettings(**{"width": 16, "height": 16, "vpls": 1024, "rsm_size": 64,
                                 "indirect": "interleaved", **extra})  # fmt: skip
    ctx = create_context(None)
    scene = load(a.scene)
    renderer = Renderer(ctx, settings, scene=scene)
    for _ in range(3):
        renderer.render_frame(scene, settings.params)
    ctx.finish()
    moderngl.ComputeShader.run = lambda self, *args, **kw: None
    moderngl.ComputeShader.run_indirect = lambda self, *args, **kw: None
    moderngl.VertexArray.render = lambda self, *args, **kw: None
    t0 = time.perf_counter()
    for _ in range(a.frames):
        renderer.render_frame(scene, settings.params)
    ctx.finish()
    ms = (time.perf_counter() - t0) / a.frames * 1e3
    print(f"{a.scene} {' '.join(a.settings)}: {ms:.2f} ms of CPU a frame (dispatches stubbed)")


if __name__ == "__main__":
    main()
