"""`atrium`: a generated Sponza-class interior (no Sponza can be had offline). Two storeys
of arcades around an open courtyard: columns, round arches, a gallery floor, brick outer
walls, textured stone, and cloth banners in saturated colours hanging from the gallery.
About 220k triangles in 8 meshes (one per material), sunlight through the open roof and
a warm point light in the lower arcade. Textures are generated (value noise, bricks)."""

from __future__ import annotations

import itertools

import numpy as np

from .camera import Camera
from .lights import DirectionalLight, PointLight
from .material import Material
from .mesh import Mesh
from .scene import Scene

W, D = 12.0, 18.0  # courtyard inner size (x, z), metres
BAY = 2.0  # column spacing
STOREY = 4.0
ARCADE = 2.5  # depth of the arcades around the courtyard


def _noise(rng, size: int, octaves: int = 5) -> np.ndarray:
    """Fractal value noise in [0, 1], tileable."""
    out = np.zeros((size, size))
    for o in range(octaves):
        cells = 4 << o
        grid = rng.random((cells, cells))
        x = np.arange(size) * cells / size
        i, f = x.astype(int), x - x.astype(int)
        f = f * f * (3 - 2 * f)
        a, b = grid[np.ix_(i, i)], grid[np.ix_(i, (i + 1) % cells)]
        c, d = grid[np.ix_((i + 1) % cells, i)], grid[np.ix_((i + 1) % cells, (i + 1) % cells)]
        fy, fx = f[:, None], f[None, :]
        out += (
            a * (1 - fx) * (1 - fy) + b * fx * (1 - fy) + c * (1 - fx) * fy + d * fx * fy
        ) / 2**o
    return (out - out.min()) / (np.ptp(out) or 1)


def stone_texture(seed: int = 1, size: int = 256) -> np.ndarray:
    n = _noise(np.random.default_rng(seed), size)
    base = np.array([196, 184, 160]) * (0.75 + 0.35 * n[..., None])
    return np.clip(base, 0, 255).astype(np.uint8)


def brick_texture(seed: int = 2, size: int = 256) -> np.ndarray:
    rng = np.random.default_rng(seed)
    y, x = np.mgrid[0:size, 0:size]
    rows = y // 16
    shift = (rows % 2) * 16
    mortar = ((y % 16) < 2) | (((x + shift) % 32) < 2)
    tint = rng.uniform(0.8, 1.15, (size // 16 + 1, size // 32 + 2))[rows, (x + shift) // 32]
    n = _noise(rng, size, 4)
    brick = np.array([150, 70, 50])[None, None] * (tint * (0.85 + 0.3 * n))[..., None]
    img = np.where(mortar[..., None], np.array([170, 165, 155]) * (0.9 + 0.2 * n[..., None]), brick)
    return np.clip(img, 0, 255).astype(np.uint8)


class _Builder:
    """Accumulates triangles for one material."""

    def __init__(self) -> None:
        self.p, self.n, self.uv, self.i, self.count = [], [], [], [], 0

    def add(self, p, n, uv, i) -> None:
        self.p.append(p)
        self.n.append(n)
        self.uv.append(uv)
        self.i.append(i + self.count)
        self.count += len(p)

    def mesh(self, material: Material, name: str) -> Mesh:
        return Mesh(
            np.concatenate(self.p),
            np.concatenate(self.n),
            np.concatenate(self.i),
            material,
            np.concatenate(self.uv),
            name=name,
        )


def _grid(nu: int, nv: int) -> np.ndarray:
    a = np.arange(nu)[:, None] * (nv + 1) + np.arange(nv)[None, :]
    a = a.ravel()
    return np.stack([a, a + nv + 1, a + 1, a + 1, a + nv + 1, a + nv + 2], 1).reshape(-1, 3)


def column(
    b: _Builder, x: float, z: float, y0: float, h: float, r: float, seg=48, rings=24
) -> None:
    t = np.linspace(0, 2 * np.pi, seg + 1)
    v = np.linspace(0, 1, rings + 1)
    T, V = np.meshgrid(t, v, indexing="ij")
    # Entasis: a slight swelling a third of the way up.
    rr = r * (1 + 0.06 * np.sin(np.pi * np.minimum(V * 1.5, 1)))
    p = np.stack([x + rr * np.cos(T), y0 + h * V, z + rr * np.sin(T)], -1).reshape(-1, 3)
    n = np.stack([np.cos(T), np.zeros_like(T), np.sin(T)], -1).reshape(-1, 3)
    uv = np.stack([T / (2 * np.pi) * 2, V * h / 2], -1).reshape(-1, 2)
    b.add(p, n, uv, _grid(seg, rings)[:, ::-1])


def arch(b: _Builder, a: np.ndarray, c: np.ndarray, y: float, depth: np.ndarray, seg=32) -> None:
    """A round arch (the soffit, a half cylinder facing down) from point a to point c."""
    mid, half = 0.5 * (a + c), 0.5 * np.linalg.norm(c - a)
    u = (c - a) / (2 * half)
    t = np.linspace(0, np.pi, seg + 1)
    s = np.array([0.0, 1.0])
    T, S = np.meshgrid(t, s, indexing="ij")
    centre = mid[None, None] + (S[..., None] - 0.5) * depth[None, None]
    ring = -np.cos(T)[..., None] * u[None, None] * half + np.sin(T)[..., None] * np.array(
        [0, half, 0]
    )
    p = (centre + ring + np.array([0, y, 0])).reshape(-1, 3)
    n = -(ring / half).reshape(-1, 3)  # facing down/in, toward the arch's axis
    uv = np.stack([T / np.pi * 2, S], -1).reshape(-1, 2)
    idx = _grid(seg, 1)
    # Wind so that the normal (toward the axis) is the front.
    tri = p[idx]
    front = (np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]) * n[idx[:, 0]]).sum(1) > 0
    idx[~front] = idx[~front][:, ::-1]
    b.add(p, n, uv, idx)


