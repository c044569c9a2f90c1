"""Scene files (TOML, read with the standard library's tomllib): models and primitives with
transforms, lights in physical units, the camera, material overrides, render settings and
keyframed animation. docs/scene-format.md documents every key with an example; every
example there is a test.
"""

from __future__ import annotations

import difflib
import json
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ...errors import InputError
from ..camera import Camera
from ..lights import DirectionalLight, PointLight, SpotLight
from ..material import BRDFS, Material
from ..mesh import Mesh, box, quad, uv_sphere
from ..scene import Scene
from .common import bounds, default_light, framing_camera, read_image

TOP = {
    "base", "base_lights", "render", "camera", "models", "primitives", "lights", "materials",
    "animation",
}  # fmt: skip
OBJECT_KEYS = {"name", "translate", "rotate", "scale"}
MODEL_KEYS = OBJECT_KEYS | {"file", "allow_missing_textures"}
PRIMITIVE_KEYS = OBJECT_KEYS | {"kind", "size", "radius", "albedo", "two_sided"}
PRIMITIVES = ("box", "sphere", "plane")
CAMERA_KEYS = {"eye", "target", "up", "fov_y"}
LIGHT_KEYS = {
    "spot": {"kind", "name", "position", "direction", "intensity", "beam_width", "cutoff"},
    "point": {"kind", "name", "position", "intensity"},
    "directional": {"kind", "name", "direction", "irradiance", "center", "extent"},
}
MATERIAL_KEYS = {"albedo", "two_sided", "metallic", "roughness", "brdf", "texture",
                 "metallic_roughness_texture"}  # fmt: skip
ANIMATION_KEYS = {"start", "end", "fps", "tracks"}
TRACK_KEYS = {"target", "channel", "keys", "interpolation"}
CHANNELS = {
    "object": ("translate", "rotate", "scale"),
    "camera": ("eye", "target", "fov_y"),
    "light": ("position", "direction", "intensity", "irradiance"),
}


class _Where:
    """File-and-line messages: the line is found by searching the text for the key."""

    def __init__(self, path: Path, text: str) -> None:
        self.path, self.lines = path, text.splitlines()

    def __call__(self, key: str, after: int = 0) -> str:
        pattern = re.compile(rf"^\s*(\[+\s*)?{re.escape(key)}\b")
        for i, line in enumerate(self.lines[after:], after + 1):
            if pattern.search(line):
                return f"{self.path}:{i}"
        return str(self.path)

    def error(self, key: str, message: str) -> InputError:
        return InputError(f"{self(key)}: {message}")


def _keys(where: _Where, table: dict, allowed: set, what: str) -> None:
    for key in table:
        if key not in allowed:
            near = difflib.get_close_matches(key, sorted(allowed), n=1)
            hint = (
                f"; did you mean '{near[0]}'?" if near else f"; known: {', '.join(sorted(allowed))}"
            )
            raise where.error(key, f"unknown key '{key}' in {what}{hint}")


def _vec(where: _Where, key: str, value, n: int = 3, lo: float | None = None) -> tuple:
    ok = (
        isinstance(value, list)
        and len(value) == n
        and all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    )
    if not ok or not np.isfinite(np.asarray(value, np.float64)).all():
        raise where.error(key, f"'{key}' must be {n} numbers, not {value!r}")
    if lo is not None and min(value) < lo:
        raise where.error(key, f"'{key}' must be >= {lo:g} (got {value!r})")
    return tuple(float(v) for v in value)


def _number(where: _Where, key: str, value, lo: float | None = None) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float) or not np.isfinite(value):
        raise where.error(key, f"'{key}' must be a number, not {value!r}")
    if lo is not None and value < lo:
        raise where.error(key, f"'{key}' must be >= {lo:g} (got {value!r})")
    return float(value)


def euler_matrix(degrees) -> np.ndarray:
    """Rotation about x, then y, then z (degrees)."""
    return quaternion_matrix(euler_quaternion(degrees))


