"""Points spread uniformly by area over the scene's surfaces, on the GPU: drawn once per
set of meshes (in object space, with a fixed seed), moved with their meshes every frame
(ism_points.glsl). The imperfect shadow maps splat them; further bounces gather light at
them (passes/ism.py, passes/bounce.py).

`world` holds two vec4s per point: world position (w = the mesh's index) and normal. All
meshes' points move in one dispatch (mesh_buffers.py). By
default mesh by mesh; with a `stride` s (coprime with the count n), point k of that order
is stored at k·s⁻¹ mod n, so the arithmetic progression k0 + j·s that an imperfect
shadow map splats is the contiguous run k0·s⁻¹ + j of the buffer: its reads coalesce.
"""

from __future__ import annotations

import moderngl
import numpy as np

from ..gpu import compute
from ..gpu.resources import release_all
from ..scene import Scene
from ..scene.sampling import sample_surface, split_by_area
from .defines import DEFINES, ISM_WORLD_POINTS_BINDING
from .mesh_buffers import MeshBuffers


class SurfacePoints(MeshBuffers):
    def __init__(self, ctx: moderngl.Context, count: int, seed: int, stride: int = 1) -> None:
        super().__init__(ctx, compute(ctx, "ism_points.glsl", DEFINES))
        self.count, self.seed = count, seed
        self.inverse = pow(stride, -1, count)  # ValueError unless coprime
        self.world = ctx.buffer(reserve=count * 32)

    def sample(self, scene: Scene, others=None) -> bool:
        """Draw the points for this set of meshes, if they are new; True if drawn. `others`
        (passes/occluders.py LargeTriangles): points only on the triangles it does not
        draw exactly, split by their areas."""
        return super().sample(scene, others)

    def _draw(self, scene: Scene, others=None) -> list[np.ndarray]:
        """Each mesh's points: (position, its place in `world`), (normal, the mesh's index)."""
        rng = np.random.default_rng(self.seed)
        skip = others.chosen if others is not None else [None] * len(scene.meshes)
        areas = others.remaining if others is not None else None
        first = 0  # the mesh's first point in mesh order
        out: list[np.ndarray] = []
        for index, (mesh, n, s) in enumerate(
            zip(scene.meshes, split_by_area(scene.meshes, self.count, areas), skip, strict=True)
        ):
            data = np.zeros((n, 2, 4), np.float32)
            out.append(data)
            if n == 0:
                continue
            data[:, 0, :3], data[:, 1, :3] = sample_surface(mesh, n, rng, s)
            data[:, 1, 3] = index
            # where each point goes in `world` (exact: n < 2^31, and Python ints)
            dest = (np.arange(first, first + n, dtype=np.int64) * self.inverse) % self.count
            data[:, 0, 3] = dest.astype(np.uint32).view(np.float32)  # the shader's uint
            first += n
        return out

    def counts(self, meshes: int) -> np.ndarray:
        """How many points each of the scene's meshes has."""
        counts = np.zeros(meshes)
        for index, n, _ in self.meshes:
            counts[index] = n
        return counts

    def move(self, scene: Scene) -> None:
        """The points to world space with this frame's transforms (nothing to do where
        none changed since the last frame: `world` is this pool's alone)."""
        self._move(scene, self.world, ISM_WORLD_POINTS_BINDING)

    def release(self) -> None:
        super().release()
        release_all(self.world)
