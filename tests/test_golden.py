"""Golden images of the built-in scenes on llvmpipe.

Tolerance (8-bit sRGB, per channel): mean |difference| ≤ 0.5 and the 99.5th percentile
≤ 6 levels, which absorbs rounding differences between Mesa builds but not a changed
light, shadow or bounce. A missing golden fails. On failure the image, the golden and a
magnified diff are written to tests/failures/. `make goldens` rewrites them (review first).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from helpers import render
from rsmgi.scene import SCENES, load

GOLDEN = Path(__file__).parent / "golden"
FAILURES = Path(__file__).parent / "failures"
SETTINGS = {"width": 96, "height": 72, "vpls": 256, "rsm_size": 256}
MEAN_LIMIT, P995_LIMIT = 0.5, 6.0


# The built-in scenes at the defaults, and the fast paths together on one scene.
CASES = {name: (name, {}) for name in SCENES}
CASES["cornell-interleaved-importance-ism"] = (
    "cornell",
    {
        "indirect": "interleaved",
        "vpl_sampling": "importance",
        "visibility": "ism",
        "ism_points": 16384,
    },
)
# Several lights of two kinds (a point light's six cube views and a spot in one RSM
# atlas, importance-sampled VPLs), with visibility.
CASES["room-ism"] = ("room", {"visibility": "ism", "ism_points": 16384})
CASES["spheres-half-res-jitter"] = (
    "spheres",
    {"indirect_scale": 0.5, "vpl_sampling": "jitter", "seed": 3},
)


@pytest.mark.parametrize("name", list(CASES))
def test01_builtin_scene_matches_its_golden(ctx, name):
    scene, extra = CASES[name]
    image = render(ctx, load(scene), **SETTINGS, **extra).read_display()
    path = GOLDEN / f"{name}.png"
    if os.environ.get("RSMGI_UPDATE_GOLDENS"):
        GOLDEN.mkdir(exist_ok=True)
        Image.fromarray(image).save(path)
    assert path.exists(), f"golden {path} is missing: run `make goldens` and review it"
    golden = np.asarray(Image.open(path).convert("RGB"))
    if golden.shape != image.shape:
        FAILURES.mkdir(exist_ok=True)
        Image.fromarray(image).save(FAILURES / f"{name}-actual.png")
    assert golden.shape == image.shape, f"{name}: size {image.shape} vs golden {golden.shape}"
    diff = np.abs(image.astype(np.int16) - golden.astype(np.int16))
    mean, p995 = diff.mean(), np.percentile(diff, 99.5)
    if mean > MEAN_LIMIT or p995 > P995_LIMIT:
        FAILURES.mkdir(exist_ok=True)
        Image.fromarray(image).save(FAILURES / f"{name}-actual.png")
        Image.fromarray(golden).save(FAILURES / f"{name}-golden.png")
        Image.fromarray(np.clip(diff * 16, 0, 255).astype(np.uint8)).save(
            FAILURES / f"{name}-diff.png"
        )
    assert mean <= MEAN_LIMIT and p995 <= P995_LIMIT, (
        f"{name}: mean diff {mean:.2f}, 99.5th percentile {p995:.1f} (see {FAILURES})"
    )
