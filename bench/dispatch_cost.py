"""What one compute dispatch costs the GPU beyond its work (docs/benchmarks.md): N dispatches
of one small work group, and of a 1080p-sized pass writing 4 bytes a pixel, each with and
without a glMemoryBarrier after it, timed by one GL_TIME_ELAPSED query around the batch.

    python3 bench/dispatch_cost.py [--json OUT]

A frame of rsmgi issues about 20 dispatches (a compute rasterization's clear, setup,
expand and tiles, and the rebuild, for the RSM and the G-buffer each; 4 for the VPLs).
Where each costs several microseconds of an otherwise idle GPU, merging the small ones
(one-group argument kernels) is worth more than any of their arithmetic.
"""

from __future__ import annotations

import json
import sys

import moderngl

SRC = """#version 430
layout(local_size_x = 256) in;
layout(std430, binding = 0) buffer B { uint data[]; };
uniform uint u_n;
void main() {
    uint i = gl_GlobalInvocationID.x + gl_GlobalInvocationID.y * 65535u * 256u;
    if (i < u_n) data[i] = data[i] + 1u;
}
"""


def timed(ctx: moderngl.Context, fn, repeats: int = 5) -> float:
    """Median GPU milliseconds of fn() over repeats, one query each."""
    times = []
    for _ in range(repeats + 1):
        q = ctx.query(time=True)
        with q:
            fn()
        ctx.finish()
        times.append(q.elapsed / 1e6)
    times = sorted(times[1:])
    return times[len(times) // 2]


def main() -> None:
    ctx = moderngl.create_standalone_context(backend="egl", require=430)
    prog = ctx.compute_shader(SRC)
    pixels = 1920 * 1080
    buf = ctx.buffer(reserve=4 * pixels)
    buf.bind_to_storage_buffer(0)
    n = 200
    barrier = moderngl.SHADER_STORAGE_BARRIER_BIT | moderngl.COMMAND_BARRIER_BIT
    out = {"gpu": ctx.info["GL_RENDERER"], "driver": ctx.info["GL_VERSION"], "dispatches": n}
    for name, threads in (("one_group", 256), ("1080p_4B", pixels)):
        groups = -(-threads // 256)
        prog["u_n"] = threads
        for sync in (True, False):

            def batch(groups=groups, sync=sync) -> None:
                for _ in range(n):
                    prog.run(groups)
                    if sync:
                        ctx.memory_barrier(barrier)

            ms = timed(ctx, batch)
            key = f"{name}_{'barrier' if sync else 'none'}_us"
            out[key] = round(1000 * ms / n, 3)
            print(f"{key}: {out[key]} µs a dispatch", flush=True)
    if "--json" in sys.argv:
        with open(sys.argv[sys.argv.index("--json") + 1], "w") as f:
            json.dump(out, f, indent=1)


if __name__ == "__main__":
    main()
