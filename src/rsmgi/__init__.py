"""rsmgi: real-time dynamic global illumination with Reflective Shadow Maps and
Instant Radiosity, in physical units."""

from .api import render
from .errors import ContextError, InputError
from .pipeline import Renderer
from .settings import RenderSettings

__version__ = "0.1.0"
__all__ = ["ContextError", "InputError", "RenderSettings", "Renderer", "__version__", "render"]
