"""Which Mitsuba 3 BSDF stands for glTF's metallic-roughness BRDF (docs/validation.md):
directional albedo and the value at the mirror direction, Mitsuba's over the glTF
specification's (reference/brdf.py), for principled and for roughconductor/roughplastic.

    python3 bench/bsdf_mapping.py
"""

from __future__ import annotations

import mitsuba as mi
import numpy as np

from rsmgi.reference.brdf import (
    directional_albedo_gltf,
    directional_albedo_mitsuba,
    gltf_brdf,
    mitsuba_bsdf,
)

BASE = (0.8, 0.5, 0.2)


def peak(bsdf: dict, theta: float) -> np.ndarray:
    mi.set_variant("scalar_rgb")
    b = mi.load_dict(bsdf)
    wi = np.array([np.sin(theta), 0.0, np.cos(theta)])
    wo = np.array([-wi[0], 0.0, wi[2]])
    si = mi.SurfaceInteraction3f()
    si.n = mi.Normal3f(0, 0, 1)
    si.sh_frame = mi.Frame3f(si.n)
    si.wi = mi.Vector3f(*wi)
    return np.array(b.eval(mi.BSDFContext(), si, mi.Vector3f(*wo))) / wo[2]


def main() -> None:
    print("| metallic | roughness | incidence | albedo: principled | albedo: split | "
          "mirror value: principled | mirror value: split |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    for metallic in (0.0, 1.0):
        for rough in (0.1, 0.3, 0.6, 1.0):
            for deg in (0.0, 30.0, 60.0):
                t = np.radians(deg)
                g = directional_albedo_gltf(BASE, metallic, rough, t)
                wi = np.array([np.sin(t), 0.0, np.cos(t)])
                gp = gltf_brdf(BASE, metallic, rough, wi, np.array([-wi[0], 0.0, wi[2]]))
                cells = []
                for fn, ref in ((directional_albedo_mitsuba, g), (peak, gp)):
                    for kind in ("principled", "split"):
                        v = fn(mitsuba_bsdf(BASE, metallic, rough, kind), t) / ref
                        cells.append(" ".join(f"{x:.3f}" for x in v))
                print(f"| {metallic:g} | {rough:g} | {deg:g}° | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