def euler_quaternion(degrees) -> np.ndarray:
    x, y, z = np.radians(np.asarray(degrees, np.float64)) / 2
    qx = np.array([np.sin(x), 0, 0, np.cos(x)])
    qy = np.array([0, np.sin(y), 0, np.cos(y)])
    qz = np.array([0, 0, np.sin(z), np.cos(z)])
    return _qmul(qz, _qmul(qy, qx))


def _qmul(a, b) -> np.ndarray:
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array(
        [
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz,
        ]
    )


def quaternion_matrix(q) -> np.ndarray:
    x, y, z, w = np.asarray(q, np.float64) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def slerp(a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    d = float(a @ b)
    if d < 0:
        b, d = -b, -d
    if d > 0.9995:
        q = a + t * (b - a)
        return q / np.linalg.norm(q)
    theta = np.arccos(d)
    return (np.sin((1 - t) * theta) * a + np.sin(t * theta) * b) / np.sin(theta)


@dataclass
class Placed:
    """An object of the file: its meshes (object space) and its transform channels."""

    name: str
    meshes: list[Mesh]
    base: list[np.ndarray]  # each mesh's own transform from its file
    translate: tuple = (0.0, 0.0, 0.0)
    rotate: np.ndarray = field(default_factory=lambda: np.array([0.0, 0.0, 0.0, 1.0]))
    scale: tuple = (1.0, 1.0, 1.0)

    def apply(self, translate, rotate, scale) -> None:
        m = np.eye(4)
        m[:3, :3] = quaternion_matrix(rotate) * np.asarray(scale)
        m[:3, 3] = translate
        for mesh, base in zip(self.meshes, self.base, strict=True):
            mesh.transform = (m @ base).astype(np.float32)


@dataclass
class Track:
    target: str  # "object:NAME", "camera", "light:NAME"
    channel: str
    times: np.ndarray
    values: list
    interpolation: str

    def at(self, t: float):
        times = self.times
        if t <= times[0]:
            return self.values[0]
        if t >= times[-1]:
            return self.values[-1]
        k = int(np.searchsorted(times, t, side="right")) - 1
        f = (t - times[k]) / (times[k + 1] - times[k])
        a, b = self.values[k], self.values[k + 1]
        if self.interpolation == "slerp":
            return slerp(np.asarray(a), np.asarray(b), f)
        return tuple(np.asarray(a, np.float64) + f * (np.asarray(b, np.float64) - np.asarray(a)))


@dataclass
class SceneFile:
    """A parsed scene file: `scene_at(t)` poses everything at time t (seconds)."""

    path: Path
    scene: Scene
    objects: dict[str, Placed]
    lights: dict[str, object]
    tracks: list[Track]
    render: dict
    start: float = 0.0
    end: float = 0.0
    fps: float = 24.0

    @property
    def frames(self) -> int:
        return int(np.floor((self.end - self.start) * self.fps + 1e-9)) + 1

    def time_of(self, frame: int) -> float:
        return self.start + frame / self.fps

    def scene_at(self, t: float) -> Scene:
        for name, obj in self.objects.items():
            values = {"translate": obj.translate, "rotate": obj.rotate, "scale": obj.scale}
            for track in self.tracks:
                if track.target == f"object:{name}":
                    values[track.channel] = track.at(t)
            obj.apply(values["translate"], values["rotate"], values["scale"])
        for track in self.tracks:
            if track.target == "camera":
                setattr(self.scene.camera, track.channel, _scalar(track.at(t), track.channel))
            elif track.target.startswith("light:"):
                setattr(self.lights[track.target[6:]], track.channel, tuple(track.at(t)))
        return self.scene


def _scalar(value, channel: str):
    return float(value[0]) if channel == "fov_y" else tuple(value)


MAX_FRAMES = 1_000_000


def load_scene_file(path: str | Path, allow_missing_textures: bool = False) -> SceneFile:
    """Read a scene file; any value of the wrong type is one error naming the file."""
    try:
        return _load(Path(path), allow_missing_textures)
    except InputError:
        raise
    except (TypeError, ValueError, AttributeError, KeyError, IndexError, OverflowError) as exc:
        raise InputError(f"{path}: malformed scene file ({type(exc).__name__}: {exc})") from None


def _load(path: Path, allow_missing_textures: bool) -> SceneFile:
    if not path.is_file():
        raise InputError(f"{path}: no such file")
    text = path.read_text(encoding="utf-8", errors="replace")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path}: TOML syntax error: {exc}") from None
    where = _Where(path, text)
    _keys(where, data, TOP, "the scene file")
    base = _base(where, data.get("base"))
    objects = _objects(where, path, data, allow_missing_textures)
    if base is not None:  # the built-in's meshes are objects named as its meshes
        for mesh in base.meshes:
            _place(where, objects, {}, mesh.name, [mesh])
    meshes = [m for obj in objects.values() for m in obj.meshes]
    if not meshes:
        raise InputError(f"{path}: the scene has no [[models]] and no [[primitives]]")
    _override_materials(where, data.get("materials", {}), meshes, allow_missing_textures)
    box_ = bounds(meshes)
    keep = data.get("base_lights", True)
    if not isinstance(keep, bool) or ("base_lights" in data and base is None):
        raise where.error("base_lights", "base_lights must be true or false, and needs a base")
    named_lights = (
        {f"base{i}": light for i, light in enumerate(base.lights)} if base and keep else {}
    )
    named_lights.update(_lights(where, data.get("lights", []), box_))
    camera = (
        _camera(where, data.get("camera"), box_) if "camera" in data or not base else base.camera
    )
    scene = Scene(
        meshes, camera, list(named_lights.values()) or [default_light(box_)], name=path.stem
    )
    render = data.get("render", {})
    if not isinstance(render, dict):
        raise where.error("render", "[render] must be a table of settings")
    from ...settings import NAMES, BuildConfig, FrameParams

    _keys(where, render, NAMES[BuildConfig] | NAMES[FrameParams], "[render]")
    from ...settings import RenderSettings

    try:
        RenderSettings(**render)
    except InputError as exc:  # the message starts with the flag: point at that key's line
        flagged = str(exc).split(":", 1)[0].lstrip("-").replace("-", "_")
        raise where.error(flagged if flagged in render else "render", str(exc)) from None
    sf = SceneFile(path, scene, objects, named_lights, [], render)
    _animation(where, data.get("animation"), sf)
    times = sorted({sf.start, *(float(t) for track in sf.tracks for t in track.times)})
    for t in times:  # every pose a key makes is checked now, not on some later frame
        try:
            sf.scene_at(t).validate()
        except InputError as exc:
            raise InputError(f"{path}: at t = {t:g} s: {exc}") from None
    sf.scene_at(sf.start)
    return sf


