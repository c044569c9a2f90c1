"""Lambertian materials in linear RGB."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError


@dataclass
class Material:
    """A Lambertian (diffuse) BRDF albedo/π.

    One-sided materials reflect only on the side their normal faces and are black on the
    other; every surface still blocks light from both sides.
    """

    albedo: tuple[float, float, float] = (0.8, 0.8, 0.8)
    two_sided: bool = False
    name: str = "material"

    def validate(self, where: str) -> None:
        a = np.asarray(self.albedo, dtype=np.float64)
        if a.shape != (3,) or not np.isfinite(a).all() or (a < 0).any() or (a > 1).any():
            raise InputError(f"{where}: albedo {self.albedo} must be three finite values in [0, 1]")
