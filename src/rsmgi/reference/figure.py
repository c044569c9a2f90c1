"""The comparison figure: rsmgi | reference | signed relative error, one row per component."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from ..errors import InputError


def _display(img: np.ndarray, exposure: float) -> np.ndarray:
    """Plain exposure, clip and sRGB: both images through the same simple curve."""
    x = np.clip(img * exposure, 0, 1)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


def write_figure(result: dict, path: Path, title: str, exposure: float = 1.0) -> None:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise InputError("--figure needs matplotlib: pip install 'rsmgi[reference]'") from None
    rows = list(result["components"])
    fig, axes = plt.subplots(len(rows), 3, figsize=(9, 3.1 * len(rows)), squeeze=False)
    threshold = result["threshold"]
    for i, name in enumerate(rows):
        ours, ref = result["images"][name]
        m = result["components"][name]
        # The indirect row is dim: show it brighter so that its structure is visible.
        exp = exposure * (4.0 if name == "indirect" else 1.0)
        rel = (ours.mean(-1) - ref.mean(-1)) / np.maximum(ref.mean(-1), threshold)
        rel[ref.mean(-1) <= threshold] = np.nan
        axes[i, 0].imshow(_display(ours, exp))
        axes[i, 1].imshow(_display(ref, exp))
        im = axes[i, 2].imshow(rel, cmap="RdBu_r", vmin=-0.5, vmax=0.5)
        ratio = " ".join(f"{v:.3f}" for v in m.get("mean_ratio", []))
        gain = " (×4)" if exp != exposure else ""
        axes[i, 0].set_title(f"rsmgi {name}{gain}", fontsize=9)
        axes[i, 1].set_title(f"reference {name}{gain}", fontsize=9)
        axes[i, 2].set_title(
            f"ratio {ratio}\nrel L1 {m.get('rel_l1', 0):.3f} "
            f"(noise {m.get('rel_l1_noise', 0):.3f})",
            fontsize=9,
        )
        fig.colorbar(im, ax=axes[i, 2], fraction=0.046, label="(rsmgi − ref) / ref")
        for ax in axes[i]:
            ax.set_xticks([])
            ax.set_yticks([])
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    tmp = path.with_name(f".{path.name}.tmp.png")
    fig.savefig(tmp, dpi=80)
    plt.close(fig)
    # A 256-colour palette keeps the figure small (noisy references compress badly).
    Image.open(tmp).convert("RGB").quantize(256).save(tmp, optimize=True)
    tmp.replace(path)
