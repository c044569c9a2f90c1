"""Per-mesh GPU data that is drawn once per set of meshes and moved with the meshes'
transforms every frame: the base of the point pool (points.py) and of the exact triangles
(occluders.py), which both skip the drawing while the meshes' geometry is the same and
the moving while no mesh has moved.

Every mesh's object-space data lies in one buffer (`object`, tagged with the mesh's
index), and one dispatch moves all of it with the transforms of `poses` (one record per
mesh, written once a frame in which a mesh moved): a dispatch, its uniforms and a normal
matrix per mesh made 400 moving boxes cost 128 ms a frame on the CPU (docs/benchmarks.md,
twenty-fourth session).
"""

from __future__ import annotations

import moderngl
import numpy as np

from ..gpu import set_uniforms
from ..gpu.resources import release_all
from ..scene import Scene
from .defines import ISM_OBJECT_POINTS_BINDING, ISM_POSES_BINDING, POINT_GROUP
from .mesh_table import gl_matrices

# ism_points.glsl's and ism_triangles.glsl's Pose (std430): the model matrix and the
# normal matrix (a mat3 in the upper left), both column-major.
POSE = np.dtype([("model", "<f4", 16), ("normal", "<f4", 16)])


def geometry_key(scene: Scene) -> tuple:
    """What the buffers depend on: each mesh and the arrays it holds (a mesh's geometry
    changes by new arrays, scene/mesh.py)."""
    return tuple((m.uid, id(m.positions), id(m.indices)) for m in scene.meshes)


def poses(scene: Scene) -> bytes:
    """Every mesh's POSE record, in the scene's order."""
    models = np.stack([m.transform for m in scene.meshes]).astype(np.float64)
    data = np.zeros(len(models), POSE)
    data["model"], data["normal"] = gl_matrices(models)
    return data.tobytes()


class MeshBuffers:
    """`meshes`: an entry per mesh that has data, its index in the scene first, then its
    count and its first item in `object`; `total` items in all."""

    def __init__(self, ctx: moderngl.Context, prog: moderngl.ComputeShader) -> None:
        self.ctx, self.prog = ctx, prog  # prog: the move (one thread per item)
        self.meshes: list[tuple[int, int, int]] = []
        self.object: moderngl.Buffer | None = None
        self.total = 0
        self.pose_buffer = ctx.buffer(reserve=POSE.itemsize)
        self._key: tuple | None = None
        self._poses: tuple | None = None  # the transforms the buffers were last moved with

    def sample(self, scene: Scene, *args) -> bool:
        """Draw the buffers for this set of meshes (`_draw(scene, *args)`, which returns
        each mesh's object-space data, empty where it has none), if they are not its
        already; True if drawn. The key is kept only once they are drawn, so a draw that
        fails is tried again."""
        key = geometry_key(scene)
        if key == self._key:
            return False
        release_all(self.object)
        self.meshes, self.object, self.total = [], None, 0
        self._key = self._poses = None
        parts = []
        for index, data in enumerate(self._draw(scene, *args)):
            if len(data) == 0:
                continue
            self.meshes.append((index, len(data), self.total))
            parts.append(data)
            self.total += len(data)
        if parts:
            self.object = self.ctx.buffer(np.concatenate(parts).tobytes())
        self._key = key
        return True

    def current(self, scene: Scene) -> bool:
        """Whether the buffers are drawn for this set of meshes."""
        return self._key is not None and self._key == geometry_key(scene)

    def _draw(self, scene: Scene, *args) -> list[np.ndarray]:
        raise NotImplementedError

    def _new_poses(self, scene: Scene) -> bool:
        """True if a mesh has moved since the last move (whose transforms it keeps)."""
        poses = tuple(scene.meshes[entry[0]].transform.tobytes() for entry in self.meshes)
        if poses == self._poses:
            return False
        self._poses = poses
        return True

    def _move(self, scene: Scene, world: moderngl.Buffer, world_binding: int) -> None:
        """Every item to world space with this frame's transforms, in one dispatch
        (nothing to do where no mesh changed since the last move)."""
        if not self.total or not self._new_poses(scene):
            return
        data = poses(scene)
        if self.pose_buffer.size < len(data):
            self.pose_buffer.orphan(len(data))
        self.pose_buffer.write(data)
        world.bind_to_storage_buffer(world_binding)
        self.object.bind_to_storage_buffer(ISM_OBJECT_POINTS_BINDING)
        self.pose_buffer.bind_to_storage_buffer(ISM_POSES_BINDING)
        set_uniforms(self.prog, {"u_count": self.total})
        self.prog.run((self.total + POINT_GROUP - 1) // POINT_GROUP)
        self.ctx.memory_barrier(moderngl.SHADER_STORAGE_BARRIER_BIT)

    def release(self) -> None:
        release_all(self.object, self.pose_buffer, self.prog)
        self.meshes, self.object = [], None
