"""A scene: meshes, one camera and one light. Plain data; the renderer reads it every frame."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .camera import Camera
from .lights import DirectionalLight, Light, SpotLight
from .mesh import Mesh


@dataclass
class Scene:
    meshes: list[Mesh]
    camera: Camera
    light: Light
    name: str = "scene"
    description: str = ""
    extra: dict = field(default_factory=dict)

    def validate(self) -> None:
        if not self.meshes:
            raise InputError(f"scene '{self.name}': it has no meshes")
        for m in self.meshes:
            m.validate()
        self.camera.validate()
        if not isinstance(self.light, SpotLight | DirectionalLight):
            raise InputError(f"scene '{self.name}': light must be a SpotLight or DirectionalLight")
        self.light.validate()

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        pts = np.concatenate([m.world_positions() for m in self.meshes])
        return pts.min(0).astype(np.float64), pts.max(0).astype(np.float64)

    def bounding_sphere(self) -> tuple[np.ndarray, float]:
        lo, hi = self.bounds()
        return 0.5 * (lo + hi), float(0.5 * np.linalg.norm(hi - lo))

    def depth_range(
        self, eye, sphere: tuple[np.ndarray, float] | None = None
    ) -> tuple[float, float]:
        """Near and far planes that enclose the whole scene as seen from `eye`; `sphere` is
        bounding_sphere() when the caller already has it (it transforms every vertex)."""
        c, r = sphere or self.bounding_sphere()
        dist = float(np.linalg.norm(np.asarray(eye, np.float64) - c))
        far = dist + r * 1.01
        near = max(far * 1e-4, dist - r * 1.01, 1e-3)
        return near, far
