"""Materials in linear RGB, with one of two BRDFs:

* `lambert`: albedo/π, the default of built-in scenes, OBJ/MTL files and scene files
  that give no metallic or roughness;
* `gltf`: glTF 2.0 metallic-roughness (the specification's appendix B: GGX, height-
  correlated Smith, Schlick Fresnel with F0 = mix(0.04, base, metallic), diffuse
  (1 − F)·base·(1 − metallic)/π), the BRDF of glTF files and of scene-file materials
  that set metallic or roughness. Roughness is clamped below ROUGHNESS_MIN for direct
  light and below VPL_ROUGHNESS_MIN for light from VPLs (docs/technique.md says why).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError

BRDFS = ("lambert", "gltf")
DIELECTRIC_F0 = 0.04  # glTF: the Fresnel reflectance at normal incidence of non-metals
# Roughness limits: below ROUGHNESS_MIN (α = 0.0025) the GGX peak of a point light is
# narrower than a pixel's footprint at 1080p; a VPL stands for a patch of surface, and a
# lobe narrower than the angle between neighbouring VPLs shows each one as a separate
# highlight, so light from VPLs is shaded with roughness at least VPL_ROUGHNESS_MIN (at
# the sender and the receiver; docs/technique.md gives the measurement).
ROUGHNESS_MIN = 0.05
VPL_ROUGHNESS_MIN = 0.25
LAMBERT_ROUGHNESS = -1.0  # the G-buffer's and VPLs' roughness of a Lambertian surface


@dataclass
class Material:
    """Base colour `albedo` (a linear factor) × `texture` (8-bit sRGB, (H, W, 3|4), top row
    first, sampled at the mesh's uvs with v pointing down the image as in glTF). `brdf`
    picks the BRDF (see the module); `metallic` and `roughness` are read by `gltf` alone,
    each × its channel of `metallic_roughness_texture` where there is one (glTF's
    metallicRoughnessTexture: 8-bit linear, (H, W, 3|4), roughness in G, metallic in B,
    sampled as `texture` is).

    One-sided materials reflect only on the side their normal faces and are black on the
    other; every surface still blocks light from both sides.
    """

    albedo: tuple[float, float, float] = (0.8, 0.8, 0.8)
    two_sided: bool = False
    name: str = "material"
    texture: np.ndarray | None = None
    metallic: float = 0.0
    roughness: float = 1.0
    brdf: str = "lambert"
    metallic_roughness_texture: np.ndarray | None = None
    # What validate() last passed (every frame asks; materials rarely change).
    _valid: tuple | None = field(default=None, init=False, repr=False, compare=False)

    @property
    def glossy(self) -> bool:
        return self.brdf == "gltf"

    def validate(self, where: str) -> None:
        key = self._key()
        if key is not None and key == self._valid:
            return
        self._check(where)
        self._valid = key

    def _key(self) -> tuple | None:
        """The fields as they are now (None where the albedo is not three numbers, which
        _check then refuses); NaN never equals itself, so it is checked every time."""
        try:
            albedo = tuple(float(c) for c in self.albedo)
        except (TypeError, ValueError):
            return None
        images = tuple(
            (id(t), getattr(t, "shape", None), str(getattr(t, "dtype", "")))
            for t in (self.texture, self.metallic_roughness_texture)
        )
        return (albedo, self.two_sided, self.metallic, self.roughness, self.brdf, images)

    def _check(self, where: str) -> None:
        a = np.asarray(self.albedo, dtype=np.float64)
        if a.shape != (3,) or not np.isfinite(a).all() or (a < 0).any() or (a > 1).any():
            raise InputError(f"{where}: albedo {self.albedo} must be three finite values in [0, 1]")
        for name in ("metallic", "roughness"):
            v = getattr(self, name)
            if not (isinstance(v, int | float) and 0.0 <= v <= 1.0):
                raise InputError(f"{where}: {name} {v!r} must be a number in [0, 1]")
        if self.brdf not in BRDFS:
            raise InputError(
                f"{where}: brdf {self.brdf!r} unknown; choose one of {', '.join(BRDFS)}"
            )
        for name, kind in (("texture", "sRGB"), ("metallic_roughness_texture", "linear")):
            t = getattr(self, name)
            if t is None:
                continue
            ok = isinstance(t, np.ndarray) and t.dtype == np.uint8 and t.ndim == 3
            if not ok or t.shape[2] not in (3, 4) or min(t.shape[:2]) < 1:
                raise InputError(f"{where}: {name} must be an (H, W, 3 or 4) uint8 {kind} array")

    def shading_albedo(self) -> np.ndarray:
        """The linear factor the shaders multiply the texture by: the base colour."""
        return np.asarray(self.albedo, np.float64)

    def shading_lobe(self) -> tuple[float, float]:
        """(roughness, metallic) factors as the G-buffer and the VPLs carry them (the
        shaders multiply in the metallic-roughness texture): roughness LAMBERT_ROUGHNESS
        marks a Lambertian surface."""
        if not self.glossy:
            return LAMBERT_ROUGHNESS, 0.0
        return float(self.roughness), float(self.metallic)

    def lobe_image(self) -> np.ndarray | None:
        """The metallic-roughness texture the shaders read (None: the factors alone)."""
        return self.metallic_roughness_texture if self.glossy else None
