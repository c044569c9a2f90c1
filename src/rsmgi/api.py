"""The Python entry point: `rsmgi.render(scene, width=..., height=..., **settings)`."""

from __future__ import annotations

import moderngl
import numpy as np

from .gpu import create_context
from .pipeline import Renderer
from .scene import Scene, load
from .settings import RenderSettings


def render(
    scene: Scene | str = "spheres",
    *,
    ctx: moderngl.Context | None = None,
    gpu: int | None = None,
    **settings,
) -> np.ndarray:
    """Render one frame; returns linear HDR radiance (or the chosen view) as (H, W, 3) float32.

    `scene` is a Scene or a built-in name; settings are those of RenderSettings
    (width, height, vpls, rsm_size, indirect, gi, view, exposure, gi_intensity, ...).
    """
    s = RenderSettings.from_kwargs(**settings)
    if isinstance(scene, str):
        scene = load(scene)
    own = ctx is None
    ctx = ctx or create_context(gpu)
    try:
        renderer = Renderer(ctx, s)
        renderer.render_frame(scene)
        return renderer.read()
    finally:
        if own:
            ctx.release()
