"""The scene's largest triangles, which the imperfect shadow maps draw exactly (ray cast
at each texel's centre, ism_build.glsl) instead of as points: chosen once per set of
meshes by world-space area, kept in object space, moved with their meshes every frame
(ism_triangles.glsl). The point pool is then drawn from the other triangles only.

Why: a point stands for a disc of about its spacing, so a map of points has holes to
fill and silhouettes that are a disc too wide, and its lookup needs biases of the
spacing's size, through which thin occluders next to what they shade let light pass
(docs/validation.md, "Imperfect shadow maps"). Walls, floors and boards are a few large
triangles, which cost a VPL less to draw exactly than their points do to splat.

`world` holds ISM_TRIANGLE_VEC4S vec4s per triangle (its world vertices, the first's w
the index of its quad partner or −1, and its plane), in the order of `chosen`, mesh by
mesh; all meshes' move in one dispatch (mesh_buffers.py).
"""

from __future__ import annotations

from itertools import pairwise

import moderngl
import numpy as np

from ..gpu import compute
from ..gpu.resources import release_all
from ..scene import Scene
from ..scene.sampling import triangle_areas
from .defines import DEFINES, ISM_TRIANGLE_VEC4S, ISM_WORLD_TRIANGLES_BINDING
from .mesh_buffers import MeshBuffers


def quad_partners(corners: np.ndarray) -> np.ndarray:
    """For each triangle (corners: T × 3 × 3), the index of the one that shares its
    longest edge with it in the same plane, facing the same way (the other half of its
    quad), or −1. The ISM lookups cast the two together (ism_lookup.glsl): the texel that
    names one half is often beside a receiver's ray through the other."""
    n = len(corners)
    partner = np.full(n, -1, np.int64)
    if n < 2:
        return partner
    _, vertex = np.unique(corners.reshape(-1, 3), axis=0, return_inverse=True)
    vertex = vertex.reshape(n, 3)
    ends = np.stack([vertex, np.roll(vertex, -1, axis=1)], -1).reshape(-1, 2)
    ends.sort(axis=1)
    lengths = np.linalg.norm(corners - np.roll(corners, -1, axis=1), axis=-1).reshape(-1)
    order = np.lexsort((ends[:, 1], ends[:, 0]))
    shared = (ends[order][1:] == ends[order][:-1]).all(1)  # an edge and the next alike
    tri = order // 3
    i, j = tri[:-1][shared], tri[1:][shared]
    length = lengths[order][:-1][shared]
    normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    norm = np.linalg.norm(normal, axis=1, keepdims=True)
    unit = np.divide(normal, norm, out=np.zeros_like(normal), where=norm > 0)
    # the lookups cast a partner in its quad's first plane: a fold of 4.5e-5 rad at most
    keep = ((unit[i] * unit[j]).sum(1) > 1 - 1e-9) & (i != j)
    src = np.concatenate([i[keep], j[keep]])
    dst = np.concatenate([j[keep], i[keep]])
    length = np.concatenate([length[keep], length[keep]])
    by = np.lexsort((-length, src))  # each triangle's longest shared edge first
    first = np.unique(src[by], return_index=True)[1]
    partner[src[by][first]] = dst[by][first]
    return partner


def largest_triangles(areas: list[np.ndarray], budget: int) -> list[np.ndarray]:
    """For each mesh (its triangles' world areas), the indices of its triangles among the
    scene's `budget` largest (ties by order: the same choice every time)."""
    flat = np.concatenate(areas) if areas else np.zeros(0)
    keep = np.zeros(len(flat), bool)
    if budget > 0 and len(flat):
        keep[np.argsort(-flat, kind="stable")[:budget]] = True
    bounds = np.cumsum([0, *(len(a) for a in areas)])
    return [np.flatnonzero(keep[a:b]) for a, b in pairwise(bounds)]


class LargeTriangles(MeshBuffers):
    def __init__(self, ctx: moderngl.Context, budget: int) -> None:
        super().__init__(ctx, compute(ctx, "ism_triangles.glsl", DEFINES))
        self.budget = budget
        self.chosen: list[np.ndarray] = []  # per mesh: its exact triangles' indices
        self.remaining: list[float] = []  # per mesh: the world area of its other triangles
        self.world = ctx.buffer(reserve=max(budget, 1) * ISM_TRIANGLE_VEC4S * 16)

    @property
    def count(self) -> int:
        """The exact triangles, of every mesh."""
        return self.total

    def sample(self, scene: Scene) -> bool:
        """Choose the triangles for this set of meshes, if they are new; True if chosen."""
        return super().sample(scene)

    def _draw(self, scene: Scene) -> list[np.ndarray]:
        """Each mesh's exact triangles: three object-space vertices, the first's w the
        mesh's index, the second's its quad partner's index among all (quad_partners)."""
        areas = [triangle_areas(m) for m in scene.meshes]
        self.chosen = largest_triangles(areas, self.budget)
        self.remaining = [
            float(a.sum() - a[c].sum()) for a, c in zip(areas, self.chosen, strict=True)
        ]
        out: list[np.ndarray] = []
        first = 0  # the mesh's first exact triangle among all
        for index, (mesh, tris) in enumerate(zip(scene.meshes, self.chosen, strict=True)):
            data = np.zeros((len(tris), 3, 4), np.float32)
            data[:, :, :3] = mesh.positions[mesh.indices[tris]]
            partner = quad_partners(data[:, :, :3].astype(np.float64))
            data[:, 0, 3], data[:, 1, 3] = index, np.where(partner >= 0, partner + first, -1)
            out.append(data)
            first += len(tris)
        return out

    def move(self, scene: Scene) -> None:
        """The triangles to world space with this frame's transforms (nothing to do where
        none changed since the last frame)."""
        self._move(scene, self.world, ISM_WORLD_TRIANGLES_BINDING)

    def release(self) -> None:
        super().release()
        release_all(self.world)
