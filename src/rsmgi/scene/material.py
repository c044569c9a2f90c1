"""Materials in linear RGB: a Lambertian (diffuse) BRDF albedo/π for now, with the glTF
metallic-roughness parameters kept for the glossy BRDF to come.

Until then a metal is shaded as a Lambertian surface of its base colour, not as
base × (1 − metallic): glTF's default metallicFactor is 1, so that rule would render most
files black (Khronos' BoxTextured among them), while the directional albedo of a rough
conductor with F0 = base colour is close to its base colour.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError


@dataclass
class Material:
    """Base colour `albedo` (a linear factor) × `texture` (8-bit sRGB, (H, W, 3|4), top row
    first, sampled at the mesh's uvs with v pointing down the image as in glTF). Shading
    is Lambertian with that albedo; `metallic` and `roughness` are kept for glossy shading
    (see the module's note).

    One-sided materials reflect only on the side their normal faces and are black on the
    other; every surface still blocks light from both sides.
    """

    albedo: tuple[float, float, float] = (0.8, 0.8, 0.8)
    two_sided: bool = False
    name: str = "material"
    texture: np.ndarray | None = None
    metallic: float = 0.0
    roughness: float = 1.0

    def validate(self, where: str) -> None:
        a = np.asarray(self.albedo, dtype=np.float64)
        if a.shape != (3,) or not np.isfinite(a).all() or (a < 0).any() or (a > 1).any():
            raise InputError(f"{where}: albedo {self.albedo} must be three finite values in [0, 1]")
        for name in ("metallic", "roughness"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and 0.0 <= v <= 1.0):
                raise InputError(f"{where}: {name} {v!r} must be a number in [0, 1]")
        t = self.texture
        if t is not None:
            ok = isinstance(t, np.ndarray) and t.dtype == np.uint8 and t.ndim == 3
            if not ok or t.shape[2] not in (3, 4) or min(t.shape[:2]) < 1:
                raise InputError(f"{where}: texture must be an (H, W, 3 or 4) uint8 sRGB array")

    def shading_albedo(self) -> np.ndarray:
        """The linear factor the shaders multiply the texture by (the module says why
        metallic does not darken it yet)."""
        return np.asarray(self.albedo, np.float64)
