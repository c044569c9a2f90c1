"""Stage: the compact G-buffer for the interleaved gather and its filter (compact.glsl):
distance along the pixel's ray and a packed normal, 8 bytes a pixel against the 24 of
position and normal, de-interleaved so that each gather work group reads one contiguous
block. Positions come back as eye + distance · ray, to float rounding.

needs: gbuffer, camera  ->  makes: gbuffer-compact
"""

from __future__ import annotations

from dataclasses import dataclass, field

import moderngl

from ..gpu import compute, set_uniforms
from .defines import DEFINES, IMAGE_GROUP, OUT_IMAGE
from .fullscreen import bind_textures, groups
from .stage import Stage, StageSpec


@dataclass
class CompactGBuffer:
    texture: moderngl.Texture  # RG32F: (distance along the ray, pack_unit(normal)), 0 = none
    size: tuple[int, int]  # of the image it describes
    k: int  # de-interleaving factor
    camera: dict = field(default_factory=dict)  # the frame's camera, as uniforms

    @property
    def sub_size(self) -> tuple[int, int]:
        return (-(-self.size[0] // self.k), -(-self.size[1] // self.k))

    def uniforms(self) -> dict:
        """What compact.glsl needs besides the texture, for the frame it was made in."""
        return {**self.camera, "u_size": self.size, "u_sub_size": self.sub_size}


def defines(k: int) -> dict:
    return {"COMPACT": 1, "COMPACT_K": k}


class Compact(Stage):
    needs = ("gbuffer", "camera")
    makes = ("gbuffer-compact",)

    def __init__(
        self, ctx: moderngl.Context, spec: StageSpec, width: int, height: int, k: int
    ) -> None:
        super().__init__(ctx, spec)
        self.prog = compute(ctx, "compact.glsl", {**DEFINES, **defines(k), "COMPACT_WRITES": 1})
        sub = (-(-width // k), -(-height // k))
        texture = ctx.texture((sub[0] * k, sub[1] * k), 2, dtype="f4")
        texture.filter = (moderngl.NEAREST, moderngl.NEAREST)
        self.out = CompactGBuffer(texture, (width, height), k)

    def execute(self, f) -> None:
        gbuf, camera = self.get(f, "gbuffer"), self.get(f, "camera")
        self.out.camera = {"u_ray_matrix": camera.ray_matrix(), "u_eye": camera.eye}
        bind_textures(self.prog, {"u_position": gbuf.position, "u_normal": gbuf.normal})
        set_uniforms(self.prog, self.out.uniforms())
        self.out.texture.bind_to_image(OUT_IMAGE, read=False, write=True)
        self.prog.run(*groups(self.out.size, IMAGE_GROUP))
        self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        self.put(f, "gbuffer-compact", self.out)
