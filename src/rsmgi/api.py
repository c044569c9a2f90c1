"""The Python entry points: `rsmgi.render(scene, ...)` and `rsmgi.save(path, image)`."""

from __future__ import annotations

import os

import moderngl
import numpy as np

from .errors import InputError
from .gpu import create_context
from .image_io import check_writable, write_exr, write_png
from .pipeline import Renderer
from .scene import Scene, load
from .settings import RenderSettings


def render(
    scene: Scene | str = "spheres",
    *,
    ctx: moderngl.Context | None = None,
    gpu: int | None = None,
    out: str | os.PathLike | None = None,
    view: str = "combined",
    **settings,
) -> np.ndarray:
    """Render one frame; returns linear HDR radiance (or `view`) as (H, W, 3) float32.

    `scene` is a Scene or a built-in name; settings are the fields of BuildConfig and
    FrameParams (width, height, vpls, rsm_size, indirect, gi, exposure, gi_intensity, ...).
    `out` also writes the image: `.png` tone-mapped sRGB (as `rsmgi render`), `.exr` linear.
    """
    s = RenderSettings(**settings)
    scene = _scene(scene)
    path = check_writable(out) if out is not None else None
    own = ctx is None
    ctx = ctx or create_context(gpu)
    try:
        with Renderer(ctx, s, scene=scene) as renderer:
            renderer.render_frame(scene)
            image = renderer.read(view)
            png = path is not None and path.suffix.lower() == ".png"
            display = renderer.read_display(view) if png else None
    finally:
        if own:
            ctx.release()
    if path is not None:
        save(path, image if display is None else display)
    return image


def save(path: str | os.PathLike, image: np.ndarray) -> None:
    """Write an image atomically: a `.exr` gets linear float RGB (as `Renderer.read()` returns
    it), a `.png` gets 8-bit sRGB (as `Renderer.read_display()` returns it)."""
    p = check_writable(path)
    a = np.asarray(image)
    if a.ndim != 3 or a.shape[2] != 3:
        raise InputError(f"save: image must be (H, W, 3), not {a.shape}")
    if p.suffix.lower() == ".exr":
        write_exr(p, a)
    elif a.dtype != np.uint8:
        raise InputError(
            "save: a .png takes 8-bit sRGB (Renderer.read_display()); "
            "write linear radiance (Renderer.read()) to .exr"
        )
    else:
        write_png(p, a)


def _scene(scene: object) -> Scene:
    if isinstance(scene, str):
        return load(scene)
    if not isinstance(scene, Scene):
        raise InputError(
            f"scene: expected a Scene or a built-in scene name, not {type(scene).__name__}"
        )
    return scene
