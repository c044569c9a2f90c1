"""The frame's meshes as storage buffers (shaders/mesh_table.glsl), for passes that look
triangles up by number: the visibility buffer's rebuild and the compute rasterizer.
Records are written every frame (transforms and materials may change); the vertices and
indices are SceneGeometry.packed()'s, copied on the GPU once per set of meshes.
"""

from __future__ import annotations

from functools import partial

import moderngl
import numpy as np

from ..scene import Scene
from .defines import REBUILD_INDICES_BINDING, REBUILD_MESHES_BINDING, REBUILD_VERTICES_BINDING
from .geometry import SceneGeometry

RECORD = np.dtype(
    [
        ("bases", "<u4", 4),
        ("albedo", "<f4", 4),
        ("lobe", "<f4", 4),
        ("model", "<f4", 16),
        ("normal", "<f4", 16),
    ]
)  # mesh_table.glsl's MeshRecord (std430)
TWO_SIDED, MIRRORED = 1, 2  # MeshRecord.bases.w's flags
BINDINGS = (REBUILD_MESHES_BINDING, REBUILD_VERTICES_BINDING, REBUILD_INDICES_BINDING)


def gl_matrices(models: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Model matrices (n, 4, 4) as GLSL reads them (column-major, (n, 16)), and their
    normal matrices (the inverse transpose, a mat3 in the upper left of a mat4)."""
    normals = np.tile(np.eye(4), (len(models), 1, 1))
    normals[:, :3, :3] = np.linalg.inv(models[:, :3, :3]).transpose(0, 2, 1)
    return (models.transpose(0, 2, 1).reshape(-1, 16),
            normals.transpose(0, 2, 1).reshape(-1, 16))  # fmt: skip


class MeshTable:
    def __init__(self, ctx: moderngl.Context) -> None:
        self.records = ctx.buffer(reserve=RECORD.itemsize)
        self.triangles = 0  # in the frame last bound
        self.buffers: tuple = ()  # records, vertices, indices as last bound

    def bind(
        self,
        scene: Scene,
        geometry: SceneGeometry,
        layers: list[tuple[int, int]] | None,
        frame,
    ) -> None:
        """Write this frame's records (`layers`: each mesh's base colour and metallic-
        roughness layers of the texture array) and bind them with the packed vertices and
        indices. The records are made once for all of `frame`'s tables (the RSM's and the
        camera's rasterizers read the same)."""
        key = ("mesh records", id(scene), None if layers is None else tuple(map(tuple, layers)))
        make = partial(self.records_of, scene, geometry, layers)
        data, vertices, indices, self.triangles = geometry.for_frame(frame, key, make)
        if self.records.size < len(data):
            self.records.orphan(len(data))
        self.records.write(data)
        self.buffers = (self.records, vertices, indices)
        self.rebind()

    @staticmethod
    def records_of(scene: Scene, geometry: SceneGeometry, layers=None) -> tuple:
        """The meshes' records (RECORD bytes), the packed vertices and indices, and the
        number of triangles."""
        vertices, indices, vertex_bases, index_bases = geometry.packed(scene)
        counts = [len(m.indices) for m in scene.meshes]
        tri_bases = np.cumsum([0, *counts])
        n = len(scene.meshes)
        data = np.zeros(n, RECORD)
        models = np.stack([m.transform for m in scene.meshes]).astype(np.float64)
        dets = np.linalg.det(models[:, :3, :3])
        two_sided = np.array([bool(m.material.two_sided) for m in scene.meshes])
        data["bases"] = np.stack(
            [tri_bases[:-1], vertex_bases, index_bases,
             two_sided * TWO_SIDED + (dets < 0) * MIRRORED], -1,
        )  # fmt: skip
        data["albedo"][:, :3] = [m.material.shading_albedo() for m in scene.meshes]
        layers = np.asarray(layers if layers is not None else [(0, 0)] * n).reshape(n, 2)
        data["albedo"][:, 3] = layers[:, 0]
        data["lobe"][:, :2] = [m.material.shading_lobe() for m in scene.meshes]
        data["lobe"][:, 2] = layers[:, 1]
        data["model"], data["normal"] = gl_matrices(models)
        return data.tobytes(), vertices, indices, int(tri_bases[-1])

    def rebind(self) -> None:
        """Bind the last frame's records, vertices and indices again (another table may
        have been bound since: Stage.steps); nothing before the first `bind`."""
        for buf, binding in zip(self.buffers, BINDINGS, strict=False):
            buf.bind_to_storage_buffer(binding)

    @staticmethod
    def triangle_bases(scene: Scene) -> np.ndarray:
        """Each mesh's first triangle in the frame's numbering."""
        return np.cumsum([0] + [len(m.indices) for m in scene.meshes])[:-1]
