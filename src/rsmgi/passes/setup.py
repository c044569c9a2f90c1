"""Per-frame camera and light parameters, computed on the CPU from the scene (no GPU data)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..scene import DirectionalLight, Scene, SpotLight
from .defines import LIGHT_DIRECTIONAL, LIGHT_SPOT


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


@dataclass
class LightSetup:
    """Everything the RSM, direct and VPL passes need to know about the light."""

    kind: int
    view_proj: np.ndarray
    position: np.ndarray  # spot position, or the eye of the orthographic RSM
    axis: np.ndarray  # unit direction of travel along the axis
    power: np.ndarray  # W/sr (spot) or W/m² (directional)
    beam: float  # radians
    cutoff: float  # radians
    tan_half_fov: float
    texel_area: float  # directional: m² per RSM texel
    texel_world: float  # spot: texel size at unit distance; directional: texel size (m)
    rsm_size: int

    @classmethod
    def from_scene(cls, scene: Scene, rsm_size: int, sphere=None) -> LightSetup:
        """`sphere`: the scene's bounding_sphere(), if the caller has it already."""
        light = scene.light
        sphere = sphere or scene.bounding_sphere()
        axis = np.asarray(light.direction, np.float64)
        axis /= np.linalg.norm(axis)
        if isinstance(light, SpotLight):
            near, far = scene.depth_range(light.position, sphere)
            tan_half = float(np.tan(np.radians(light.cutoff)))
            return cls(
                LIGHT_SPOT,
                light.projection(near, far) @ light.view(),
                np.asarray(light.position, np.float64),
                axis,
                np.asarray(light.intensity, np.float64),
                np.radians(light.beam_width),
                np.radians(light.cutoff),
                tan_half,
                0.0,
                2 * tan_half / rsm_size,
                rsm_size,
            )
        assert isinstance(light, DirectionalLight)
        centre, radius = sphere
        distance = radius + float(np.linalg.norm(np.asarray(light.center) - centre))
        eye = light.eye(distance * 1.01)
        near, far = scene.depth_range(eye, sphere)
        texel = 2 * light.extent / rsm_size
        return cls(
            LIGHT_DIRECTIONAL,
            light.projection(near, far) @ light.view(distance * 1.01),
            eye,
            axis,
            np.asarray(light.irradiance, np.float64),
            0.0,
            0.0,
            0.0,
            texel * texel,
            texel,
            rsm_size,
        )

    def uniforms(self) -> dict:
        return {
            "u_light_kind": self.kind,
            "u_light_view_proj": self.view_proj,
            "u_light_pos": self.position,
            "u_light_axis": self.axis,
            "u_light_power": self.power,
            "u_beam": float(self.beam),
            "u_cutoff": float(self.cutoff),
            "u_tan_half_fov": self.tan_half_fov,
            "u_texel_area": self.texel_area,
            "u_texel_world": self.texel_world,
            "u_rsm_size": (float(self.rsm_size), float(self.rsm_size)),
        }

    def emitted_luminance(self) -> float:
        """Luminance of the power the light emits (W): spot I·∫f dω, directional E·area."""
        y = float(self.power @ np.array([0.2126, 0.7152, 0.0722]))
        if self.kind == LIGHT_SPOT:
            theta = np.linspace(0.0, self.cutoff, 4097)
            ramp = np.clip((self.cutoff - theta) / max(self.cutoff - self.beam, 1e-9), 0, 1)
            f = np.where(theta <= self.beam, 1.0, ramp)
            return y * 2 * np.pi * float(np.trapezoid(f * np.sin(theta), theta))
        return y * self.texel_area * self.rsm_size**2

    def flux_display_scale(self) -> float:
        """1 / the flux of a white texel on the light's axis: turns rsm-flux into ~albedo."""
        peak = float(self.power.max()) or 1.0
        if self.kind == LIGHT_SPOT:
            return 1.0 / (peak * self.texel_world**2)
        return 1.0 / (peak * self.texel_area)
