"""rsmgi against the path-traced reference: direct, indirect (one bounce minus direct) and
combined, with the reference's own noise so that noise is not reported as error."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..pipeline import Renderer
from ..progress import progress
from ..scene import Scene
from .export import BOUNCE_NAMES
from .mitsuba_backend import choose_variant, render_reference

COMPONENTS = ("direct", "indirect", "combined")


@dataclass
class Reference:
    """Two independent half-spp renders per path depth (direct, and direct + the bounces
    rsmgi renders); their mean is the reference and their difference measures its noise.
    `one_bounce` holds the latter whatever the number of bounces."""

    direct: tuple[np.ndarray, np.ndarray]
    one_bounce: tuple[np.ndarray, np.ndarray]
    spp: int
    variant: str

    def component(self, name: str) -> tuple[np.ndarray, np.ndarray]:
        if name == "direct":
            return self.direct
        if name == "combined":
            return self.one_bounce
        return tuple(o - d for o, d in zip(self.one_bounce, self.direct, strict=True))


def render_references(
    scene: Scene, width: int, height: int, spp: int, bounces: int = 1
) -> Reference:
    """`bounces`: of the combined image (rsmgi's --bounces), path depth 2 + bounces."""
    half = max(spp // 2, 1)
    variant = choose_variant()
    with progress(4 * half, f"Mitsuba {variant}") as update:
        images = {
            b: tuple(
                render_reference(scene, width, height, half, b, seed=s, progress=update)
                for s in (1, 2)
            )
            for b in ("direct", BOUNCE_NAMES[bounces])
        }
    return Reference(images["direct"], images[BOUNCE_NAMES[bounces]], 2 * half, variant)


def metrics(
    ours: np.ndarray,
    ref_a: np.ndarray,
    ref_b: np.ndarray,
    threshold: float,
    mask: np.ndarray | None = None,
) -> dict:
    """Per-channel mean ratio, relative L1 and relative RMSE over `mask` (default: pixels
    where the reference's channel mean is above `threshold`), with the reference's noise.

    Pass a mask chosen from something other than this reference when its noise is large
    next to its values (the indirect term): selecting pixels by their own noisy values
    keeps the ones whose noise is positive, and biases the reference up."""
    ref = 0.5 * (ref_a + ref_b)
    if mask is None:
        mask = ref.mean(-1) > threshold
    if not mask.any() or not (ref[mask].sum(0) > 0).all():  # e.g. no indirect light at all
        return {"pixels": 0}
    o, r = ours[mask].astype(np.float64), ref[mask].astype(np.float64)
    # Noise of the mean of two independent renders: σ ≈ |a − b| / 2 per pixel.
    sigma = 0.5 * np.abs(ref_a[mask] - ref_b[mask]).astype(np.float64)
    ratio = o.sum(0) / r.sum(0)
    ratio_noise = np.sqrt((sigma**2).sum(0)) / r.sum(0)
    rel_l1 = np.abs(o - r).sum() / r.sum()
    rel_l1_noise = sigma.sum() / r.sum()
    rmse = np.sqrt(((o - r) ** 2).mean()) / r.mean()
    rmse_noise = np.sqrt((sigma**2).mean()) / r.mean()
    return {
        "pixels": int(mask.sum()),
        "mean_ratio": ratio.tolist(),
        "mean_ratio_noise": ratio_noise.tolist(),
        "rel_l1": float(rel_l1),
        "rel_l1_noise": float(rel_l1_noise),
        "rel_rmse": float(rmse),
        "rel_rmse_noise": float(rmse_noise),
        "ratio_within_noise": bool((np.abs(ratio - 1) <= 2 * ratio_noise).all()),
    }


def compare(
    renderer: Renderer, scene: Scene, reference: Reference, threshold_fraction: float = 0.01
) -> dict:
    """Render `scene` with rsmgi and measure each component against the reference."""
    renderer.render_frame(scene)
    ours = {
        "direct": renderer.read("direct"),
        "indirect": renderer.read("indirect"),
        "combined": renderer.read("combined"),
    }
    combined_ref = 0.5 * sum(reference.one_bounce)
    # One threshold and one set of pixels for every component, chosen on the combined
    # reference (whose noise is small next to its values): a small fraction of its mean.
    threshold = threshold_fraction * float(combined_ref.mean())
    mask = combined_ref.mean(-1) > threshold
    result = {
        "threshold": threshold,
        "mask": mask,
        "variant": reference.variant,
        "components": {},
        "images": {},
    }
    for name in COMPONENTS:
        a, b = reference.component(name)
        result["components"][name] = metrics(ours[name], a, b, threshold, mask)
        result["images"][name] = (ours[name], 0.5 * (a + b))
    return result
