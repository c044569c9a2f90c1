"""A point light: isotropic, intensity in W/sr (Mitsuba's `point`); its RSM is a cube of
six 90° perspective views (docs/technique.md says why a cube and not two paraboloids)."""

from __future__ import annotations

import numpy as np

from ..scene import PointLight, Scene
from ..scene.camera import look_at, perspective
from .base import LightKind, LightSetup, luminance, register, rgb

# Cube faces in the order point.glsl's light_view() numbers them: +x −x +y −y +z −z,
# with an up vector for each that is not parallel to it.
FACES = (
    ((1, 0, 0), (0, 1, 0)),
    ((-1, 0, 0), (0, 1, 0)),
    ((0, 1, 0), (0, 0, 1)),
    ((0, -1, 0), (0, 0, 1)),
    ((0, 0, 1), (0, 1, 0)),
    ((0, 0, -1), (0, 1, 0)),
)
# Their world-to-view rotations, once: a face's view is this and a translation.
FACE_ROTATIONS = np.stack([look_at((0, 0, 0), d, up) for d, up in FACES])


class Point(LightKind):
    data = PointLight
    module = "lights/point.glsl"

    def setup(self, light: PointLight, scene: Scene, sphere, rsm_size: int) -> LightSetup:
        near, far = scene.depth_range(light.position, sphere)
        pos = np.asarray(light.position, np.float64)
        proj = perspective(90.0, 1.0, near, far)
        views = FACE_ROTATIONS.copy()  # = look_at(pos, pos + d, up) of each face
        views[:, :3, 3] = -FACE_ROTATIONS[:, :3, :3] @ pos
        views = proj @ views
        return self._setup(light, views, rsm_size, {})

    def _setup(
        self, light: PointLight, views, rsm_size: int, extra: dict, peak: float = 1.0
    ) -> LightSetup:
        """`peak`: the on-axis texel's solid angle in units of texel² (4 on a paraboloid)."""
        texel = 2.0 / rsm_size  # a texel's side at unit distance (cube) or in uv (paraboloid)
        power = np.asarray(light.intensity, np.float64)
        uniforms = {
            "u_light_pos": np.asarray(light.position, np.float64),
            "u_light_power": power,
            "u_texel_world": texel,
            **extra,
        }
        return LightSetup(
            self,
            views,
            uniforms,
            luminance(power) * 4 * np.pi,
            float(power.max()) * peak * texel**2,
        )

    def mitsuba(self, light: PointLight) -> dict:
        return {
            "type": "point",
            "intensity": rgb(light.intensity),
            "position": [float(v) for v in light.position],
        }


register(Point())


class ParaboloidPoint(Point):
    """A point light with a dual-paraboloid RSM (two hemispheres): `--point-rsm
    paraboloid`, kept to measure against the cube (docs/technique.md)."""

    module = "lights/point_paraboloid.glsl"

    def setup(self, light: PointLight, scene: Scene, sphere, rsm_size: int) -> LightSetup:
        far = scene.depth_range(light.position, sphere)[1]
        pos = np.asarray(light.position, np.float64)
        # look_at looks down −z: turn half a turn about y (a rotation, not a mirror, so the
        # winding and gl_FrontFacing stay) to put the pole on +z.
        flip = np.diag([-1.0, 1.0, -1.0, 1.0])
        views = np.stack(
            [flip @ look_at(pos, pos + pole, (0.0, 0.0, 1.0)) for pole in ((0, 1, 0), (0, -1, 0))]
        )
        return self._setup(light, views, rsm_size, {"u_near": 0.0, "u_far": 1.01 * far}, 4.0)
