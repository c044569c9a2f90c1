"""Everything that imports Mitsuba: variant choice, loading, rendering."""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..scene import Scene
from .export import export_scene

INSTALL_HINT = "the reference renderer needs Mitsuba 3: pip install 'rsmgi[reference]'"
_PROBE = (
    "import mitsuba as mi; mi.set_variant('llvm_ad_rgb'); "
    "mi.render(mi.load_dict(mi.cornell_box()), spp=1)"
)


def require_mitsuba():
    try:
        import mitsuba
    except ImportError:
        raise InputError(INSTALL_HINT) from None
    return mitsuba


@lru_cache(maxsize=1)
def choose_variant() -> str:
    """`llvm_ad_rgb` where it runs (it needs a working libLLVM, e.g. Debian's libllvm19),
    else `scalar_rgb`. A broken LLVM can abort the process, so it is tried in a child.
    RSMGI_MITSUBA_VARIANT overrides the choice."""
    forced = os.environ.get("RSMGI_MITSUBA_VARIANT")
    if forced:
        return forced
    require_mitsuba()
    try:
        ok = (
            subprocess.run(
                [sys.executable, "-c", _PROBE], capture_output=True, timeout=120
            ).returncode
            == 0
        )
    except subprocess.TimeoutExpired:
        ok = False
    return "llvm_ad_rgb" if ok else "scalar_rgb"


def to_mitsuba(value, mi):
    """Replace numpy 4×4 matrices by Mitsuba transforms, recursively."""
    if isinstance(value, dict):
        return {k: to_mitsuba(v, mi) for k, v in value.items()}
    if isinstance(value, np.ndarray) and value.shape == (4, 4):
        return mi.ScalarTransform4f(value.tolist())
    return value


def render_reference(
    scene: Scene, width: int, height: int, spp: int, bounces: str, seed: int = 0
) -> np.ndarray:
    """A path-traced image (H, W, 3) float32 of linear radiance."""
    mi = require_mitsuba()
    mi.set_variant(choose_variant())
    with tempfile.TemporaryDirectory(prefix="rsmgi-mitsuba-") as tmp:
        desc = export_scene(scene, width, height, spp, bounces, Path(tmp))
        mscene = mi.load_dict(to_mitsuba(desc, mi))
        image = mi.render(mscene, spp=spp, seed=seed)
    return np.array(image, dtype=np.float32)[..., :3]
