"""Settings by lifetime, declared once: the CLI flags, their help and their checks are all
generated from the fields below.

* `BuildConfig`: what the stages are built for (sizes, VPL count, technique, visibility,
  map sizes). Changing it means building a new renderer; the factory (passes/factory.py)
  is the only code that reads its technique choices.
* `FrameParams`: read every frame (exposure, GI intensity, clamp, seed, splat threshold,
  radius scale). Changing one compiles no shader and allocates nothing on the GPU.

Both are frozen, range-checked against what float32 and the GPU can carry, and accept
numpy scalars (stored as Python numbers). `RenderSettings(**kwargs)` takes the fields of
both and splits them.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass, field, fields
from typing import Any

from .errors import InputError

MAX_VPLS = 1 << 20  # a 1024² grid: 64 MiB of VPLs
MAX_SEED = (1 << 32) - 1  # the shaders' seed is a uint
# Artist scales and the exposure stay within 1e±6, so that a float32 product of a radiance
# (see scene.limits) and all of them cannot overflow.
SCALE = (1e-6, 1e6)
MAX_DISTANCE = 1e6  # metres: the same bound as scene coordinates


def setting(default: Any, help: str, choices: tuple | None = None, lo=None, hi=None, flag=None):
    """A declared setting: its default, help line, allowed choices or range, CLI flag."""
    meta = {"help": help, "choices": choices, "lo": lo, "hi": hi, "flag": flag}
    return field(default=default, metadata=meta)


INDIRECT_MODES = ("tiled", "interleaved", "splat", "splat-gs")
VPL_SAMPLERS = ("auto", "grid", "importance", "jitter")
VISIBILITIES = ("none", "ism")
ISM_SPLATS = ("compute", "raster")
POINT_RSMS = ("cube", "paraboloid")
ISM_SIZES = (8, 16, 32, 64, 128)
ISM_QUALITIES = ("fast", "fine")
ISM_EXACT_TESTS = ("depth", "cast")
# What --ism-quality sets where --ism-size and --ism-points are not given.
ISM_PRESETS = {"fast": {"ism_size": 32, "ism_points": 65536},
               "fine": {"ism_size": 64, "ism_points": 262144}}  # fmt: skip
# Fields whose default another field's value picks (None = that default): a change of the
# key field (the viewer's widget) re-derives them.
DERIVED = {"ism_size": "ism_quality", "ism_points": "ism_quality"}
INDIRECT_SCALES = (1.0, 0.5)
GBUFFERS = ("auto", "full", "visibility")
RASTERS = ("auto", "hw", "compute")
COMPACTS = ("auto", "on", "off")
GLOSSIES = ("auto", "on", "off")
NEAR_FIELDS = ("screen", "rsm")


@dataclass(frozen=True)
class BuildConfig:
    """Read when the stages are built."""

    width: int = setting(640, "image width in pixels", lo=1)
    height: int = setting(480, "image height in pixels", lo=1)
    vpls: int = setting(1024, "VPL count, a perfect square (√N×√N grid)", lo=1, hi=MAX_VPLS)
    rsm_size: int = setting(512, "side of each light view's RSM, a power of two", lo=4)
    gbuffer: str = setting(
        "auto", "the camera's G-buffer: full (every attribute rasterized: 32 bytes a pixel), "
        "visibility (triangle ids and texture colours rasterized, 8 bytes, the rest rebuilt "
        "in compute; the same textures within float rounding), or auto: the faster on this "
        "GPU, measured once and cached (`rsmgi info`)", GBUFFERS,
    )  # fmt: skip
    raster: str = setting(
        "auto", "who rasterizes the camera's visibility buffer: hw (the GPU's rasterizer), "
        "compute (a tile-binned rasterizer in compute shaders: for GPUs with little raster "
        "hardware; the same image within the golden tolerance), or auto: with --gbuffer, "
        "the fastest of full, visibility and compute on this GPU, measured once and cached",
        RASTERS,
    )  # fmt: skip
    compact: str = setting(
        "auto", "the G-buffer that the interleaved gather and its filter read: on (ray "
        "distance and packed normal, 8 bytes a pixel, de-interleaved by K so each work "
        "group reads one block), off (position and normal, 24 bytes), or auto: the faster "
        "on this GPU, measured with --gbuffer auto", COMPACTS,
    )  # fmt: skip
    indirect: str = setting(
        "tiled", "how the VPLs light the image: compute gathers or light-volume splats",
        INDIRECT_MODES,
    )  # fmt: skip
    interleave: int = setting(
        4, "K: interleaved mode sums 1/K² of the VPLs per pixel, then filters", lo=1, hi=8
    )
    indirect_scale: float = setting(
        1.0, "0.5: indirect light at half resolution, depth/normal-aware upsampling",
        INDIRECT_SCALES,
    )  # fmt: skip
    vpl_sampling: str = setting(
        "importance", "VPL placement: ∝ the flux's largest channel over all lights' RSMs (the "
        "most accurate and steadiest: docs/validation.md), grid, jittered grid; auto = grid "
        "for one light view, importance for several", VPL_SAMPLERS,
    )  # fmt: skip
    near_field: str = setting(
        "rsm", "where the near field (the light that each VPL's distance clamp leaves "
        "out, in corners) is gathered from: rsm (the lights' RSM texels about each pixel's "
        "own: every lit surface, seen or not; docs/technique.md) or screen (the pixels "
        "about it: misses emitters the camera does not see, so corners change as the "
        "camera turns)", NEAR_FIELDS,
    )  # fmt: skip
    visibility: str = setting(
        "none", "ism: imperfect shadow maps for every VPL (no light through walls; "
        "about 3x the frame time on llvmpipe)", VISIBILITIES,
    )  # fmt: skip
    ism_quality: str = setting(
        "fast", "imperfect shadow maps: fast (32² maps, 65536 points) or fine (64² maps, "
        "262144 points, depths compared at each texel's centre with small biases: thin "
        "occluders and contact shadows, at about 4x the build on llvmpipe; "
        "docs/validation.md)", ISM_QUALITIES,
    )  # fmt: skip
    ism_points: int | None = setting(
        None, "scene points for the ISMs (each VPL splats a quarter of them; default: "
        "--ism-quality's)", lo=64, hi=1 << 22,
    )  # fmt: skip
    ism_triangles: int = setting(
        1024, "the scene's largest triangles, which the ISMs draw exactly (a ray cast at "
        "each texel's centre) instead of as points, which cover the rest: walls and thin "
        "boards cast exact shadows (0: points only; maps up to 64² with --ism-splat "
        "compute; docs/technique.md)", lo=0, hi=65536,
    )  # fmt: skip
    ism_exact: str = setting(
        "depth", "how the ISM lookups test a receiver at an exact triangle's texel: depth (the "
        "texel's centre depth, with biases) or cast (the receiver's own ray against the "
        "triangles that the texel and its neighbours name: no light past thin boards or "
        "into contact corners, no bias; about 4x the gather on an H200; docs/technique.md)",
        ISM_EXACT_TESTS,
    )  # fmt: skip
    ism_size: int | None = setting(
        None, "side of each VPL's paraboloid map (default: --ism-quality's)", ISM_SIZES
    )
    ism_splat: str = setting(
        "compute", "splat ISM points with compute atomics or as GL points", ISM_SPLATS
    )
    point_rsm: str = setting(
        "cube", "a point light's RSM: six cube views, or two paraboloids (half the raster "
        "work, but wrong where large triangles cross their rim: docs/technique.md)",
        POINT_RSMS,
    )  # fmt: skip
    bounces: int = setting(
        1, "diffuse bounces of indirect light: each after the first is a generation of VPLs "
        "on the surfaces the previous one lights; the generations share --vpls by the power "
        "they carry (docs/technique.md)", lo=1, hi=4,
    )  # fmt: skip
    glossy: str = setting(
        "auto", "glTF materials (metallic-roughness: GGX) shaded glossy, for direct light and "
        "for VPLs at both ends of their light (on), or every surface Lambertian with its base "
        "colour (off); auto: on where the scene has a glTF material (docs/technique.md)",
        GLOSSIES,
    )  # fmt: skip
    glossy_scale: float = setting(
        0.5, "with --glossy and --indirect interleaved at full resolution: 0.5 gathers the "
        "light of glossy VPLs and glossy receivers at half resolution (depth/normal-aware "
        "upsampling) beside the diffuse gather at full (on the H100 at 1080p the glossy part "
        "costs 0.29 ms instead of 0.49: docs/benchmarks.md); 1: both at full (sharper at "
        "glossy silhouettes)", INDIRECT_SCALES,
    )  # fmt: skip
    gi: bool = setting(True, "indirect light (--no-gi: direct only, indirect exactly 0)")

    def __post_init__(self) -> None:
        _normalise_and_check(self)
        for name, value in ISM_PRESETS[self.ism_quality].items():
            if getattr(self, name) is None:
                object.__setattr__(self, name, value)
        grid = math.isqrt(self.vpls)
        if grid * grid != self.vpls:
            lo, hi = grid * grid, (grid + 1) ** 2
            raise InputError(
                f"--vpls: {self.vpls} is not a perfect square (the VPLs form a "
                f"√N×√N grid); use {lo} or {hi}"
            )
        if self.rsm_size & (self.rsm_size - 1):
            raise InputError(
                f"--rsm-size: {self.rsm_size} must be a power of two (the RSM atlas and "
                "importance sampling halve it)"
            )
        if grid > self.rsm_size:
            raise InputError(f"--vpls: a {grid}×{grid} grid needs --rsm-size of at least {grid}")


@dataclass(frozen=True)
class FrameParams:
    """Read every frame: change them freely between frames."""

    exposure: float = setting(
        1.0, "radiance multiplier before tone mapping (PNG only: .exr stays linear)", lo=SCALE[0],
        hi=SCALE[1],
    )  # fmt: skip
    gi_intensity: float = setting(
        1.0, "artist scale of the indirect term (1 = physical)", lo=0.0, hi=SCALE[1]
    )
    clamp_distance: float | None = setting(
        None, "VPL distance clamp in metres (default: each VPL's own, twice the radius "
        "√(A/π) of the surface area A it stands for, and a near field that adds back what "
        "it removes)", lo=1e-6,
        hi=MAX_DISTANCE,
    )  # fmt: skip
    seed: int = setting(0, "seed of the jitter and importance samplers", lo=0, hi=MAX_SEED)
    splat_threshold: float = setting(
        0.03, "light-volume cut T: all volumes together cut at most T·E_ref (docs/technique.md)",
        lo=1e-12, hi=SCALE[1],
    )  # fmt: skip
    radius_scale: float = setting(
        1.0, "artist scale of every light volume's radius", lo=SCALE[0], hi=SCALE[1]
    )

    def __post_init__(self) -> None:
        _normalise_and_check(self)


class RenderSettings:
    """The fields of BuildConfig and FrameParams as one set of keyword arguments, split by
    lifetime: `.config` and `.params`. Read-only; its fields read through (`s.width`)."""

    __slots__ = ("config", "params")

    def __init__(self, **kwargs) -> None:
        config, params = split(kwargs)
        object.__setattr__(self, "config", config)
        object.__setattr__(self, "params", params)

    @classmethod
    def from_kwargs(cls, **kwargs) -> RenderSettings:
        return cls(**kwargs)

    def __getattr__(self, name: str):
        for part in (self.config, self.params):
            if name in NAMES[type(part)]:
                return getattr(part, name)
        raise AttributeError(f"RenderSettings has no setting {name!r}")

    def __setattr__(self, name: str, value) -> None:
        raise dataclasses.FrozenInstanceError(
            f"cannot assign to {name!r}: settings are frozen (build a new renderer for a "
            "BuildConfig change; pass FrameParams to render_frame for a per-frame one)"
        )

    def __eq__(self, other) -> bool:
        return isinstance(other, RenderSettings) and self.as_dict() == other.as_dict()

    def __repr__(self) -> str:
        return f"RenderSettings({self.config!r}, {self.params!r})"

    def as_dict(self) -> dict:
        return {**dataclasses.asdict(self.config), **dataclasses.asdict(self.params)}

    def replace(self, **changes) -> RenderSettings:
        """A copy with `changes`; a changed field re-derives the fields it sets the
        default of (DERIVED: `ism_quality` its sizes) unless they are changed too."""
        return RenderSettings(**{**self.as_dict(), **rederived(changes)})


NAMES = {cls: {f.name for f in fields(cls)} for cls in (BuildConfig, FrameParams)}


def rederived(changes: dict) -> dict:
    """`changes`, plus None (re-derive) for each field whose default a changed field
    sets (DERIVED) and that is not changed itself: a new `ism_quality` brings its sizes."""
    derived = {k: None for k, key in DERIVED.items() if key in changes and k not in changes}
    return {**derived, **changes}


def split(kwargs: dict) -> tuple[BuildConfig, FrameParams]:
    """Keyword settings into (BuildConfig, FrameParams); unknown names are refused."""
    known = NAMES[BuildConfig] | NAMES[FrameParams]
    unknown = sorted(set(kwargs) - known)
    if unknown:
        raise InputError(
            f"unknown render setting(s) {', '.join(unknown)}; known: {', '.join(sorted(known))}"
        )
    pick = {cls: {k: v for k, v in kwargs.items() if k in NAMES[cls]} for cls in NAMES}
    return BuildConfig(**pick[BuildConfig]), FrameParams(**pick[FrameParams])


def base_type(f: dataclasses.Field) -> str:
    """A field's type without its `| None` ("int | None" -> "int")."""
    return f.type.replace(" | None", "")


