"""A scene: meshes, one camera and one light. Plain data; the renderer reads it every frame."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .camera import Camera
from .lights import DirectionalLight, Light, SpotLight
from .limits import MIN_SCENE_RADIUS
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
        where = f"scene '{self.name}'"
        if not isinstance(self.meshes, list | tuple) or not self.meshes:
            raise InputError(f"{where}: meshes must be a non-empty list of Mesh")
        for m in self.meshes:
            if not isinstance(m, Mesh):
                raise InputError(f"{where}: meshes must be Mesh objects, not {type(m).__name__}")
            m.validate()
        if not isinstance(self.camera, Camera):
            raise InputError(f"{where}: camera must be a Camera, not {type(self.camera).__name__}")
        self.camera.validate()
        if self.bounding_sphere()[1] < MIN_SCENE_RADIUS:
            raise InputError(
                f"{where}: all its vertices lie within {MIN_SCENE_RADIUS:g} m of one point; "
                "there is nothing to light"
            )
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