def _base(where: _Where, name) -> Scene | None:
    """`base = "atrium"`: start from a built-in scene (its lights are base0, base1, ...)."""
    if name is None:
        return None
    from ..builtin import SCENES

    if not isinstance(name, str):
        raise where.error("base", f"base must be a built-in scene's name, not {name!r}")
    if name not in SCENES:
        near = difflib.get_close_matches(str(name), sorted(SCENES), n=1)
        hint = f"; did you mean '{near[0]}'?" if near else f"; choose one of {', '.join(SCENES)}"
        raise where.error("base", f"base {name!r} is not a built-in scene{hint}")
    return SCENES[name]()


def _objects(where: _Where, path: Path, data: dict, allow_missing: bool) -> dict[str, Placed]:
    from .model import load_model

    objects: dict[str, Placed] = {}
    for i, spec in enumerate(_list(where, data, "models")):
        _keys(where, spec, MODEL_KEYS, f"[[models]] #{i + 1}")
        if "file" not in spec:
            raise where.error("models", f"[[models]] #{i + 1} needs a 'file'")
        file = path.parent / str(spec["file"])
        if not file.is_file():
            raise where.error("file", f"model file {file} does not exist")
        allow = _bool(where, "allow_missing_textures", spec.get("allow_missing_textures", False))
        model = load_model(file, allow or allow_missing, quiet=True)
        _place(where, objects, spec, _name(where, spec.get("name", file.stem)), model.meshes)
    for i, spec in enumerate(_list(where, data, "primitives")):
        _keys(where, spec, PRIMITIVE_KEYS, f"[[primitives]] #{i + 1}")
        kind = spec.get("kind")
        if not isinstance(kind, str) or kind not in PRIMITIVES:
            raise where.error(
                "kind", f"primitive kind {kind!r} unknown; choose one of {', '.join(PRIMITIVES)}"
            )
        albedo = _vec(where, "albedo", spec.get("albedo", [0.8, 0.8, 0.8]), lo=0.0)
        material = Material(
            albedo,
            two_sided=_bool(where, "two_sided", spec.get("two_sided", False)),
            name=_name(where, spec.get("name", kind)),
        )
        name = _name(where, spec.get("name", f"{kind}{i}"))
        if kind == "box":
            mesh = box(_vec(where, "size", spec.get("size", [1, 1, 1]), lo=1e-6), material, name)
        elif kind == "sphere":
            mesh = uv_sphere(
                _number(where, "radius", spec.get("radius", 0.5), lo=1e-6), material, name=name
            )
        else:  # a square plane in xz facing +y, `size` its side
            s = _number(where, "size", spec.get("size", 10.0), lo=1e-6)
            mesh = quad((-s / 2, 0, s / 2), (s, 0, 0), (0, 0, -s), material, name)
        _place(where, objects, spec, name, [mesh])
    return objects


