"""Stages: one step of a frame with named inputs and outputs.

A stage reads its inputs from the frame's table of named resources (`FrameState`) and
writes its outputs there; the factory (factory.py) builds the list once and checks that
every input has a producer. A stage is built for one BuildConfig and owns the GPU objects
it creates; `execute` compiles nothing and allocates nothing per frame. A few objects are
made lazily on a stage's first frame and then kept: the RSM atlas grows once for more
light views, the splat and overlay framebuffers attach the frame's depth texture.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..settings import FrameParams
from .defines import PRESENT_COLOR, PRESENT_GRAY, PRESENT_NORMAL, PRESENT_RADIANCE


def _exposure(f: FrameState) -> float:
    return f.params.exposure


def _one(f: FrameState) -> float:
    return 1.0


# The largest VPL disc radius, per scene radius: the near-field pass searches this far.
CLAMP_CAP = 0.1


def in_power_units(f: FrameState) -> float:
    """What a power-scaled texture's texels are multiplied by to read in watts: the RSM's
    flux and the indirect signals are stored times the frame's power scale
    (lights/base.py LightsSetup.power_scale)."""
    return 1.0 / f["lights"].power_scale


@dataclass(frozen=True)
class Output:
    """A named output and how to show it as a view: the present shader's mode and a scale
    taken from the frame (exposure for radiance, 1 for albedo and normals, ...). `unit`:
    what its texels are multiplied by when read or shown (in_power_units for the
    power-scaled ones)."""

    name: str
    mode: int = PRESENT_RADIANCE
    scale: Callable[[FrameState], float] = _exposure
    about: str = ""
    unit: Callable[[FrameState], float] = _one

    @property
    def viewable(self) -> bool:
        return self.mode >= 0


def radiance(name: str, about: str, scaled: bool = False) -> Output:
    """`scaled`: stored in the frame's power units (in_power_units)."""
    return Output(name, PRESENT_RADIANCE, _exposure, about, in_power_units if scaled else _one)


def color(
    name: str, about: str, scale: Callable[[FrameState], float] = _one, scaled: bool = False
) -> Output:
    return Output(name, PRESENT_COLOR, scale, about, in_power_units if scaled else _one)


def normal(name: str, about: str) -> Output:
    return Output(name, PRESENT_NORMAL, _one, about)


def gray(name: str, about: str, scale: Callable[[FrameState], float] = _one) -> Output:
    return Output(name, PRESENT_GRAY, scale, about)


def data(name: str, about: str) -> Output:
    """A buffer or CPU object: not shown directly."""
    return Output(name, -1, _one, about)


# What every frame starts with, produced by the renderer from the scene (CPU only).
FRAME_INPUTS = ("scene", "geometry", "camera", "lights", "params")


@dataclass
class FrameState:
    """One frame's table of named resources, and the per-frame values stages share.
    `f["name"]` or, for names without dashes, `f.name`."""

    params: FrameParams
    sphere: tuple[np.ndarray, float]
    resources: dict[str, Any] = field(default_factory=dict)

    def __getitem__(self, name: str) -> Any:
        return self.resources[name]

    def __setitem__(self, name: str, value: Any) -> None:
        self.resources[name] = value

    def __contains__(self, name: str) -> bool:
        return name in self.resources

    def __getattr__(self, name: str) -> Any:
        resources = self.__dict__.get("resources", {})
        if name in resources:
            return resources[name]
        raise AttributeError(f"this frame has no resource {name!r}")

    @property
    def clamp2(self) -> float:
        """The global VPL distance clamp², or 0: each VPL's own disc (vpl.glsl)."""
        d = self.params.clamp_distance
        return 0.0 if d is None else d * d

    @property
    def clamp_cap2(self) -> float:
        """The largest VPL disc radius², (CLAMP_CAP · scene radius)²."""
        return (CLAMP_CAP * self.sphere[1]) ** 2


@dataclass(frozen=True)
class StageSpec:
    """A stage as the factory plans it, before any GL object exists: its class, its name
    (for timings and the graph), its inputs and outputs by role (the stage's own word for
    them) → resource name (the graph's word), and its constructor options."""

    cls: type[Stage]
    name: str
    inputs: dict[str, str]
    outputs: dict[str, Output]
    options: dict = field(default_factory=dict)
    # --ism-exact cast: the stage's ISM lookups ray cast exact texels (ism_lookup.glsl),
    # compiled in only where they do (the code costs a gather without them 0.3 ms on the
    # H200, docs/benchmarks.md)
    ism_cast: bool = False


class Stage:
    """One step of the frame. Subclasses declare the roles they read (`needs`, and
    `may_need` for optional ones) and write (`makes`), and implement `execute`; the
    factory maps each role to a resource name."""

    needs: tuple[str, ...] = ()
    may_need: tuple[str, ...] = ()
    makes: tuple[str, ...] = ()

    def __init__(self, ctx, spec: StageSpec) -> None:
        self.ctx = ctx
        self.spec = spec
        self.name = spec.name

    def has(self, role: str) -> bool:
        return role in self.spec.inputs

    def ism_defines(self) -> dict[str, int]:
        """The defines of a program that looks up the `ism` input if the stage has one."""
        ism = self.has("ism")
        return {"ISM": int(ism), "ISM_CAST": int(ism and self.spec.ism_cast)}

    def get(self, f: FrameState, role: str) -> Any:
        return f[self.spec.inputs[role]]

    def put(self, f: FrameState, role: str, value: Any) -> None:
        f[self.spec.outputs[role].name] = value

    def execute(self, f: FrameState) -> None:
        raise NotImplementedError

    # A stage whose work is a chain of dispatches, each needing the one before, may also
    # offer it as `steps`: a generator that issues one link at a time and yields the
    # glMemoryBarrier bits that must separate it from its next. The frame then runs two
    # neighbouring stages that have steps, the second reading nothing the first makes,
    # link by link together (run_interleaved): one barrier serves both, and the smaller
    # stage's dispatches run beside the larger one's instead of after them. A link binds
    # everything its dispatches read, since the other stage's link comes between. Pairing
    # sees only the named resources: two stages with steps must share no GPU object (a
    # rasterizer, a texture one writes) that the graph does not name.
    steps: Callable[[FrameState], Iterator[int]] | None = None

    def __repr__(self) -> str:
        ins = ", ".join(self.spec.inputs.values())
        outs = ", ".join(o.name for o in self.spec.outputs.values())
        return f"{type(self).__name__}({ins} -> {outs})"


def run_steps(ctx, steps: Iterator[int]) -> None:
    """A stage's steps alone: each link, then its barrier."""
    for bits in steps:
        ctx.memory_barrier(bits)


class Stepped:
    """Mixed in before a Stage whose work is its `steps`: `execute` runs them alone."""

    def execute(self, f: FrameState) -> None:
        run_steps(self.ctx, self.steps(f))


def run_interleaved(ctx, first: Iterator[int], second: Iterator[int]) -> None:
    """Two stages' steps link by link: a link of each, then one barrier with both links'
    bits; when one stage is done, the other's remaining links alone."""
    chains = [first, second]
    while chains:
        bits = 0
        for chain in list(chains):
            b = next(chain, None)
            if b is None:
                chains.remove(chain)
            else:
                bits |= b
        if bits:
            ctx.memory_barrier(bits)


def independent(first: Stage, second: Stage) -> bool:
    """Whether `second` can run beside `first`: both have steps and `second` reads
    nothing `first` makes."""
    if first.steps is None or second.steps is None:
        return False
    made = {o.name for o in first.spec.outputs.values()}
    return not made & set(second.spec.inputs.values())
