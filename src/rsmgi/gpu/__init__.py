"""Everything that touches OpenGL objects lives under gpu/ and passes/."""

from .context import create_context, describe, is_software, max_image_size
from .shaders import compute, program, set_uniforms
from .timers import PassTimer

__all__ = [
    "PassTimer",
    "compute",
    "create_context",
    "describe",
    "is_software",
    "max_image_size",
    "program",
    "set_uniforms",
]
