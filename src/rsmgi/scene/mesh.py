"""Triangle meshes as plain numpy arrays, plus the primitives the built-in scenes use."""

from __future__ import annotations

import itertools
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError
from .limits import MAX_COORDINATE, MIN_TRANSFORM_CONDITION
from .material import Material

_serial = itertools.count(1)


@dataclass
class Mesh:
    """An indexed triangle mesh in object space with one material and a world transform.

    `transform` maps object space to world space and may change between frames; the
    geometry itself is uploaded once per Mesh object (`uid`) and released when the Mesh is
    garbage-collected. Assign new arrays, don't edit them in place, to change the geometry.
    """

    positions: np.ndarray  # (V, 3) float32
    normals: np.ndarray  # (V, 3) float32, unit length
    indices: np.ndarray  # (T, 3) uint32, counter-clockwise seen from the normal's side
    material: Material
    uvs: np.ndarray | None = None  # (V, 2) float32
    transform: np.ndarray = field(default_factory=lambda: np.eye(4, dtype=np.float32))
    name: str = "mesh"
    # Unique per Mesh object for the process's lifetime (id() is reused after deletion):
    # GPU caches are keyed by it.
    uid: int = field(default_factory=lambda: next(_serial), init=False, repr=False, compare=False)
    # The arrays last checked, and their object-space box's corners: a frame that only moves the
    # mesh re-checks its transform, not its 200k vertices.
    _checked: tuple | None = field(default=None, init=False, repr=False, compare=False)
    # World-space bounds and area of the last (positions, transform) asked for: every
    # frame asks (the scene's bounding sphere, further bounces), and most move nothing.
    _world: tuple | None = field(default=None, init=False, repr=False, compare=False)
    _transform_checked: tuple | None = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self.positions = np.ascontiguousarray(self.positions, dtype=np.float32)
        self.normals = np.ascontiguousarray(self.normals, dtype=np.float32)
        self.indices = _triangles(self.name, self.indices)
        if self.uvs is None:
            self.uvs = np.zeros((len(self.positions), 2), np.float32)
        self.uvs = np.ascontiguousarray(self.uvs, dtype=np.float32)
        self.transform = np.asarray(self.transform, dtype=np.float32)

    def validate(self, transform: bool = True) -> None:
        """Check the arrays, the material and (unless a caller checks a batch of meshes'
        at once: check_transforms) the transform."""
        where = f"mesh '{self.name}'"
        arrays = tuple(id(a) for a in (self.positions, self.normals, self.uvs, self.indices))
        if self._checked is None or self._checked[0] != arrays:
            self._validate_arrays(where)
            p = self.positions.astype(np.float64)
            self._checked = (arrays, _box_corners(p.min(0), p.max(0)))
        if transform:  # before the material, as the scene's errors have always come
            check_transforms([self])
        self.material.validate(where)

    def _validate_arrays(self, where: str) -> None:
        n = len(self.positions)
        if self.positions.ndim != 2 or self.positions.shape[1] != 3 or n == 0:
            raise InputError(f"{where}: positions must be a non-empty (V, 3) array")
        if self.normals.shape != self.positions.shape:
            raise InputError(f"{where}: normals must have the same shape as positions")
        if self.uvs.shape != (n, 2):
            raise InputError(f"{where}: uvs must be a (V, 2) array")
        for label, arr in (
            ("positions", self.positions),
            ("normals", self.normals),
            ("uvs", self.uvs),
        ):
            if not np.isfinite(arr).all():
                raise InputError(f"{where}: {label} contain NaN or infinite values")
        length = np.linalg.norm(self.normals, axis=1)
        if (bad := np.flatnonzero(length < 1e-6)).size:
            raise InputError(
                f"{where}: {bad.size} normal(s) have zero length (first: vertex {bad[0]}); "
                "give every vertex a unit normal"
            )
        if len(self.indices) == 0 or self.indices.max() >= n:
            raise InputError(f"{where}: indices must be non-empty and below the vertex count {n}")

    def _transform_key(self) -> tuple | None:
        """What the last passed transform check saw (None: not comparable, check it)."""
        m = self.transform
        if not isinstance(m, np.ndarray):
            return None
        return (m.shape, m.dtype.str, m.tobytes(), self._checked[0])

    def _check_transform_shape(self, where: str) -> None:
        m = self.transform
        if m.shape != (4, 4) or not np.isfinite(m).all():
            raise InputError(f"{where}: transform must be a finite 4x4 matrix")
        if not np.array_equal(m[3], [0, 0, 0, 1]):
            raise InputError(f"{where}: transform must be affine (last row 0 0 0 1)")

    def _world_stale(self) -> bool:
        w = self._world
        return w is None or w[0] is not self.positions or w[1] != self.transform.tobytes()

    def _world_summary(self) -> tuple:
        """(positions, transform bytes, min, max, area) in world space, recomputed only
        when the positions array or the transform changes (refresh_world: many at once)."""
        if self._world_stale():
            p = self.world_positions()
            area = _areas(p[self.indices])
            key = (self.positions, self.transform.tobytes())
            self._world = (*key, p.min(0), p.max(0), float(area.sum()))
        return self._world

    def world_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """(min, max) of the world positions."""
        return self._world_summary()[2:4]

    def world_area(self) -> float:
        """The surface's world-space area (m²)."""
        return self._world_summary()[4]

    def world_positions(self) -> np.ndarray:
        m = self.transform
        return _affine(self.positions, m[:3, :3], m[:3, 3])


