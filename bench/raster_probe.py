"""Where does the G-buffer's time go on this GPU? Times variants of the camera raster pass.

python3 bench/raster_probe.py [W H]
"""

from __future__ import annotations

import sys

import moderngl
import numpy as np

from rsmgi.bench import GpuPad
from rsmgi.gpu import create_context, is_software
from rsmgi.passes.geometry import SceneGeometry
from rsmgi.passes.setup import CameraSetup
from rsmgi.scene import load

VS = """#version 430
in vec3 in_position; in vec3 in_normal;
uniform mat4 u_model; uniform mat4 u_view_proj;
out vec3 v_n;
void main() { v_n = in_normal; gl_Position = u_view_proj * u_model * vec4(in_position, 1); }"""
FS = {
    "depth only": "void main() {}",
    "1 x R32UI": "layout(location=0) out uint o; void main() { o = uint(gl_PrimitiveID); }",
    "1 x RGBA8": "layout(location=0) out vec4 o; void main() { o = vec4(v_n, 1); }",
    "1 x RGBA32F": "layout(location=0) out vec4 o; void main() { o = vec4(v_n, 1); }",
    "3 MRT (rsmgi)": """layout(location=0) out vec4 a; layout(location=1) out vec4 b;
        layout(location=2) out vec4 c; void main() { a = vec4(v_n, 1); b = a; c = a; }""",
}
FORMATS = {
    "depth only": [],
    "1 x R32UI": [(1, "u4")],
    "1 x RGBA8": [(4, "f1")],
    "1 x RGBA32F": [(4, "f4")],
    "3 MRT (rsmgi)": [(4, "f4"), (4, "f2"), (4, "f2")],
}


def main() -> None:
    w, h = (int(sys.argv[1]), int(sys.argv[2])) if len(sys.argv) > 2 else (1920, 1080)
    ctx = create_context()
    pad = None if is_software(ctx) else GpuPad(ctx)
    scene = load("cornell")
    cam = CameraSetup.from_scene(scene, w, h)
    q = ctx.query(time=True)
    for name, fs in FS.items():
        prog = ctx.program(vertex_shader=VS, fragment_shader="#version 430\nin vec3 v_n;\n" + fs)
        geometry = SceneGeometry(ctx)
        color = [ctx.texture((w, h), c, dtype=d) for c, d in FORMATS[name]]
        fbo = ctx.framebuffer(color, ctx.depth_texture((w, h)))
        for with_clear in (True, False):
            times = []
            for _ in range(12):
                if pad:
                    pad.run()
                with q:
                    fbo.use()
                    if with_clear:
                        fbo.clear(depth=1.0)
                    ctx.enable_only(moderngl.DEPTH_TEST)
                    geometry.draw(prog, scene, cam.view_proj)
                ctx.finish()
                times.append(q.elapsed / 1e6)
            label = "clear + draw" if with_clear else "draw only"
            print(f"{w}x{h} {name:<14} {label:<13} {np.median(times[2:]):.3f} ms", flush=True)
    for name in ("clear 3 MRT",):
        color = [ctx.texture((w, h), c, dtype=d) for c, d in FORMATS["3 MRT (rsmgi)"]]
        fbo = ctx.framebuffer(color, ctx.depth_texture((w, h)))
        times = []
        for _ in range(12):
            if pad:
                pad.run()
            with q:
                fbo.clear(depth=1.0)
            ctx.finish()
            times.append(q.elapsed / 1e6)
        print(f"{w}x{h} {name:<28} {np.median(times[2:]):.3f} ms")


if __name__ == "__main__":
    main()
