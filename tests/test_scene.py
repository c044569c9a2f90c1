"""Scene model: pure numpy, no GL."""

from __future__ import annotations

import numpy as np
import pytest

from rsmgi import InputError
from rsmgi.scene import SCENES, Material, SpotLight, box, load, quad, uv_sphere


def outward_and_ccw(mesh) -> bool:
    """Each triangle's winding normal agrees with the vertex normals."""
    p, n = mesh.positions[mesh.indices], mesh.normals[mesh.indices]
    face = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    ok = (face * n.mean(1)).sum(-1)
    area = np.linalg.norm(face, axis=-1)
    return bool((ok[area > 1e-9] > 0).all())


@pytest.mark.parametrize(
    "make",
    [
        lambda: quad((0, 0, 0), (1, 0, 0), (0, 0, -1), Material()),
        lambda: box((1, 2, 3), Material()),
        lambda: uv_sphere(0.5, Material(), 16, 8),
    ],
)
def test01_primitives_wind_counter_clockwise_towards_their_normals(make):
    assert outward_and_ccw(make())


def test02_box_normals_point_outward():
    b = box((1, 2, 3), Material())
    assert ((b.normals * b.positions).sum(-1) > 0).all()


def test03_spot_profile_is_mitsubas_linear_ramp_in_angle():
    s = SpotLight(beam_width=20, cutoff=40)
    angles = np.radians([0, 19.9, 20, 30, 35, 39.9, 40, 60])
    f = s.falloff(np.cos(angles))
    np.testing.assert_allclose(f, [1, 1, 1, 0.5, 0.25, 0.005, 0, 0], atol=1e-6)


def test04_builtin_scenes_validate_and_are_listed():
    assert set(SCENES) == {
        "spheres",
        "cornell",
        "wall",
        "room",
        "skylight",
        "corridor",
        "shelf",
        "atrium",
        "whiteroom",
        "glossyroom",
    }
    for name in SCENES:
        scene = load(name)
        scene.validate()
        assert scene.description


def test05_unknown_scene_names_the_parameter():
    with pytest.raises(InputError, match="--scene: unknown scene 'nope'"):
        load("nope")


@pytest.mark.parametrize(
    "field,value,match",
    [
        ("intensity", (1.0, float("nan"), 1.0), "intensity"),
        ("intensity", (1.0, -1.0, 1.0), "intensity"),
        ("intensity", 5.0, "intensity"),
        ("cutoff", 95.0, "cutoff"),
        ("beam_width", 50.0, "beam_width"),
    ],
)
def test06_bad_light_values_are_rejected(field, value, match):
    scene = load("spheres")
    setattr(scene.light, field, value)
    with pytest.raises(InputError, match=match):
        scene.validate()


def test06b_scene_model_imports_no_gl():
    import subprocess
    import sys

    code = "import sys, rsmgi.scene; rsmgi.scene.load('cornell'); print('moderngl' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout
    assert out.strip() == "False"


def test07_nan_vertices_and_bad_albedo_are_rejected():
    scene = load("spheres")
    scene.meshes[0].positions[0, 0] = np.nan
    with pytest.raises(InputError, match="NaN"):
        scene.validate()
    scene = load("spheres")
    scene.meshes[1].material.albedo = (1.5, 0, 0)
    with pytest.raises(InputError, match="albedo"):
        scene.validate()


def test07b_what_changes_after_a_validated_frame_is_checked_again():
    """validate() skips what it checked before unchanged (every frame asks), and still
    refuses a material or transform made bad between frames."""
    for change, needle in (
        (lambda m: setattr(m.material, "albedo", (np.nan, 0, 0)), "albedo"),
        (lambda m: setattr(m.material, "roughness", 2.0), "roughness"),
        (lambda m: setattr(m.material, "texture", np.zeros((4, 4, 3))), "texture"),
        (lambda m: m.transform.__setitem__((0, 0), 0.0), "singular"),
        (lambda m: m.transform.__setitem__((0, 3), 1e9), "reach"),
    ):
        scene = load("spheres")
        scene.validate()
        scene.validate()
        change(scene.meshes[1])
        with pytest.raises(InputError, match=needle):
            scene.validate()
        with pytest.raises(InputError, match=needle):  # and again: no half-cached pass
            scene.validate()


