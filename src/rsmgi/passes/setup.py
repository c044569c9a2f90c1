"""Per-frame camera parameters, computed on the CPU from the scene (no GPU data). The
lights' are in rsmgi.lights."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scene import Scene


@dataclass
class CameraSetup:
    view: np.ndarray
    proj: np.ndarray
    eye: np.ndarray
    near: float
    far: float
    width: int
    height: int

    @property
    def view_proj(self) -> np.ndarray:
        return self.proj @ self.view

    @classmethod
    def from_scene(cls, scene: Scene, width: int, height: int, sphere=None) -> CameraSetup:
        """`sphere`: the scene's bounding_sphere(), if the caller has it already."""
        cam = scene.camera
        near, far = scene.depth_range(cam.eye, sphere)
        # Infinite far plane: light volumes that reach past the scene are never clipped,
        # so the splat pass can draw their back faces as they are.
        return cls(
            cam.view(),
            cam.projection(width / height, near, None),
            np.asarray(cam.eye, np.float64),
            near,
            far,
            width,
            height,
        )
