"""A spot light: Mitsuba's `spot` profile, intensity in W/sr; one perspective RSM view
whose frustum is the cone."""

from __future__ import annotations

import functools

import numpy as np

from ..scene import Scene, SpotLight
from ..scene.camera import mitsuba_to_world
from .base import LightKind, LightSetup, luminance, register, rgb


def cone_power_factor(light: SpotLight) -> float:
    """∫ f dω over the cone (sr) of the light's profile (SpotLight.falloff)."""
    return _cone_integral(float(light.beam_width), float(light.cutoff))


@functools.lru_cache(maxsize=64)  # every frame asks; the cone rarely changes
def _cone_integral(beam_width: float, cutoff: float) -> float:
    light = SpotLight(beam_width=beam_width, cutoff=cutoff)
    theta = np.linspace(0.0, np.radians(cutoff), 4097)
    f = light.falloff(np.cos(theta))
    return 2 * np.pi * float(np.trapezoid(f * np.sin(theta), theta))


class Spot(LightKind):
    data = SpotLight
    module = "lights/spot.glsl"

    def setup(self, light: SpotLight, scene: Scene, sphere, rsm_size: int) -> LightSetup:
        near, far = scene.depth_range(light.position, sphere)
        axis = np.asarray(light.direction, np.float64)
        axis /= np.linalg.norm(axis)
        tan_half = float(np.tan(np.radians(light.cutoff)))
        texel = 2 * tan_half / rsm_size  # at unit distance
        beam, cutoff = np.radians(light.beam_width), np.radians(light.cutoff)
        power = np.asarray(light.intensity, np.float64)
        return LightSetup(
            self,
            (light.projection(near, far) @ light.view())[None],
            {
                "u_light_pos": np.asarray(light.position, np.float64),
                "u_light_axis": axis,
                "u_light_power": power,
                "u_beam": float(beam),
                "u_cutoff": float(cutoff),
                "u_tan_half_fov": tan_half,
                "u_texel_world": texel,
            },
            luminance(power) * cone_power_factor(light),
            float(power.max()) * texel**2,
        )

    def mitsuba(self, light: SpotLight) -> dict:
        d = np.asarray(light.direction, np.float64)
        up = (1.0, 0.0, 0.0) if abs(d[1] / np.linalg.norm(d)) > 0.99 else (0.0, 1.0, 0.0)
        target = np.asarray(light.position, np.float64) + d
        # Mitsuba's spot: intensity on the axis, 1 within beam_width, linear in angle to
        # 0 at cutoff_angle — the same profile as rsmgi's SpotLight.
        return {
            "type": "spot",
            "intensity": rgb(light.intensity),
            "cutoff_angle": float(light.cutoff),
            "beam_width": float(light.beam_width),
            "to_world": mitsuba_to_world(light.position, target, up),
        }


register(Spot())
