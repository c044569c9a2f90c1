"""Validation against Mitsuba 3 behind docs/validation.md.

    python3 bench/validate.py OUT_DIR [--size 256] [--spp 512]

For each built-in scene: one reference (two independent halves of --spp per path depth),
then rsmgi with grid VPLs at 256/1024/4096 and, for the biases, a sweep of the distance
clamp and of the splat threshold. Writes OUT_DIR/validation.json, OUT_DIR/validation.md
(the tables) and one figure per scene (1024 VPLs).
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

from rsmgi import Renderer, RenderSettings
from rsmgi.gpu import create_context
from rsmgi.reference.compare import compare, render_references
from rsmgi.reference.figure import write_figure
from rsmgi.scene import load


def row(scene: str, label: str, result: dict) -> str:
    cells = []
    for name in ("direct", "indirect", "combined"):
        m = result["components"][name]
        ratio = " ".join(f"{v:.3f}" for v in m["mean_ratio"])
        cells.append(f"{ratio} (±{max(m['mean_ratio_noise']):.3f})")
        cells.append(f"{m['rel_l1']:.3f} / {m['rel_l1_noise']:.3f}")
    return f"| {scene} | {label} | " + " | ".join(cells) + " |"


def main() -> None:
    out = Path(sys.argv[1])
    args = sys.argv[2:]
    size = int(args[args.index("--size") + 1]) if "--size" in args else 256
    spp = int(args[args.index("--spp") + 1]) if "--spp" in args else 512
    out.mkdir(parents=True, exist_ok=True)
    ctx = create_context()
    header = (
        "| scene | rsmgi | direct ratio R G B (±noise) | direct rel L1 / noise | "
        "indirect ratio | indirect rel L1 / noise | combined ratio | combined L1 / noise |"
        "\n|---|---|---|---|---|---|---|---|"
    )
    tables = {"vpls": [header], "clamp": [header], "threshold": [header], "rsm": [header]}
    records = []
    for name in ("spheres", "cornell", "wall"):
        t0 = time.perf_counter()
        reference = render_references(load(name), size, size, spp)
        print(
            f"{name}: reference {reference.spp} spp ({reference.variant}) in "
            f"{time.perf_counter() - t0:.0f} s",
            flush=True,
        )
        radius = load(name).bounding_sphere()[1]
        runs = [("vpls", f"grid {n}", {"vpls": n}) for n in (256, 1024, 4096)]
        runs += [
            ("clamp", f"clamp {f:g}·R = {f * radius:.3f} m", {"clamp_distance": f * radius})
            for f in (0.005, 0.02, 0.05)
        ]
        runs += [
            ("threshold", f"splat, T = {t:g}", {"splat_threshold": t, "indirect": "splat"})
            for t in (0.03, 0.3, 3.0)
        ]
        runs += [("rsm", f"RSM {s}²", {"rsm_size": s}) for s in (128, 512, 2048)]
        for table, label, kwargs in runs:
            settings = RenderSettings.from_kwargs(width=size, height=size, **kwargs)
            scene = load(name)
            result = compare(Renderer(ctx, settings, scene=scene), scene, reference)
            tables[table].append(row(name, label, result))
            records.append(
                {
                    "scene": name,
                    "label": label,
                    "settings": settings.as_dict(),
                    "spp": reference.spp,
                    "variant": reference.variant,
                    "components": result["components"],
                }
            )
            if table == "vpls" and kwargs["vpls"] == 1024:
                write_figure(
                    result,
                    out / f"validation-{name}.png",
                    f"{name} {size}×{size}, 1024 grid VPLs, reference "
                    f"{reference.spp} spp ({reference.variant})",
                )
            print("  " + tables[table][-1], flush=True)
    (out / "validation.json").write_text(json.dumps(records, indent=2))
    (out / "validation.md").write_text(
        "\n\n".join(f"### {k}\n\n" + "\n".join(v) for k, v in tables.items()) + "\n"
    )


if __name__ == "__main__":
    main()
