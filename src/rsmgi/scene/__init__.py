"""Scene model: plain numpy data with no GL imports."""

from .builtin import SCENES, load
from .camera import Camera
from .lights import DirectionalLight, PointLight, SpotLight
from .material import Material
from .mesh import Mesh, box, quad, rotate_y, translate, uv_sphere
from .scene import Scene

__all__ = [
    "SCENES",
    "Camera",
    "DirectionalLight",
    "Material",
    "Mesh",
    "PointLight",
    "Scene",
    "SpotLight",
    "box",
    "load",
    "quad",
    "rotate_y",
    "translate",
    "uv_sphere",
]
