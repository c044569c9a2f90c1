"""rsmgi: real-time dynamic global illumination with Reflective Shadow Maps and
Instant Radiosity, in physical units.

`rsmgi.scene` is plain numpy; the GL parts load only when `render` or `Renderer` is used.
"""

from .errors import ContextError, InputError

__version__ = "0.1.0"
__all__ = ["ContextError", "InputError", "RenderSettings", "Renderer", "__version__", "render"]


def __getattr__(name: str):
    if name == "render":
        from .api import render

        return render
    if name == "Renderer":
        from .pipeline import Renderer

        return Renderer
    if name == "RenderSettings":
        from .settings import RenderSettings

        return RenderSettings
    raise AttributeError(f"module 'rsmgi' has no attribute {name!r}")