def _bool(where: _Where, key: str, value) -> bool:
    if not isinstance(value, bool):
        raise where.error(key, f"'{key}' must be true or false, not {value!r}")
    return value


def _name(where: _Where, value) -> str:
    if not isinstance(value, str) or not value:
        raise where.error("name", f"'name' must be a non-empty string, not {value!r}")
    return value


def _table(where: _Where, key: str, value) -> dict:
    if not isinstance(value, dict):
        raise where.error(key, f"[{key}] must be a table, not {value!r}")
    return value


def _list(where: _Where, data: dict, key: str) -> list:
    items = data.get(key, [])
    if not isinstance(items, list) or not all(isinstance(x, dict) for x in items):
        raise where.error(key, f"'{key}' must be an array of tables ([[{key}]])")
    return items


def _place(where: _Where, objects: dict, spec: dict, name: str, meshes: list[Mesh]) -> None:
    if name in objects:
        raise where.error("name", f"two objects are called {name!r}; names must be unique")
    scale = spec.get("scale", 1.0)
    scale = (
        (_number(where, "scale", scale, lo=1e-9),) * 3
        if not isinstance(scale, list)
        else _vec(where, "scale", scale, lo=1e-9)
    )
    obj = Placed(
        name,
        meshes,
        [m.transform.astype(np.float64) for m in meshes],
        _vec(where, "translate", spec.get("translate", [0, 0, 0])),
        euler_quaternion(_vec(where, "rotate", spec.get("rotate", [0, 0, 0]))),
        scale,
    )
    obj.apply(obj.translate, obj.rotate, obj.scale)
    objects[name] = obj


def _texture(where: _Where, key: str, value, allow_missing: bool) -> np.ndarray | None:
    """A material's texture file, relative to the scene file."""
    if not isinstance(value, str) or not value:
        raise where.error(key, f"{key} must be an image file's path (relative to the scene file)")
    return read_image(where(key), where.path.parent / value, allow_missing)


