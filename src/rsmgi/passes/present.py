"""Pass 6b, display transform (compute): exposure, ACES filmic curve, sRGB (8-bit, PNG).

Also resamples a texture of another size to the image size for the linear read-back of
debug views (RSM flux and normals).
inputs: any texture, mode  ->  outputs: RGBA8 display image, RGBA32F resampled copy
"""

from __future__ import annotations

import moderngl

from ..gpu import compute, set_uniforms
from .defines import DEFINES, IMAGE_GROUP, OUT_IMAGE
from .fullscreen import bind_textures, groups


class PresentPass:
    def __init__(self, ctx: moderngl.Context, width: int, height: int) -> None:
        self.ctx = ctx
        self.size = (width, height)
        self.display_prog = compute(ctx, "present.glsl", DEFINES)
        self.copy_prog = compute(ctx, "present.glsl", {**DEFINES, "LINEAR_COPY": 1})
        self.display = ctx.texture(self.size, 4)
        self.linear = ctx.texture(self.size, 4, dtype="f4")

    def to_display(self, source: moderngl.Texture, mode: int, scale: float) -> moderngl.Texture:
        self._run(self.display_prog, self.display, source, mode, scale)
        return self.display

    def resample(self, source: moderngl.Texture) -> moderngl.Texture:
        self._run(self.copy_prog, self.linear, source, 0, 1.0)
        return self.linear

    def _run(self, prog, target: moderngl.Texture, source, mode: int, scale: float) -> None:
        # Nearest sampling for the resample, then the source's own filter back (the ISM
        # pyramid, for one, relies on its mip filter).
        previous = source.filter
        source.filter = (moderngl.NEAREST, moderngl.NEAREST)
        set_uniforms(prog, {"u_mode": mode, "u_exposure": scale}, optional=("u_mode", "u_exposure"))
        bind_textures(prog, {"u_source": source})
        target.bind_to_image(OUT_IMAGE, read=False, write=True)
        prog.run(*groups(self.size, IMAGE_GROUP))
        source.filter = previous
        self.ctx.memory_barrier(
            moderngl.TEXTURE_FETCH_BARRIER_BIT | moderngl.TEXTURE_UPDATE_BARRIER_BIT
        )
