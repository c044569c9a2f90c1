"""Render settings, checked once, with messages that name the parameter to fix."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

from .errors import InputError

INDIRECT_MODES = ("tiled", "interleaved", "splat", "splat-gs")
VPL_SAMPLERS = ("grid", "importance", "jitter")
INDIRECT_SCALES = (1.0, 0.5)
VISIBILITIES = ("none", "ism")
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


@dataclass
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

    @classmethod
    def from_kwargs(cls, **kwargs) -> RenderSettings:
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(kwargs) - names)
        if unknown:
            raise InputError(
                f"unknown render setting(s) {', '.join(unknown)}; known: {', '.join(sorted(names))}"
            )
        s = cls(**kwargs)
        s.validate()
        return s

    def as_dict(self) -> dict:
        return asdict(self)

    def validate(self) -> None:
        for name in ("width", "height", "vpls", "rsm_size"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v <= 0:
                raise InputError(f"--{_flag(name)}: {v!r} must be a whole number > 0")
        grid = math.isqrt(self.vpls)
        if grid * grid != self.vpls:
            lo, hi = grid * grid, (grid + 1) ** 2
            raise InputError(
                f"--vpls: {self.vpls} is not a perfect square (the VPLs form a "
                f"√N×√N grid); use {lo} or {hi}"
            )
        if grid > self.rsm_size:
            raise InputError(f"--vpls: a {grid}×{grid} grid needs --rsm-size of at least {grid}")
        if self.vpl_sampling not in VPL_SAMPLERS:
            raise InputError(
                f"--vpl-sampling: unknown sampler '{self.vpl_sampling}'; "
                f"choose one of {', '.join(VPL_SAMPLERS)}"
            )
        if self.vpl_sampling == "importance" and self.rsm_size & (self.rsm_size - 1):
            raise InputError(
                f"--rsm-size: importance sampling needs a power of two, not {self.rsm_size}"
            )
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise InputError(f"--seed: {self.seed!r} must be a whole number >= 0")
        if self.indirect_scale not in INDIRECT_SCALES:
            raise InputError(f"--indirect-scale: {self.indirect_scale!r} must be 1 or 0.5")
        k = self.interleave
        if isinstance(k, bool) or not isinstance(k, int) or not 1 <= k <= 8:
            raise InputError(f"--interleave: {k!r} must be a whole number from 1 to 8")
        if self.indirect == "interleaved" and grid % k:
            better = ((grid // k + 1) * k) ** 2
            raise InputError(
                f"--interleave: {k} must divide the VPL grid's side {grid} "
                f"(--vpls {self.vpls}); try --vpls {better}"
            )
        if self.visibility not in VISIBILITIES:
            raise InputError(
                f"--visibility: unknown '{self.visibility}'; "
                f"choose one of {', '.join(VISIBILITIES)}"
            )
        p = self.ism_points
        if isinstance(p, bool) or not isinstance(p, int) or not 64 <= p <= 1 << 22:
            raise InputError(f"--ism-points: {p!r} must be a whole number from 64 to 4194304")
        m = self.ism_size
        if isinstance(m, bool) or not isinstance(m, int) or m not in (8, 16, 32, 64, 128):
            raise InputError(f"--ism-size: {m!r} must be one of 8, 16, 32, 64, 128")
        if self.ism_splat not in ("compute", "raster"):
            raise InputError(f"--ism-splat: unknown '{self.ism_splat}'; choose compute or raster")
        if self.view == "ism" and self.visibility != "ism":
            raise InputError("--view: 'ism' shows the imperfect shadow maps; add --visibility ism")
        if self.indirect not in INDIRECT_MODES:
            raise InputError(
                f"--indirect: unknown mode '{self.indirect}'; "
                f"choose one of {', '.join(INDIRECT_MODES)}"
            )
        if self.view not in VIEWS:
            raise InputError(
                f"--view: unknown view '{self.view}'; choose one of {', '.join(VIEWS)}"
            )
        for name in ("exposure", "splat_threshold", "radius_scale"):
            _positive(name, getattr(self, name))
        _non_negative("gi_intensity", self.gi_intensity)
        if self.clamp_distance is not None:
            _positive("clamp_distance", self.clamp_distance)


def _flag(name: str) -> str:
    return name.replace("_", "-")


def _number(name: str, v) -> float:
    if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v):
        raise InputError(f"--{_flag(name)}: {v!r} must be a finite number")
    return float(v)


def _positive(name: str, v) -> None:
    if _number(name, v) <= 0:
        raise InputError(f"--{_flag(name)}: {v!r} must be > 0")


def _non_negative(name: str, v) -> None:
    if _number(name, v) < 0:
        raise InputError(f"--{_flag(name)}: {v!r} must be >= 0")
