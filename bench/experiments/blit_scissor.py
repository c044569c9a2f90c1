"""Does a scissored blit cost by the pixels it writes? (the viewer's copy around its
panel, 2026-12-22). Times a 1920×1080 RGBA8 blit into another framebuffer, whole and
scissored to a quarter, and a textured fullscreen draw the same two ways.

    python3 bench/experiments/blit_scissor.py
"""

import moderngl
import numpy as np

ctx = moderngl.create_standalone_context(backend="egl", require=430)
W, H = 1920, 1080
src = ctx.framebuffer([ctx.texture((W, H), 4, data=np.random.bytes(W * H * 4))])
dst = ctx.framebuffer([ctx.texture((W, H), 4)])
prog = ctx.program(
    vertex_shader="""#version 430
    void main() { vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2);
                  gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0); }""",
    fragment_shader="""#version 430
    uniform sampler2D u_image; out vec4 colour;
    void main() { colour = texelFetch(u_image, ivec2(gl_FragCoord.xy), 0); }""",
)
vao = ctx.vertex_array(prog, [])
src.color_attachments[0].use(0)


def timed(work, scissor) -> float:
    times = []
    for _ in range(50):
        dst.scissor = scissor
        dst.use()
        q = ctx.query(time=True)
        with q:
            work()
        ctx.finish()
        times.append(q.elapsed / 1e6)
    dst.scissor = None
    return float(np.median(times[10:]))


for name, work in (("blit", lambda: ctx.copy_framebuffer(dst, src)),
                   ("draw", lambda: vao.render(moderngl.TRIANGLES, vertices=3))):  # fmt: skip
    for scissor in (None, (0, 0, W // 2, H // 2), (0, 0, 16, 16)):
        print(f"{name} scissor {scissor}: {timed(work, scissor):.4f} ms")
