"""rsmgi against the path-traced reference: direct, indirect (one bounce minus direct) and
combined, with the reference's own noise so that noise is not reported as error."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..pipeline import Renderer
from ..scene import Scene
from .mitsuba_backend import choose_variant, render_reference

COMPONENTS = ("direct", "indirect", "combined")


@dataclass
class Reference:
    """Two independent half-spp renders per path depth; their mean is the reference and
    their difference measures its noise."""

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


def render_references(scene: Scene, width: int, height: int, spp: int) -> Reference:
    half = max(spp // 2, 1)
    images = {
        b: tuple(render_reference(scene, width, height, half, b, seed=s) for s in (1, 2))
        for b in ("direct", "one")
    }
    return Reference(images["direct"], images["one"], 2 * half, choose_variant())


def metrics(ours: np.ndarray, ref_a: np.ndarray, ref_b: np.ndarray, threshold: float) -> dict:
    """Per-channel mean ratio, relative L1 and relative RMSE over pixels where the
    reference's luminance-ish mean is above `threshold`, with the reference's noise."""
    ref = 0.5 * (ref_a + ref_b)
    mask = ref.mean(-1) > threshold
    if not mask.any():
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
    # One threshold for every component: a small fraction of the combined mean radiance.
    threshold = threshold_fraction * float(combined_ref.mean())
    result = {"threshold": threshold, "components": {}, "images": {}}
    for name in COMPONENTS:
        a, b = reference.component(name)
        result["components"][name] = metrics(ours[name], a, b, threshold)
        result["images"][name] = (ours[name], 0.5 * (a + b))
    return result