def _affine(p: np.ndarray, rot: np.ndarray, shift: np.ndarray) -> np.ndarray:
    """rot · p + shift for rows p, by columns: the same roundings whether rot and shift are
    one matrix for all rows or a matrix a row (refresh_world's batch), unlike a matmul."""
    return (
        p[:, 0:1] * rot[..., :, 0] + p[:, 1:2] * rot[..., :, 1] + p[:, 2:3] * rot[..., :, 2] + shift
    )


def _areas(t: np.ndarray) -> np.ndarray:
    """The areas of triangles t (T, 3, 3), the cross product by components: np.cross's own
    overhead was most of a small mesh's cost, and a frame recomputes every mesh that moved."""
    a, b = t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]
    c = a[:, [1, 2, 0]] * b[:, [2, 0, 1]] - a[:, [2, 0, 1]] * b[:, [1, 2, 0]]
    return 0.5 * np.sqrt((c * c).sum(1))


SMALL_MESH = 4096  # vertices up to which refresh_world batches a mesh with others


def refresh_world(meshes: list[Mesh]) -> None:
    """Bring the world summaries (Mesh._world_summary) of `meshes` up to date, those of
    small meshes in one batch: a few numpy calls for all of them instead of a dozen a mesh
    (400 moving boxes: 42 ms a frame). The same arithmetic as _world_summary, element by
    element in float32, and each mesh's area summed alone: bit for bit the same."""
    stale = [m for m in meshes if m._world_stale()]
    # float32 arrays only: one float64 transform would carry the whole batch's arithmetic
    # to float64, and a mesh's summary must not depend on the others'
    small = [m for m in stale if len(m.positions) <= SMALL_MESH
             and m.positions.dtype == np.float32 and m.transform.dtype == np.float32]  # fmt: skip
    if len(small) < 2:
        small = []
    batched = {id(m) for m in small}
    for m in stale:
        if id(m) not in batched:
            m._world_summary()
    if not small:
        return
    vertices = np.array([len(m.positions) for m in small])
    triangles = np.array([len(m.indices) for m in small])
    vbase = np.concatenate([[0], np.cumsum(vertices)])
    tbase = np.concatenate([[0], np.cumsum(triangles)])
    models = np.stack([m.transform for m in small])
    per_vertex = np.repeat(np.arange(len(small)), vertices)
    rot, shift = models[per_vertex, :3, :3], models[per_vertex, :3, 3]
    p = _affine(np.concatenate([m.positions for m in small]), rot, shift)
    area = _areas(
        p[np.concatenate([m.indices + b for m, b in zip(small, vbase[:-1], strict=True)])]
    )
    lo, hi = np.minimum.reduceat(p, vbase[:-1]), np.maximum.reduceat(p, vbase[:-1])
    for k, m in enumerate(small):
        total = float(area[tbase[k] : tbase[k + 1]].sum())
        m._world = (m.positions, m.transform.tobytes(), lo[k], hi[k], total)


def check_transforms(meshes: list[Mesh]) -> None:
    """Check the transforms of `meshes` (validated arrays) and how far they carry them,
    skipping each one that passed last with these arrays; the checks of the others run
    as one batch (an svd per mesh per frame added up to 67 ms for 400 moving boxes)."""
    todo = [m for m in meshes if (key := m._transform_key()) is None or key != m._transform_checked]
    if not todo:
        return
    for m in todo:
        if m.transform.shape != (4, 4):
            m._check_transform_shape(f"mesh '{m.name}'")
    models = np.stack([m.transform for m in todo]).astype(np.float64)
    bad = ~np.isfinite(models).all((1, 2)) | (models[:, 3] != [0, 0, 0, 1]).any(1)
    for k in np.flatnonzero(bad)[:1]:
        todo[k]._check_transform_shape(f"mesh '{todo[k].name}'")
    sv = np.linalg.svd(models[:, :3, :3], compute_uv=False)
    corners = np.stack([m._checked[1] for m in todo])  # (n, 8, 4)
    reach = np.abs(np.einsum("nij,nkj->nki", models, corners))[:, :, :3].max((1, 2))
    for m, s, r in zip(todo, sv, reach, strict=True):
        where = f"mesh '{m.name}'"
        if not s[-1] > MIN_TRANSFORM_CONDITION * s[0]:
            raise InputError(
                f"{where}: transform is singular (it flattens the mesh, so its normals are "
                "undefined); give every axis a non-zero scale"
            )
        if not r <= MAX_COORDINATE:
            raise InputError(
                f"{where}: world-space positions reach {r:.3g} m, beyond "
                f"±{MAX_COORDINATE:g} m that float32 shading can carry; scale the scene down"
            )
    for m in todo:  # only once every check has passed
        m._transform_checked = m._transform_key()


