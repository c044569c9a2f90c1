"""Render settings, checked once, with messages that name the parameter to fix.

`RenderSettings` is frozen: a renderer is built for one set of settings, and changing one
means building a new renderer (`dataclasses.replace(settings, width=...)`), so a setting can
never be half applied. Every number is range-checked against what float32 and the GPU can
carry; numpy scalars are accepted and stored as Python numbers.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import asdict, dataclass, fields

from .errors import InputError

INDIRECT_MODES = ("tiled", "interleaved", "splat", "splat-gs")
VPL_SAMPLERS = ("grid", "importance", "jitter")
INDIRECT_SCALES = (1.0, 0.5)
VISIBILITIES = ("none", "ism")
ISM_SPLATS = ("compute", "raster")
ISM_SIZES = (8, 16, 32, 64, 128)
VIEWS = (
    "combined",
    "direct",
    "indirect",
    "albedo",
    "normal",
    "rsm-flux",
    "rsm-normal",
    "vpls",
    "ism",
)
MAX_VPLS = 1 << 20  # a 1024² grid: 64 MiB of VPLs
MAX_SEED = (1 << 32) - 1  # the shaders' seed is a uint
# Artist scales and the exposure stay within 1e±6, so that a float32 product of a radiance
# (see scene.limits) and all of them cannot overflow.
SCALE_RANGE = (1e-6, 1e6)
MAX_DISTANCE = 1e6  # metres: the same bound as scene coordinates


@dataclass(frozen=True)
class RenderSettings:
    width: int = 640
    height: int = 480
    vpls: int = 1024  # a perfect square: sqrt(N) x sqrt(N) grid over the RSM
    rsm_size: int = 512
    indirect: str = "tiled"
    interleave: int = 4  # K: interleaved mode sums a 1/K² subset of the VPLs per pixel
    indirect_scale: float = 1.0  # 0.5: indirect light at half resolution, then upsampled
    vpl_sampling: str = "grid"
    seed: int = 0  # per-frame seed of the jitter and importance samplers
    visibility: str = "none"  # "ism": imperfect shadow maps for every VPL
    ism_points: int = 65536  # scene points in the pool; each VPL splats a quarter of them
    ism_size: int = 32  # each VPL's paraboloid map is ism_size × ism_size
    ism_splat: str = "compute"  # "raster": GL points with MIN blending instead of atomics
    gi: bool = True
    view: str = "combined"
    exposure: float = 1.0  # radiance multiplier before the tone curve
    gi_intensity: float = 1.0  # artist scale of the indirect term (1 = physical)
    # Light volumes end where a VPL's irradiance falls below T·E_ref/N, E_ref being the
    # light's power spread over a disc of the scene's radius: all N volumes together cut at
    # most T·E_ref of irradiance at any point (docs/technique.md).
    splat_threshold: float = 0.03
    radius_scale: float = 1.0  # artist scale of every light volume's radius
    # d² in the VPL term is clamped at clamp_distance²; None = 2% of the scene's radius.
    clamp_distance: float | None = None

    def __post_init__(self) -> None:
        for f in fields(self):
            value = _normalised(f.name, getattr(self, f.name), f.type)
            object.__setattr__(self, f.name, value)
        self.validate()

    @classmethod
    def from_kwargs(cls, **kwargs) -> RenderSettings:
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(kwargs) - names)
        if unknown:
            raise InputError(
                f"unknown render setting(s) {', '.join(unknown)}; known: {', '.join(sorted(names))}"
            )
        return cls(**kwargs)

    def as_dict(self) -> dict:
        return asdict(self)

    def validate(self) -> None:
        self._check_sizes()
        self._check_choices()
        self._check_ism()
        for name in ("exposure", "radius_scale"):
            _in_range(name, getattr(self, name), *SCALE_RANGE)
        _in_range("gi_intensity", self.gi_intensity, 0.0, SCALE_RANGE[1])
        _in_range("splat_threshold", self.splat_threshold, 1e-12, SCALE_RANGE[1])  # 1e-12: uncut
        if self.clamp_distance is not None:
            _in_range("clamp_distance", self.clamp_distance, 1e-6, MAX_DISTANCE)

    def _check_sizes(self) -> None:
        for name in ("width", "height", "rsm_size"):
            _whole(name, getattr(self, name), 1)
        _whole("vpls", self.vpls, 1, MAX_VPLS)
        _whole("seed", self.seed, 0, MAX_SEED)
        grid = math.isqrt(self.vpls)
        if grid * grid != self.vpls:
            lo, hi = grid * grid, (grid + 1) ** 2
            raise InputError(
                f"--vpls: {self.vpls} is not a perfect square (the VPLs form a "
                f"√N×√N grid); use {lo} or {hi}"
            )
        if grid > self.rsm_size:
            raise InputError(f"--vpls: a {grid}×{grid} grid needs --rsm-size of at least {grid}")
        if self.indirect_scale not in INDIRECT_SCALES:
            raise InputError(f"--indirect-scale: {self.indirect_scale!r} must be 1 or 0.5")
        k = _whole("interleave", self.interleave, 1, 8)
        if self.indirect == "interleaved" and grid % k:
            better = ((grid // k + 1) * k) ** 2
            raise InputError(
                f"--interleave: {k} must divide the VPL grid's side {grid} "
                f"(--vpls {self.vpls}); try --vpls {better}"
            )

    def _check_choices(self) -> None:
        for name, choices in (
            ("indirect", INDIRECT_MODES),
            ("vpl_sampling", VPL_SAMPLERS),
            ("visibility", VISIBILITIES),
            ("ism_splat", ISM_SPLATS),
            ("view", VIEWS),
        ):
            value = getattr(self, name)
            if value not in choices:
                raise InputError(
                    f"--{_flag(name)}: unknown '{value}'; choose one of {', '.join(choices)}"
                )
        if not isinstance(self.gi, bool):
            raise InputError(f"gi: {self.gi!r} must be True or False")
        if self.vpl_sampling == "importance" and self.rsm_size & (self.rsm_size - 1):
            raise InputError(
                f"--rsm-size: importance sampling needs a power of two, not {self.rsm_size}"
            )
        if self.view == "ism" and self.visibility != "ism":
            raise InputError("--view: 'ism' shows the imperfect shadow maps; add --visibility ism")

    def _check_ism(self) -> None:
        _whole("ism_points", self.ism_points, 64, 1 << 22)
        if self.ism_size not in ISM_SIZES:
            raise InputError(
                f"--ism-size: {self.ism_size!r} must be one of {', '.join(map(str, ISM_SIZES))}"
            )


def _flag(name: str) -> str:
    return name.replace("_", "-")


def _normalised(name: str, value, kind: str):
    """numpy scalars (np.int64(32), np.float32(1)) become the Python int or float."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return value
    if "int" in kind and isinstance(value, numbers.Integral):
        return int(value)
    if "float" in kind and isinstance(value, numbers.Real):
        return float(value)
    if kind == "bool" and type(value).__name__ == "bool_":  # np.bool_
        return bool(value)
    return value


def _whole(name: str, v, lo: int, hi: int | None = None) -> int:
    ok = isinstance(v, int) and not isinstance(v, bool) and v >= lo and (hi is None or v <= hi)
    if not ok:
        upto = f" and <= {hi}" if hi is not None else ""
        raise InputError(f"--{_flag(name)}: {v!r} must be a whole number >= {lo}{upto}")
    return v


def _in_range(name: str, v, lo: float, hi: float) -> None:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise InputError(f"--{_flag(name)}: {v!r} must be a finite number")
    if not lo <= v <= hi:
        raise InputError(f"--{_flag(name)}: {v!r} must be from {lo:g} to {hi:g}")
