"""Points spread uniformly by area over a mesh's surface (for imperfect shadow maps).

Pure numpy: the points are drawn once per mesh in object space; the renderer moves them
with the mesh's transform every frame.
"""

from __future__ import annotations

import numpy as np

from .mesh import Mesh


def triangle_areas(mesh: Mesh, world: bool = True) -> np.ndarray:
    p = mesh.world_positions() if world else mesh.positions
    t = p[mesh.indices]
    return 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)


def sample_surface(
    mesh: Mesh, count: int, rng: np.random.Generator, skip: np.ndarray | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """`count` object-space points, uniform by (object-space) area over the triangles not
    in `skip` (indices), and their triangles' unit normals."""
    area = triangle_areas(mesh, world=False)
    if skip is not None and len(skip):
        area = area.copy()
        area[skip] = 0.0
    tri = rng.choice(len(area), size=count, p=area / area.sum())
    u, v = rng.random(count), rng.random(count)
    flip = u + v > 1  # fold the unit square onto the triangle
    u[flip], v[flip] = 1 - u[flip], 1 - v[flip]
    t = mesh.positions[mesh.indices[tri]]
    points = t[:, 0] + u[:, None] * (t[:, 1] - t[:, 0]) + v[:, None] * (t[:, 2] - t[:, 0])
    normals = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    normals /= np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-30)
    return points.astype(np.float32), normals.astype(np.float32)


def split_by_area(meshes: list[Mesh], total: int, areas: list[float] | None = None) -> list[int]:
    """How many of `total` points each mesh gets: proportional to its world-space area
    (or to `areas`)."""
    areas = np.array([m.world_area() for m in meshes] if areas is None else areas, float)
    counts = np.floor(total * areas / areas.sum()).astype(int)
    counts[np.argmax(areas)] += total - counts.sum()
    return counts.tolist()
