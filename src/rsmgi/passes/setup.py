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

    def ray_matrix(self) -> np.ndarray:
        """M with M · (ndc.x, ndc.y, 1) along the world-space ray through that point of
        the image (unnormalised). Made from the inverse projection's near plane, in view
        space, where the eye is the origin: no cancellation against the eye's position
        (the far plane is at infinity, where inverse(view_proj) divides by ~0)."""
        inv = np.linalg.inv(self.proj.astype(np.float64))
        # inv · (x, y, -1, 1) = x·c0 + y·c1 + (c3 − c2): a near-plane point, homogeneous.
        a = np.stack([inv[:, 0], inv[:, 1], inv[:, 3] - inv[:, 2]], 1)
        w = a[3]  # constant in x and y for a perspective projection; > 0 on the near plane
        rotation = self.view[:3, :3].astype(np.float64).T  # view space to world
        return rotation @ a[:3] * np.sign(w[2])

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