def _override_materials(
    where: _Where, overrides: dict, meshes: list[Mesh], allow_missing: bool
) -> None:
    if not isinstance(overrides, dict):
        raise where.error("materials", "[materials] must be tables named after materials")
    names = {m.material.name for m in meshes}
    for name, spec in overrides.items():
        spec = _table(where, f"materials.{name}", spec)
        if name not in names:
            near = difflib.get_close_matches(name, sorted(names), n=1)
            hint = f"; did you mean '{near[0]}'?" if near else ""
            raise where.error(
                f"materials.{name}", f"[materials.{name}]: no material of that name{hint}"
            )
        _keys(where, spec, MATERIAL_KEYS, f"[materials.{name}]")
        images = {key: _texture(where, key, spec[key], allow_missing)
                  for key in ("texture", "metallic_roughness_texture") if key in spec}  # fmt: skip
        for mesh in meshes:
            m = mesh.material
            if m.name != name:
                continue
            if "albedo" in spec:
                m.albedo = _vec(where, "albedo", spec["albedo"], lo=0.0)
            for key in ("metallic", "roughness"):
                if key in spec:  # a glTF parameter: the material is glTF's from here
                    setattr(m, key, _number(where, key, spec[key], lo=0.0))
                    m.brdf = "gltf"
            if "texture" in spec:
                m.texture = images["texture"]
            if "metallic_roughness_texture" in spec:  # glTF's too
                m.metallic_roughness_texture = images["metallic_roughness_texture"]
                m.brdf = "gltf"
            if "brdf" in spec:
                if spec["brdf"] not in BRDFS:
                    raise where.error(
                        "brdf", f"brdf {spec['brdf']!r} unknown; choose one of {', '.join(BRDFS)}"
                    )
                m.brdf = spec["brdf"]
            if "two_sided" in spec:
                m.two_sided = _bool(where, "two_sided", spec["two_sided"])


def _lights(where: _Where, specs, box_) -> dict:
    if not isinstance(specs, list) or not all(isinstance(x, dict) for x in specs):
        raise where.error("lights", "'lights' must be an array of tables ([[lights]])")
    lights = {}
    for i, spec in enumerate(specs):
        kind = spec.get("kind")
        if not isinstance(kind, str):
            raise where.error("kind", f"light kind {kind!r} must be one of {', '.join(LIGHT_KEYS)}")
        if kind not in LIGHT_KEYS:
            raise where.error(
                "kind", f"light kind {kind!r} unknown; choose one of {', '.join(LIGHT_KEYS)}"
            )
        _keys(where, spec, LIGHT_KEYS[kind], f"a {kind} light")
        name = _name(where, spec.get("name", f"light{i}"))
        if kind == "spot":
            light = SpotLight(
                _vec(where, "position", spec.get("position", [0, 3, 0])),
                _vec(where, "direction", spec.get("direction", [0, -1, 0])),
                _vec(where, "intensity", spec.get("intensity", [30, 30, 30]), lo=0.0),
                _number(where, "beam_width", spec.get("beam_width", 30.0), lo=1e-3),
                _number(where, "cutoff", spec.get("cutoff", 40.0), lo=1e-3),
            )
        elif kind == "point":
            light = PointLight(
                _vec(where, "position", spec.get("position", [0, 2, 0])),
                _vec(where, "intensity", spec.get("intensity", [10, 10, 10]), lo=0.0),
            )
        else:
            fitted = default_light(box_)
            light = DirectionalLight(
                _vec(where, "direction", spec.get("direction", list(fitted.direction))),
                _vec(where, "irradiance", spec.get("irradiance", [3, 3, 3]), lo=0.0),
                _vec(where, "center", spec.get("center", list(fitted.center))),
                _number(where, "extent", spec.get("extent", fitted.extent), lo=1e-6),
            )
        if name in lights:
            raise where.error("name", f"two lights are called {name!r}; names must be unique")
        lights[name] = light
    return lights


def _camera(where: _Where, spec, box_) -> Camera:
    if spec is None:
        return framing_camera(box_)
    if not isinstance(spec, dict):
        raise where.error("camera", "[camera] must be a table")
    _keys(where, spec, CAMERA_KEYS, "[camera]")
    frame = framing_camera(box_)
    return Camera(
        _vec(where, "eye", spec.get("eye", list(frame.eye))),
        _vec(where, "target", spec.get("target", list(frame.target))),
        _vec(where, "up", spec.get("up", [0, 1, 0])),
        _number(where, "fov_y", spec.get("fov_y", 45.0), lo=1e-3),
    )