def test07c_many_meshes_are_checked_and_summarised_in_batches_alike():
    """A frame checks the transforms of all meshes that moved at once, and sums the world
    bounds and areas of small meshes in one batch (scene/mesh.py): the batch gives each
    mesh's summary bit for bit as the mesh alone does (rotations, non-uniform scales and
    sizes that no power of two divides; a float64 transform among float32 ones), and a
    scene with bad meshes names the one that mesh by mesh comes first."""
    from rsmgi.scene import Camera, Scene, rotate_y, translate

    def scene() -> Scene:
        grey = Material((0.5, 0.5, 0.5))
        meshes = [box((0.23, 0.31, 0.07 * (k + 1)), grey, f"b{k}") for k in range(40)]
        meshes.append(uv_sphere(1.0, grey, 96, 48))  # above SMALL_MESH: summarised alone
        for k, m in enumerate(meshes):
            scale = np.diag([1.0 + 0.013 * k, 0.7, 1.0 - 0.011 * k, 1.0]).astype(np.float32)
            m.transform = translate((0.3 * k, 0.1 * k, -0.2 * k)) @ rotate_y(7.3 * k) @ scale
        meshes[5].transform = meshes[5].transform.astype(np.float64)
        return Scene(meshes, Camera(eye=(0, 0, 5), target=(0, 0, 0)), SpotLight(position=(0, 3, 0)))

    s = scene()
    s.validate()
    assert all(m._world is not None for m in s.meshes)
    batched = [m._world[2:] for m in s.meshes]
    for m in s.meshes:
        m._world = None
    alone = [m._world_summary()[2:] for m in s.meshes]
    for (lo, hi, area), (lo1, hi1, area1) in zip(batched, alone, strict=True):
        assert lo.dtype == lo1.dtype
        np.testing.assert_array_equal(lo, lo1)
        np.testing.assert_array_equal(hi, hi1)
        assert area == area1
    for change, needle in (
        (lambda m: m.transform.__setitem__((1, 1), np.nan), "finite"),
        (lambda m: m.transform.__setitem__((3, 0), 1.0), "affine"),
        (lambda m: m.transform.__setitem__((slice(0, 3), 2), 0.0), "singular"),
        (lambda m: m.transform.__setitem__((1, 3), 1e9), "reach"),
    ):
        s = scene()
        s.validate()
        for m in s.meshes:  # all of them move, and one goes bad
            m.transform = m.transform @ translate((0.0, 0.01, 0.0))
        change(s.meshes[23])
        with pytest.raises(InputError, match=f"mesh 'b23'.*{needle}"):
            s.validate()
    s = scene()  # b3 singular, b4 NaN and b2's normals zero after it: b2's comes first
    s.meshes[3].transform[:3, 2] = 0.0
    s.meshes[4].transform[1, 1] = np.nan
    s.meshes[2].normals = np.zeros_like(s.meshes[2].normals)
    with pytest.raises(InputError, match=r"mesh 'b2'.*zero length"):
        s.validate()
    s.meshes[2].normals = s.meshes[1].normals.copy()
    with pytest.raises(InputError, match=r"mesh 'b3'.*singular"):
        s.validate()


def test08_wall_scene_wall_is_taller_than_the_view_and_splits_the_floor():
    scene = load("wall")
    wall = next(m for m in scene.meshes if m.name == "wall")
    lo, hi = wall.world_positions().min(0), wall.world_positions().max(0)
    assert lo[0] < 0 < hi[0] and hi[0] - lo[0] < 0.1
    others = np.concatenate([m.world_positions() for m in scene.meshes if m is not wall])
    assert hi[1] > others[:, 1].max()
    assert scene.light.position[0] < lo[0] and scene.light.position[1] < hi[1]
    # The view's top edge at the wall's near end stays below the wall's top.
    cam = scene.camera
    dist = cam.eye[2] - hi[2]
    assert cam.eye[1] + dist * np.tan(np.radians(cam.fov_y / 2)) < hi[1]


def test90_atrium_is_a_sponza_class_interior():
    from rsmgi.scene import load

    scene = load("atrium")
    tris = sum(len(m.indices) for m in scene.meshes)
    assert tris >= 200_000, tris
    names = {m.name for m in scene.meshes}
    assert {"columns", "arches", "walls", "floor"} <= names and any("banner" in n for n in names)
    assert all(m.material.texture is not None for m in scene.meshes if m.name in ("walls", "floor"))
    lo, hi = scene.bounds()
    assert hi[1] - lo[1] >= 7.9  # two storeys
    scene.validate()


@pytest.mark.parametrize("name", list(SCENES))
def test91_every_built_in_triangle_faces_where_its_vertex_normals_point(name):
    """Winding and vertex normals agree (within 15°; the coarsest curved surfaces reach
    8°): the G-buffer blacks out one-sided back faces by winding and shades with the
    normals, and a path tracer rejects a view behind the shading normal. The atrium's
    arches were once extruded diagonally, 45° off their normals, which lit them where
    Mitsuba had them black."""
    for mesh in load(name).meshes:
        tri = mesh.positions[mesh.indices].astype(np.float64)
        face = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
        length = np.linalg.norm(face, axis=1)
        face = face[length > 0] / length[length > 0, None]
        vertex = mesh.normals[mesh.indices][length > 0]
        cos = np.einsum("tj,tkj->tk", face, vertex)
        assert cos.min() > np.cos(np.radians(15)), (mesh.name, np.degrees(np.arccos(cos.min())))
