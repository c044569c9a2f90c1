"""The light-kind interface, and one frame's lights laid out in the RSM atlas."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from ..scene import Scene

MAX_VIEWS = 6  # RSM views of one light (a point light's cube); shaders size arrays by it
LUMINANCE = np.array([0.2126, 0.7152, 0.0722])


@dataclass
class LightSetup:
    """One light, this frame: what its GLSL module and the RSM need."""

    kind: LightKind
    views: np.ndarray  # (V, 4, 4) world → clip of each RSM view
    uniforms: dict  # its GLSL module's uniforms
    luminance: float  # luminance of the power it emits (W)
    texel_flux: float  # flux of a white texel on its axis (W), for the rsm-flux view
    first_tile: int = 0  # its views occupy atlas tiles first_tile … first_tile + V − 1


@dataclass
class LightsSetup:
    """Every light of the frame, their RSM views packed as square tiles of one atlas."""

    lights: list[LightSetup]
    rsm_size: int
    # What the RSM's flux, and so every VPL and indirect signal of the frame, is stored
    # multiplied by (power_scale): a power of two near R²/Φ (R the scene's radius, Φ the
    # lights' power), so the signals are of order albedo/4π whatever the lights' units,
    # and the half floats that the interleaved path keeps them in neither flush a dim
    # light's to zero nor overflow a bright one's. A power of two, so that scaling and
    # unscaling round nothing: a light 2⁻²⁰ as bright gives the same bits inside the frame.
    power_scale: float = 1.0
    tiles_side: int = field(init=False)  # a power of two: the atlas is tiles_side² tiles

    def __post_init__(self) -> None:
        tile = 0
        for light in self.lights:
            light.first_tile = tile
            tile += len(light.views)
            light.uniforms["u_power_scale"] = self.power_scale  # read by the RSM passes
        self.tiles_side = 1 << math.ceil(math.log2(math.ceil(math.sqrt(tile))))

    @classmethod
    def from_scene(
        cls, scene: Scene, rsm_size: int, sphere, kinds: dict | None = None
    ) -> LightsSetup:
        """`kinds`: light class → kind, where the BuildConfig picks another than the default
        (passes/factory.py, `light_kinds`)."""
        kinds = kinds or {}
        setups = []
        for light in scene.lights:
            kind = kinds.get(type(light)) or kind_of(light)
            setups.append(kind.setup(light, scene, sphere, rsm_size))
        power = sum(light.luminance for light in setups)
        return cls(setups, rsm_size, power_scale(float(sphere[1]), power))

    @property
    def views(self) -> int:
        return sum(len(light.views) for light in self.lights)

    @property
    def atlas_size(self) -> int:
        return self.tiles_side * self.rsm_size

    @property
    def region(self) -> tuple[int, int]:
        """The atlas texels in use (whole rows of tiles): the grid sampler covers these."""
        cols = min(self.views, self.tiles_side)
        rows = math.ceil(self.views / self.tiles_side)
        return cols * self.rsm_size, rows * self.rsm_size

    def tile_origin(self, tile: int) -> tuple[int, int]:
        return (tile % self.tiles_side) * self.rsm_size, (tile // self.tiles_side) * self.rsm_size

    def shadow_uniforms(self, light: LightSetup) -> dict:
        """The views and atlas tiles of `light`, for shadow.glsl."""
        count = len(light.views)
        views = np.zeros((MAX_VIEWS, 4, 4))
        views[:count] = light.views
        tiles = np.zeros((MAX_VIEWS, 2))
        tiles[:count] = [self.tile_origin(light.first_tile + v) for v in range(count)]
        return {
            "u_light_view_proj": views,
            "u_tile_origin": tiles,
            "u_rsm_size": float(self.rsm_size),
        }

    @property
    def emitted_luminance(self) -> float:
        return sum(light.luminance for light in self.lights)

    def flux_display_scale(self) -> float:
        """1 / the brightest light's on-axis white texel flux: rsm-flux reads ~albedo."""
        return 1.0 / max(max(light.texel_flux for light in self.lights), 1e-30)


def power_scale(radius: float, power: float) -> float:
    """2^round(log2(R²/Φ)), within float's range (LightsSetup.power_scale)."""
    if power <= 0.0:
        return 1.0
    return 2.0 ** min(max(round(math.log2(radius * radius / power)), -100), 100)


class LightKind:
    """One kind of light. Subclasses set `data` (the scene class), `module` (the GLSL file)
    and implement `setup` and `mitsuba`."""

    data: type
    module: str

    def setup(self, light, scene: Scene, sphere, rsm_size: int) -> LightSetup:
        raise NotImplementedError

    def mitsuba(self, light) -> dict:
        """The light as a Mitsuba 3 emitter dict, in the same units."""
        raise NotImplementedError


KINDS: dict[type, LightKind] = {}


def register(kind: LightKind) -> LightKind:
    KINDS[kind.data] = kind
    return kind


def kind_of(light) -> LightKind:
    try:
        return KINDS[type(light)]
    except KeyError:
        known = ", ".join(t.__name__ for t in KINDS)
        raise InputError(f"light: {type(light).__name__} is not a light kind ({known})") from None


def luminance(rgb) -> float:
    return float(np.asarray(rgb, np.float64) @ LUMINANCE)


def rgb(value) -> dict:
    return {"type": "rgb", "value": [float(v) for v in value]}
