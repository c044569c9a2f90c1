"""A scene: meshes, one camera and one light. Plain data; the renderer reads it every frame."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .camera import Camera
from .lights import LIGHT_TYPES, Light
from .limits import MIN_SCENE_RADIUS
from .mesh import Mesh, check_transforms, refresh_world

MAX_LIGHTS = 16


@dataclass
class Scene:
    """`lights`: one light or a list of up to MAX_LIGHTS of any kind (spot, directional,
    point). `scene.light` is the first, for one-light scenes."""

    meshes: list[Mesh]
    camera: Camera
    lights: list[Light] | Light
    name: str = "scene"
    description: str = ""
    extra: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        if isinstance(self.lights, LIGHT_TYPES):
            self.lights = [self.lights]

    @property
    def light(self) -> Light:
        return self.lights[0]

    @light.setter
    def light(self, value: Light) -> None:
        self.lights = [value]

    def validate(self) -> tuple[np.ndarray, float]:
        """Check everything; returns the bounding sphere it computed on the way."""
        where = f"scene '{self.name}'"
        if not isinstance(self.meshes, list | tuple) or not self.meshes:
            raise InputError(f"{where}: meshes must be a non-empty list of Mesh")
        for m in self.meshes:
            if not isinstance(m, Mesh):
                raise InputError(f"{where}: meshes must be Mesh objects, not {type(m).__name__}")
        try:  # the transforms of all meshes at once
            for m in self.meshes:
                m.validate(transform=False)
            check_transforms(self.meshes)
        except InputError:
            for m in self.meshes:  # the error that mesh by mesh comes first
                m.validate()
            raise
        if not isinstance(self.camera, Camera):
            raise InputError(f"{where}: camera must be a Camera, not {type(self.camera).__name__}")
        self.camera.validate()
        sphere = self.bounding_sphere()
        if sphere[1] < MIN_SCENE_RADIUS:
            raise InputError(
                f"{where}: all its vertices lie within {MIN_SCENE_RADIUS:g} m of one point; "
                "there is nothing to light"
            )
        if isinstance(self.lights, LIGHT_TYPES):
            self.lights = [self.lights]
        kinds = ", ".join(t.__name__ for t in LIGHT_TYPES)
        if not isinstance(self.lights, list | tuple) or not 1 <= len(self.lights) <= MAX_LIGHTS:
            raise InputError(f"{where}: lights must be a list of 1 to {MAX_LIGHTS} lights")
        for light in self.lights:
            if not isinstance(light, LIGHT_TYPES):
                raise InputError(
                    f"{where}: a light must be one of {kinds}, not {type(light).__name__}"
                )
            light.validate()
        return sphere

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        refresh_world(self.meshes)
        lo, hi = zip(*(m.world_bounds() for m in self.meshes), strict=True)
        return np.min(lo, 0).astype(np.float64), np.max(hi, 0).astype(np.float64)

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