def _animation(where: _Where, spec, sf: SceneFile) -> None:
    if spec is None:
        return
    spec = _table(where, "animation", spec)
    _keys(where, spec, ANIMATION_KEYS, "[animation]")
    sf.start = _number(where, "start", spec.get("start", 0.0))
    sf.end = _number(where, "end", spec.get("end", sf.start))
    sf.fps = _number(where, "fps", spec.get("fps", 24.0), lo=1e-3)
    if sf.end < sf.start:
        raise where.error("end", f"[animation] end {sf.end:g} is before start {sf.start:g}")
    if (sf.end - sf.start) * sf.fps > MAX_FRAMES:
        raise where.error("fps", f"[animation] makes more than {MAX_FRAMES} frames; shorten it")
    for i, t in enumerate(_list(where, spec, "tracks")):
        _keys(where, t, TRACK_KEYS, f"[[animation.tracks]] #{i + 1}")
        target, channel = str(t.get("target", "")), str(t.get("channel", ""))
        kind, _, name = target.partition(":")
        if kind not in CHANNELS:
            raise where.error(
                "target", f"track target {target!r}: use camera, object:NAME or light:NAME"
            )
        if kind == "object" and name not in sf.objects:
            raise where.error("target", f"track target {target!r}: no object of that name")
        if kind == "light" and name not in sf.lights:
            raise where.error("target", f"track target {target!r}: no light of that name")
        if kind == "light" and not hasattr(sf.lights[name], channel):
            light_kind = type(sf.lights[name]).__name__
            raise where.error(
                "channel", f"track channel {channel!r}: a {light_kind} has no {channel}"
            )
        if channel not in CHANNELS[kind]:
            raise where.error(
                "channel",
                f"track channel {channel!r}: {kind} tracks animate {', '.join(CHANNELS[kind])}",
            )
        keys = t.get("keys", [])
        if (
            not isinstance(keys, list)
            or len(keys) < 1
            or not all(isinstance(k, list) and len(k) == 2 for k in keys)
        ):
            raise where.error("keys", "track keys must be a list of [time, value] pairs")
        times = np.array([_number(where, "keys", k[0]) for k in keys])
        if (np.diff(times) <= 0).any():
            raise where.error(
                "keys", f"track {target} {channel}: keyframe times must increase ({times.tolist()})"
            )
        width = 1 if channel == "fov_y" else 3
        values = [
            _vec(where, "keys", k[1] if isinstance(k[1], list) else [k[1]], width) for k in keys
        ]
        interpolation = t.get("interpolation", "slerp" if channel == "rotate" else "linear")
        if interpolation not in ("linear", "slerp") or (
            interpolation == "slerp" and channel != "rotate"
        ):
            raise where.error(
                "interpolation", f"interpolation {interpolation!r}: linear, or slerp for rotate"
            )
        if channel == "rotate":
            values = [euler_quaternion(v) for v in values]
            if interpolation == "linear":  # linear in Euler angles, made into rotations after
                raw = [np.asarray(k[1], np.float64) for k in keys]
                sf.tracks.append(_EulerTrack(target, channel, times, raw, "linear"))
                continue
        sf.tracks.append(Track(target, channel, times, values, interpolation))


class _EulerTrack(Track):
    def at(self, t: float):
        return euler_quaternion(Track.at(self, t))


def dumps(data: dict, prefix: str = "") -> str:
    """TOML text of plain data (what scene files use: tables, arrays of tables, numbers,
    strings, booleans and lists of them); tomllib reads it back as `data`."""
    head, tables, arrays = [], [], []
    for key, value in data.items():
        if isinstance(value, dict):
            tables.append((key, value))
        elif isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            arrays.append((key, value))
        else:
            head.append(f"{_key(key)} = {_toml_value(value)}")
    out = "\n".join(head) + ("\n" if head else "")
    for key, table in tables:
        out += f"\n[{prefix}{_key(key)}]\n" + dumps(table, f"{prefix}{_key(key)}.")
    for key, items in arrays:
        for item in items:
            out += f"\n[[{prefix}{_key(key)}]]\n" + dumps(item, f"{prefix}{_key(key)}.")
    return out


def _key(key: str) -> str:
    """A bare key where TOML allows one, else a quoted one (`"Material.001"`)."""
    return key if re.fullmatch(r"[A-Za-z0-9_-]+", key) else _toml_value(key)


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int | float):
        return repr(float(value)) if isinstance(value, float) else str(value)
    if isinstance(value, str):
        return json.dumps(value)  # JSON's escapes are TOML's basic-string escapes
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"no TOML for {type(value).__name__}")