def flag(name: str) -> str:
    return "--" + name.replace("_", "-")


def _normalise_and_check(obj) -> None:
    for f in fields(obj):
        value = _normalised(getattr(obj, f.name), base_type(f))
        object.__setattr__(obj, f.name, value)
        _check(f, value)


def _normalised(value, kind: str):
    """numpy scalars (np.int64(32), np.float32(1), np.bool_) become Python numbers."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if kind == "bool" and type(value).__name__ == "bool_":
        return bool(value)
    if kind == "int" and isinstance(value, numbers.Integral):
        return int(value)
    if kind.startswith("float") and isinstance(value, numbers.Real):
        return float(value)
    return value


def _check(f: dataclasses.Field, v) -> None:
    meta, name = f.metadata, flag(f.name)
    if f.type == "bool":
        if not isinstance(v, bool):
            raise InputError(f"{name}: {v!r} must be True or False")
        return
    if v is None and "None" in f.type:
        return
    if meta["choices"] is not None:
        if v not in meta["choices"]:
            options = ", ".join(str(c) for c in meta["choices"])
            raise InputError(f"{name}: unknown {v!r}; choose one of {options}")
        return
    lo, hi = meta["lo"], meta["hi"]
    if base_type(f) == "int":
        ok = isinstance(v, int) and not isinstance(v, bool) and v >= lo and (hi is None or v <= hi)
        if not ok:
            upto = f" and <= {hi}" if hi is not None else ""
            raise InputError(f"{name}: {v!r} must be a whole number >= {lo}{upto}")
        return
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise InputError(f"{name}: {v!r} must be a finite number")
    if not lo <= v <= hi:
        raise InputError(f"{name}: {v!r} must be from {lo:g} to {hi:g}")