def _box_corners(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """The 8 corners of box [lo, hi], homogeneous."""
    x, y, z = np.meshgrid(*zip(lo, hi, strict=True), indexing="ij")
    return np.stack([x.ravel(), y.ravel(), z.ravel(), np.ones(8)], 1)


def _triangles(name: str, indices) -> np.ndarray:
    """(T, 3) uint32 from any integer array whose size is a multiple of 3."""
    a = np.asarray(indices)
    where = f"mesh '{name}'"
    if a.size % 3:
        raise InputError(f"{where}: {a.size} indices is not a multiple of 3 (triangles)")
    if a.size and (not np.issubdtype(a.dtype, np.integer) or a.min() < 0):
        raise InputError(f"{where}: indices must be whole numbers >= 0")
    return np.ascontiguousarray(a, dtype=np.uint32).reshape(-1, 3)


def translate(offset) -> np.ndarray:
    m = np.eye(4, dtype=np.float32)
    m[:3, 3] = offset
    return m


def rotate_y(degrees: float) -> np.ndarray:
    a = np.radians(degrees)
    c, s = np.cos(a), np.sin(a)
    m = np.eye(4, dtype=np.float32)
    m[0, 0], m[0, 2], m[2, 0], m[2, 2] = c, s, -s, c
    return m


def quad(corner, edge_u, edge_v, material: Material, name: str = "quad") -> Mesh:
    """A parallelogram; its normal is edge_u × edge_v (the lit side)."""
    c, u, v = (np.asarray(x, np.float32) for x in (corner, edge_u, edge_v))
    n = np.cross(u, v)
    n /= np.linalg.norm(n)
    pos = np.array([c, c + u, c + u + v, c + v], np.float32)
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)
    return Mesh(pos, np.tile(n, (4, 1)), np.array([[0, 1, 2], [0, 2, 3]]), material, uv, name=name)


def box(size, material: Material, name: str = "box") -> Mesh:
    """An axis-aligned box centred on the origin with outward normals."""
    hx, hy, hz = (0.5 * float(s) for s in size)
    faces = []
    # (normal axis, sign): build each face from its centre and two in-plane half-edges.
    for axis in range(3):
        for sign in (-1.0, 1.0):
            n = np.zeros(3, np.float32)
            n[axis] = sign
            h = np.array([hx, hy, hz], np.float32)
            a, b = [(axis + 1) % 3, (axis + 2) % 3]
            u = np.zeros(3, np.float32)
            v = np.zeros(3, np.float32)
            u[a] = 2 * h[a]
            v[b] = 2 * h[b]
            if sign < 0:
                u, v = v, u
            corner = n * h[axis] - 0.5 * u - 0.5 * v
            faces.append(quad(corner, u, v, material))
    return merge(faces, material, name)


def merge(meshes: list[Mesh], material: Material, name: str) -> Mesh:
    offset = 0
    idx = []
    for m in meshes:
        idx.append(m.indices + offset)
        offset += len(m.positions)
    return Mesh(
        np.concatenate([m.positions for m in meshes]),
        np.concatenate([m.normals for m in meshes]),
        np.concatenate(idx),
        material,
        np.concatenate([m.uvs for m in meshes]),
        name=name,
    )


def uv_sphere(
    radius: float, material: Material, segments: int = 48, rings: int = 24, name: str = "sphere"
) -> Mesh:
    theta = np.linspace(0, np.pi, rings + 1)
    phi = np.linspace(0, 2 * np.pi, segments + 1)
    t, p = np.meshgrid(theta, phi, indexing="ij")
    n = np.stack([np.sin(t) * np.cos(p), np.cos(t), -np.sin(t) * np.sin(p)], -1).reshape(-1, 3)
    uv = np.stack([p / (2 * np.pi), 1 - t / np.pi], -1).reshape(-1, 2)
    idx = []
    w = segments + 1
    for r in range(rings):
        for s in range(segments):
            a, b = r * w + s, (r + 1) * w + s
            idx += [[a, b, b + 1], [a, b + 1, a + 1]]
    return Mesh(n * radius, n, np.array(idx), material, uv, name=name)
