"""A pinhole perspective camera."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .limits import MAX_COORDINATE


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a × b of two 3-vectors (np.cross costs ten times more on vectors this small, and
    every light view of every frame takes two)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])  # fmt: skip


def look_at(eye, target, up) -> np.ndarray:
    """World-to-view matrix (right-handed, the camera looks down -z)."""
    eye, target, up = (np.asarray(v, np.float64) for v in (eye, target, up))
    f = target - eye
    f /= np.linalg.norm(f)
    s = _cross(f, up)
    s /= np.linalg.norm(s)
    u = _cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def mitsuba_to_world(eye, target, up) -> np.ndarray:
    """Mitsuba's look_at: the camera looks down +z with +x to the left, so world = view⁻¹
    with x and z flipped."""
    m = np.linalg.inv(look_at(eye, target, up))
    return m @ np.diag([-1.0, 1.0, -1.0, 1.0])


def perspective(fov_y_deg: float, aspect: float, near: float, far: float | None) -> np.ndarray:
    """OpenGL clip matrix for a full vertical field of view; `far=None` puts the far plane
    at infinity (with a small epsilon so that nothing is ever clipped there)."""
    t = 1.0 / np.tan(np.radians(fov_y_deg) / 2)
    m = np.zeros((4, 4))
    m[0, 0], m[1, 1] = t / aspect, t
    if far is None:
        eps = 1e-6
        m[2, 2] = eps - 1
        m[2, 3] = (eps - 2) * near
    else:
        m[2, 2] = (far + near) / (near - far)
        m[2, 3] = 2 * far * near / (near - far)
    m[3, 2] = -1
    return m


def orthographic(half_extent: float, near: float, far: float) -> np.ndarray:
    m = np.eye(4)
    m[0, 0] = m[1, 1] = 1.0 / half_extent
    m[2, 2] = -2 / (far - near)
    m[2, 3] = -(far + near) / (far - near)
    return m


@dataclass
class Camera:
    eye: tuple[float, float, float] = (0.0, 1.0, 4.0)
    target: tuple[float, float, float] = (0.0, 0.5, 0.0)
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    fov_y: float = 45.0  # full vertical field of view in degrees

    def validate(self) -> None:
        try:
            vals = np.array([*self.eye, *self.target, *self.up, self.fov_y], np.float64)
        except (TypeError, ValueError):
            vals = np.array([np.nan])
        if vals.shape != (10,) or not np.isfinite(vals).all():
            raise InputError("camera: eye, target and up must be 3 finite numbers, fov_y one")
        if not (np.abs(vals[:6]) <= MAX_COORDINATE).all():
            raise InputError(f"camera: eye and target must lie within ±{MAX_COORDINATE:g} m")
        if not 0 < self.fov_y < 180:
            raise InputError(f"camera: fov_y {self.fov_y} must be in (0, 180) degrees")
        d = np.subtract(self.target, self.eye)
        if np.linalg.norm(d) == 0 or np.linalg.norm(np.cross(d, self.up)) == 0:
            raise InputError("camera: eye, target and up must not be degenerate")

    def view(self) -> np.ndarray:
        return look_at(self.eye, self.target, self.up)

    def projection(self, aspect: float, near: float, far: float | None = None) -> np.ndarray:
        return perspective(self.fov_y, aspect, near, far)
