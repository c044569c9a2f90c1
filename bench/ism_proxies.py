"""How few triangles a scene's shadow proxies could have (docs/validation.md, "Where issue
11 stands (2026-12-25, twenty-second session)").

    python3 bench/ism_proxies.py [SCENE] [--cells 0.25,0.5,1]

Each mesh simplified by vertex clustering (Rossignac and Borrel 1993): world-space cells of
the given sizes, in spacings of the imperfect shadow maps' points (passes/ism.py), one
vertex per cell at the mean of its vertices, degenerate and repeated triangles dropped.
Prints each mesh's triangles and area before and after, and the share of the proxies'
area that their 1024 / 2048 / 4096 largest triangles hold: what `--ism-triangles` could
draw exactly if the maps drew proxies.
"""

from __future__ import annotations

import argparse

import numpy as np

from rsmgi.passes.ism import SUBSET_FRACTION
from rsmgi.scene import load
from rsmgi.scene.sampling import triangle_areas
from rsmgi.settings import ISM_PRESETS


def cluster(positions: np.ndarray, indices: np.ndarray, cell: float) -> np.ndarray:
    """The triangles (T, 3, 3) of the mesh clustered into cells of side `cell`."""
    keys, inverse = np.unique(np.floor(positions / cell).astype(np.int64), axis=0,
                              return_inverse=True)  # fmt: skip
    inverse = inverse.ravel()
    rep = np.zeros((len(keys), 3))
    np.add.at(rep, inverse, positions)
    rep /= np.bincount(inverse)[:, None]
    t = inverse[indices]
    t = t[(t[:, 0] != t[:, 1]) & (t[:, 1] != t[:, 2]) & (t[:, 0] != t[:, 2])]
    return rep[np.unique(np.sort(t, axis=1), axis=0)]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scene", nargs="?", default="atrium")
    p.add_argument("--cells", default="0.25,0.5,1", help="cell sides, in point spacings")
    a = p.parse_args()
    scene = load(a.scene)
    points = ISM_PRESETS["fast"]["ism_points"]
    total = sum(m.world_area() for m in scene.meshes)
    spacing = np.sqrt(total / (points / SUBSET_FRACTION))
    for f in (float(c) for c in a.cells.split(",")):
        areas = []
        print(f"cells of {f:g} spacings ({f * spacing:.3f} m):")
        for m in scene.meshes:
            tris = cluster(m.world_positions().astype(np.float64), m.indices, f * spacing)
            area = 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]),
                                        axis=1)  # fmt: skip
            areas.append(area)
            print(f"  {m.name}: {len(m.indices)} -> {len(tris)} triangles, "
                  f"{triangle_areas(m).sum():.0f} -> {area.sum():.0f} m²")  # fmt: skip
        flat = np.sort(np.concatenate(areas))[::-1]
        shares = " / ".join(f"{flat[:k].sum() / flat.sum():.0%}" for k in (1024, 2048, 4096))
        print(f"  {len(flat)} triangles; the largest 1024 / 2048 / 4096 hold {shares} of the area")


if __name__ == "__main__":
    main()