def slab(b: _Builder, lo, hi, normal, uv_scale=0.5, subdiv=1) -> None:
    """An axis-aligned rectangle between corners lo and hi (one axis constant)."""
    lo, hi, normal = (np.asarray(v, np.float64) for v in (lo, hi, normal))
    axis = int(np.argmax(np.abs(normal)))
    ua, va = [k for k in range(3) if k != axis]
    s = np.linspace(0, 1, subdiv + 1)
    U, V = np.meshgrid(s, s, indexing="ij")
    p = np.zeros(U.shape + (3,))
    p[..., axis] = lo[axis]
    p[..., ua] = lo[ua] + U * (hi[ua] - lo[ua])
    p[..., va] = lo[va] + V * (hi[va] - lo[va])
    p = p.reshape(-1, 3)
    uv = np.stack([p[:, ua], p[:, va]], -1) * uv_scale
    idx = _grid(subdiv, subdiv)
    tri = p[idx]
    front = (np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]) @ normal) > 0
    idx[~front] = idx[~front][:, ::-1]
    b.add(p, np.tile(normal, (len(p), 1)), uv, idx)


def banner(
    b: _Builder,
    x: float,
    z: float,
    top: float,
    facing: np.ndarray,
    w=1.1,
    h=2.4,
    nu=40,
    nv=60,
    phase=0.0,
) -> None:
    """A cloth banner hanging from `top`, rippled, facing the courtyard (two-sided)."""
    side = np.cross([0.0, 1.0, 0.0], facing)
    s, t = np.linspace(-0.5, 0.5, nu + 1), np.linspace(0, 1, nv + 1)
    S, T = np.meshgrid(s, t, indexing="ij")
    ripple = 0.06 * np.sin(2 * np.pi * (2 * S + phase)) * T
    p = (
        np.array([x, top, z])[None, None]
        + S[..., None] * w * side
        + (-T * h)[..., None] * np.array([0, 1, 0])
        + ripple[..., None] * facing
    )
    dp_ds = (
        w * side[None, None]
        + (0.06 * 2 * np.pi * 2 * np.cos(2 * np.pi * (2 * S + phase)) * T)[..., None] * facing
    )
    n = np.cross(dp_ds, np.array([0, -1.0, 0]) * h + 0 * dp_ds)
    n = (n / np.linalg.norm(n, axis=-1, keepdims=True)).reshape(-1, 3)
    if (n @ facing).mean() < 0:
        n = -n
    idx = _grid(nu, nv)
    tri = p.reshape(-1, 3)[idx]
    front = (np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]) * n[idx[:, 0]]).sum(1) > 0
    idx[~front] = idx[~front][:, ::-1]
    b.add(p.reshape(-1, 3), n, np.stack([S + 0.5, T], -1).reshape(-1, 2), idx)


