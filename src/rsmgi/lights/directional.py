"""A directional light: irradiance in W/m² perpendicular to its direction; one orthographic
RSM view of half-width `extent` around `center`."""

from __future__ import annotations

import numpy as np

from ..scene import DirectionalLight, Scene
from .base import LightKind, LightSetup, luminance, register, rgb


class Directional(LightKind):
    data = DirectionalLight
    module = "lights/directional.glsl"

    def setup(self, light: DirectionalLight, scene: Scene, sphere, rsm_size: int) -> LightSetup:
        centre, radius = sphere
        distance = 1.01 * (radius + float(np.linalg.norm(np.asarray(light.center) - centre)))
        eye = light.eye(distance)
        near, far = scene.depth_range(eye, sphere)
        axis = np.asarray(light.direction, np.float64)
        axis /= np.linalg.norm(axis)
        texel = 2 * light.extent / rsm_size
        power = np.asarray(light.irradiance, np.float64)
        return LightSetup(
            self,
            (light.projection(near, far) @ light.view(distance))[None],
            {
                "u_light_pos": eye,  # the eye of the orthographic RSM
                "u_light_axis": axis,
                "u_light_power": power,
                "u_texel_area": texel * texel,
                "u_texel_world": texel,
            },
            luminance(power) * (2 * light.extent) ** 2,  # through the RSM's square
            float(power.max()) * texel * texel,
        )

    def mitsuba(self, light: DirectionalLight) -> dict:
        return {
            "type": "directional",
            "irradiance": rgb(light.irradiance),
            "direction": [float(v) for v in light.direction],
        }


register(Directional())
