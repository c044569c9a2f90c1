"""Light kinds: each is one Python class here (its RSM views, its shader uniforms, its
emitted power, its Mitsuba export) and one GLSL module in shaders/lights/ (its distance,
irradiance, RSM texel power and view choice). The scene's data classes (scene/lights.py)
stay plain data. docs/architecture.md says how to add a kind.
"""

from .base import KINDS, MAX_VIEWS, LightKind, LightSetup, LightsSetup, kind_of
from .directional import Directional
from .point import Point
from .spot import Spot

__all__ = [
    "KINDS",
    "MAX_VIEWS",
    "Directional",
    "LightKind",
    "LightSetup",
    "LightsSetup",
    "Point",
    "Spot",
    "kind_of",
]
