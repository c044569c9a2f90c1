"""Does a scissored blit cost by the pixels it writes? (the viewer's copy around its
panel, 2026-12-22). Times a 1920×1080 RGBA8 copy into another framebuffer, whole and
scissored, by a blit and by a textured fullscreen draw; into a texture or a renderbuffer
(the viewer's offscreen window), from an uploaded texture or one a compute shader wrote
(the viewer's display image), with a memory barrier before it or not: the same, so this
version keeps the viewer's case (compute-written, a renderbuffer, a barrier), and adds a
draw of two triangles.

    python3 bench/experiments/blit_scissor.py
"""

import moderngl
import numpy as np

ctx = moderngl.create_standalone_context(backend="egl", require=430)
W, H = 1920, 1080
uploaded = ctx.texture((W, H), 4, data=np.random.bytes(W * H * 4))
written = ctx.texture((W, H), 4)
fill = ctx.compute_shader("""#version 430
layout(local_size_x = 16, local_size_y = 16) in;
layout(rgba8, binding = 0) writeonly uniform image2D u_out;
void main() { imageStore(u_out, ivec2(gl_GlobalInvocationID.xy),
                         vec4(vec2(gl_GlobalInvocationID.xy) / 2048.0, 0.5, 1.0)); }""")
written.bind_to_image(0, read=False, write=True)
fill.run(W // 16 + 1, H // 16 + 1)
ctx.memory_barrier()
targets = {"renderbuffer": ctx.framebuffer([ctx.renderbuffer((W, H), 4)])}
prog = ctx.program(
    vertex_shader="""#version 430
    void main() { vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
                  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0); }""",
    fragment_shader="""#version 430
    uniform sampler2D u_image; out vec4 colour;
    void main() { colour = texelFetch(u_image, ivec2(gl_FragCoord.xy), 0); }""",
)
vao = ctx.vertex_array(prog, [])
# The same as two triangles (the reverted viewer draw's rectangle, aa5230f)
quad_prog = ctx.program(
    vertex_shader="""#version 430
    void main() { int c = gl_VertexID % 6;
                  vec2 p = vec2(c == 1 || c == 4 || c == 5 ? 1.0 : 0.0,
                                c == 2 || c == 3 || c == 5 ? 1.0 : 0.0);
                  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0); }""",
    fragment_shader="""#version 430
    uniform sampler2D u_image; out vec4 colour;
    void main() { colour = texelFetch(u_image, ivec2(gl_FragCoord.xy), 0); }""",
)
quad = ctx.vertex_array(quad_prog, [])


def timed(work, dst, scissor, barrier) -> float:
    times = []
    for _ in range(50):
        dst.scissor = scissor
        dst.use()
        q = ctx.query(time=True)
        with q:
            if barrier:
                ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
            work(dst)
        ctx.finish()
        times.append(q.elapsed / 1e6)
    dst.scissor = None
    return float(np.median(times[10:]))


for src_name, src in (("compute-written", written),):
    src.use(0)
    src_fbo = ctx.framebuffer([src])
    works = {"blit": lambda d, s=src_fbo: ctx.copy_framebuffer(d, s),
             "draw": lambda d: vao.render(moderngl.TRIANGLES, vertices=3),
             "quad": lambda d: quad.render(moderngl.TRIANGLES, vertices=6)}  # fmt: skip
    for dst_name, dst in targets.items():
        for name, work in works.items():
            for barrier in (True,):
                for scissor in (None, (0, 0, W // 2, H // 2), (0, 0, 16, 16)):
                    ms = timed(work, dst, scissor, barrier)
                    print(f"{name} {src_name} -> {dst_name} barrier {int(barrier)} "
                          f"scissor {scissor}: {ms:.4f} ms")  # fmt: skip
