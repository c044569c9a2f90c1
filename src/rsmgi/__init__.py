"""rsmgi: real-time dynamic global illumination with Reflective Shadow Maps and
Instant Radiosity, in physical units.

`rsmgi.scene` is plain numpy; the GL parts load only when `render` or `Renderer` is used.
"""

from .errors import ContextError, InputError

__version__ = "0.1.0"
__all__ = [
    "BuildConfig",
    "ContextError",
    "FrameParams",
    "InputError",
    "RenderSettings",
    "Renderer",
    "__version__",
    "create_context",
    "render",
    "save",
]


def __getattr__(name: str):
    if name in ("render", "save"):
        from . import api

        return getattr(api, name)
    if name == "create_context":
        from .gpu import create_context

        return create_context
    if name == "Renderer":
        from .pipeline import Renderer

        return Renderer
    if name in ("RenderSettings", "BuildConfig", "FrameParams"):
        from . import settings

        return getattr(settings, name)
    raise AttributeError(f"module 'rsmgi' has no attribute {name!r}")