def atrium() -> Scene:
    stone = Material((1.0, 1.0, 1.0), name="stone", texture=stone_texture())
    brick = Material((1.0, 1.0, 1.0), name="brick", texture=brick_texture())
    floor = Material((0.9, 0.9, 0.9), name="floor", texture=stone_texture(3))
    colours = {
        "red": (0.8, 0.05, 0.04),
        "blue": (0.05, 0.15, 0.75),
        "green": (0.1, 0.6, 0.12),
        "gold": (0.85, 0.6, 0.08),
    }
    columns, arches, walls, ground = _Builder(), _Builder(), _Builder(), _Builder()
    cloth = {k: _Builder() for k in colours}
    hx, hz = W / 2, D / 2
    ox, oz = hx + ARCADE, hz + ARCADE  # outer walls
    # Columns and arches along the courtyard's edge, on both storeys.
    edges = []
    for sign in (-1, 1):
        edges.append([np.array([x, 0, sign * hz]) for x in np.arange(-hx, hx + 1e-6, BAY)])
        edges.append([np.array([sign * hx, 0, z]) for z in np.arange(-hz, hz + 1e-6, BAY)])
    posts = {tuple(np.round(p, 6)) for e in edges for p in e}
    for storey in range(2):
        y0 = storey * STOREY
        for x, _, z in posts:
            column(columns, x, z, y0, STOREY - 1.0, 0.22)
        for e in edges:
            # Away from the courtyard, across the edge: the axis the edge does not run
            # along. (Read from the first post alone, a corner's, it was diagonal, and every
            # arch was sheared 45° away from its normals.)
            outward = np.sign(e[0]) * (np.abs(e[-1] - e[0]) < 1e-6)
            depth = outward * 0.5
            for a, c in itertools.pairwise(e):
                arch(arches, a, c, y0 + STOREY - 1.0, depth)
    # Gallery floor and ceilings of the arcades, the courtyard floor, the outer walls.
    for y, normal in (
        (0.0, (0, 1, 0)),
        (STOREY, (0, 1, 0)),
        (STOREY - 0.02, (0, -1, 0)),
        (2 * STOREY, (0, -1, 0)),
    ):
        target = ground if y == 0.0 else walls
        for lo, hi in (
            ((-ox, -oz), (ox, -hz)),
            ((-ox, hz), (ox, oz)),
            ((-ox, -hz), (-hx, hz)),
            ((hx, -hz), (ox, hz)),
        ):
            slab(target, (lo[0], y, lo[1]), (hi[0], y, hi[1]), normal, subdiv=4)
    slab(ground, (-hx, 0, -hz), (hx, 0, hz), (0, 1, 0), subdiv=8)
    for lo, hi, normal in (
        ((-ox, 0, -oz), (ox, 2 * STOREY, -oz), (0, 0, 1)),
        ((-ox, 0, oz), (ox, 2 * STOREY, oz), (0, 0, -1)),
        ((-ox, 0, -oz), (-ox, 2 * STOREY, oz), (1, 0, 0)),
        ((ox, 0, -oz), (ox, 2 * STOREY, oz), (-1, 0, 0)),
    ):
        slab(walls, lo, hi, normal, uv_scale=0.25, subdiv=4)
    # Banners hang from the gallery into the lower arcade on the long sides.
    names = list(colours)
    for k, z in enumerate(np.arange(-hz + BAY, hz - 1e-6, BAY)):
        for sign in (-1, 1):
            facing = np.array([-sign, 0.0, 0.0])
            banner(
                cloth[names[(k + (sign > 0)) % 4]],
                sign * (hx - 0.05),
                z,
                STOREY - 0.6,
                facing,
                phase=0.3 * k,
            )
    meshes = [
        columns.mesh(stone, "columns"),
        arches.mesh(stone, "arches"),
        walls.mesh(brick, "walls"),
        ground.mesh(floor, "floor"),
    ] + [
        cloth[k].mesh(Material(colours[k], two_sided=True, name=f"banner_{k}"), f"banners_{k}")
        for k in names
    ]
    return Scene(
        meshes,
        Camera(eye=(-4.5, 1.7, 8.5), target=(2.0, 3.2, -4.0), fov_y=60.0),
        [
            DirectionalLight(
                direction=(0.35, -1.0, 0.25),
                irradiance=(4.0, 3.8, 3.4),
                center=(0, 4, 0),
                extent=15.0,
            ),
            PointLight(position=(-7.2, 3.0, 3.0), intensity=(6.0, 4.5, 2.5)),
        ],
        name="atrium",
        description="a generated two-storey courtyard: arcades, arches, banners (220k triangles)",
    )
