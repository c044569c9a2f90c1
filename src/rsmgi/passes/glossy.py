"""Stage: the glossy part of the indirect light (glossy.glsl), for scenes shaded with the
glTF BRDF (`--glossy`). The other indirect stages treat every receiver and every VPL as
diffuse; this one adds, per pixel, what glossy receivers and glossy VPLs change: radiance,
interleaved with the VPLs' subsets (K = 1: every VPL at every pixel), then filtered by the
interleave filter when K > 1. Compose adds it to the indirect radiance.

needs: gbuffer, vpls, camera, [ism]  ->  makes: radiance (W/(m² sr), signed)

GlossyDeltaGather: the same pass over the pairs with a glossy end only, beside the
diffuse gather at full resolution (`--glossy-scale 0.5`): the one-pass outputs at glossy
receivers (the diffuse gather leaves them 0), and at Lambertian ones what their glossy
VPLs change in the irradiance.

GlossyDiffuseGather: the same pass making the diffuse irradiance of the gathers
(gather.py) as well, wherever a gather runs (full or half resolution): one loop over the
pairs, each pair's geometry term and shadow-map lookup computed once for both. Its two
outputs are demodulated by the receiver's base colour (glossy.glsl), as the filter and
the upsample that follow need: compose's albedo/π · irradiance + radiance is the sum.

needs: gbuffer, vpls, camera, [ism]  ->  makes: irradiance (W/m²), radiance
"""

from __future__ import annotations

import moderngl

from ..gpu import compute, set_uniforms
from .defines import DEFINES, OUT_IMAGE, OUT_IMAGE_2
from .gather import bind_vpl_sum, gather_groups, tile_override
from .stage import Stage, StageSpec

# Work-group shape: TILE_X × TILE_Y threads, PIXELS pixels each (as gather.py's), as
# measured fastest on the H100 (glossyroom, 1080p, 1024 VPLs, interleaved, the one-pass
# gather: 16×8 threads of 2 pixels 1.202 ms with ISM, 16×16 of 1 1.289, 32×8 of 1 1.349;
# docs/benchmarks.md). RSMGI_GLOSSY_TILE="x,y,p" overrides it (bench/gather_tiles.sh).
GLOSSY_TILE = tile_override("RSMGI_GLOSSY_TILE") or (16, 8, 2)


class GlossyGather(Stage):
    needs = ("gbuffer", "vpls", "camera")
    may_need = ("ism",)
    makes = ("radiance",)
    delta = False

    def __init__(
        self, ctx: moderngl.Context, spec: StageSpec, width: int, height: int, k: int = 1
    ) -> None:
        super().__init__(ctx, spec)
        self.size, self.k = (width, height), k
        self.tile = tx, ty, px = GLOSSY_TILE
        self.groups = gather_groups(self.size, k, self.tile)  # too many fail here, not mid-frame
        defines = {
            **DEFINES,
            "TILE_X": tx,
            "TILE_Y": ty,
            "PIXELS": px,
            "OUT_FORMAT": "rgba16f" if k > 1 else "rgba32f",  # K > 1: read by the filter alone
            # the largest value written: half floats overflow to infinity above 65504
            "OUT_MAX": "65504.0" if k > 1 else "3.0e38",
            **self.ism_defines(),
            "DIFFUSE": int("irradiance" in self.makes),
            "DELTA": int(self.delta),
        }
        self.prog = compute(ctx, "glossy.glsl", defines)
        # as gather.py's: K > 1 feeds the filter alone, in half floats
        self.images = {role: ctx.texture(self.size, 4, dtype="f2" if k > 1 else "f4")
                       for role in self.makes}  # fmt: skip

    def execute(self, f) -> None:
        gbuf = self.get(f, "gbuffer")
        textures = {"u_position": gbuf.position, "u_normal": gbuf.normal, "u_albedo": gbuf.albedo}
        bind_vpl_sum(self, f, self.prog, textures, self.size, self.k)
        set_uniforms(self.prog, {"u_eye": self.get(f, "camera").eye})
        units = {"radiance": OUT_IMAGE, "irradiance": OUT_IMAGE_2}
        for role, image in self.images.items():
            image.bind_to_image(units[role], read=False, write=True)
        self.prog.run(*self.groups)
        self.ctx.memory_barrier(moderngl.TEXTURE_FETCH_BARRIER_BIT)
        for role, image in self.images.items():
            self.put(f, role, image)


class GlossyDiffuseGather(GlossyGather):
    makes = ("irradiance", "radiance")


class GlossyDeltaGather(GlossyGather):
    """GlossyDiffuseGather's pass over the pairs with a glossy end only (`--glossy-scale
    0.5`: this pass at half resolution beside the diffuse gather at full): at glossy
    receivers, which the diffuse gather leaves 0, the one-pass gather's outputs; at
    Lambertian ones the radiance and what their glossy VPLs change in the irradiance."""

    makes = ("irradiance", "radiance")
    delta = True
