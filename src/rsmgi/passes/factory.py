"""The factory: the only code that reads technique choices. It plans a frame as a list of
stages from a BuildConfig (no GL needed: `rsmgi graph` draws the plan), checks that every
input has a producer, and builds the stages. Each variant is its own stage class.
"""

from __future__ import annotations

import dataclasses
import math

import moderngl

from ..errors import InputError
from ..lights import KINDS
from ..lights.point import ParaboloidPoint
from ..scene import PointLight
from ..settings import BuildConfig
from .albedo import budget_capacity
from .bounce import Bounce
from .compact import Compact
from .compose import CombinedView, Compose, IndirectView, NoIndirect
from .direct import DirectStage
from .gather import (
    InterleavedGather,
    InterleaveFilter,
    InterleaveFilterPair,
    InterleaveFilterUpsample,
    TiledGather,
)
from .gbuffer import GBufferStage
from .glossy import GlossyDeltaGather, GlossyDiffuseGather, GlossyGather
from .ism import IsmStage, RasterIsmStage
from .nearfield import PATTERN, NearField, RsmNearField
from .resample import Downsample, Upsample, UpsamplePair
from .rsm import ComputeRsmStage, RsmStage
from .splat import QuadSplat, SphereSplat
from .stage import FRAME_INPUTS, Output, Stage, StageSpec, color, data, gray, normal, radiance
from .visibility import ComputeVisibility, HardwareVisibility
from .vpl import AutoVpls, GridVpls, ImportanceVpls, JitterVpls
from .vpl_view import VplOverlay

VPL_SAMPLERS = {
    "auto": AutoVpls,
    "grid": GridVpls,
    "jitter": JitterVpls,
    "importance": ImportanceVpls,
}
INDIRECT = {
    "tiled": TiledGather,
    "interleaved": InterleavedGather,
    "splat": SphereSplat,
    "splat-gs": QuadSplat,
}
ISM_SPLATS = {"compute": IsmStage, "raster": RasterIsmStage}
# The camera's G-buffer paths: name → (gbuffer, raster) settings and stage. "auto" is
# resolved by the Renderer (passes/autotune.py) before it plans; a plan without a GPU
# (`rsmgi graph`) shows the first path that the settings leave.
GBUFFER_PATHS = {
    "full": (("full", "hw"), GBufferStage),
    "visibility": (("visibility", "hw"), HardwareVisibility),
    "compute": (("visibility", "compute"), ComputeVisibility),
}

POINT_RSMS = {"cube": {}, "paraboloid": {PointLight: ParaboloidPoint()}}


def gbuffer_paths(config: BuildConfig) -> list[str]:
    """The G-buffer paths that the settings leave open ("auto" leaves every value open)."""
    paths = [
        name
        for name, ((g, r), _) in GBUFFER_PATHS.items()
        if config.gbuffer in ("auto", g) and config.raster in ("auto", r)
    ]
    if not paths:
        raise InputError(
            f"--raster {config.raster} cannot make --gbuffer {config.gbuffer}: the compute "
            "rasterizer makes a visibility buffer; use --gbuffer visibility or auto with it"
        )
    return paths


def _gbuffer_stage(config: BuildConfig) -> type[Stage]:
    return GBUFFER_PATHS[gbuffer_paths(config)[0]][1]


def _rsm_stage(config: BuildConfig) -> type[Stage]:
    """The RSM follows the camera's rasterizer: where compute rasterizes the G-buffer
    faster, it rasterizes the RSM too; the paraboloid point light's own projection is
    the hardware's alone."""
    compute = GBUFFER_PATHS[gbuffer_paths(config)[0]][0][1] == "compute"
    return ComputeRsmStage if compute and config.point_rsm == "cube" else RsmStage


def glossy(config: BuildConfig) -> bool:
    """Whether glTF materials are shaded glossy ("auto" plans as on: correct for any scene;
    `resolve` turns it off for a scene without glTF materials)."""
    return config.glossy != "off"


def resolve(ctx: moderngl.Context, config: BuildConfig, scene=None) -> BuildConfig:
    """The config with its `auto` choices made for this GPU (passes/autotune.py) and, for
    --glossy, for `scene` where it is given."""
    if config.glossy == "auto" and scene is not None:
        on = any(m.material.glossy for m in scene.meshes)
        config = dataclasses.replace(config, glossy="on" if on else "off")
    paths = gbuffer_paths(config)
    if len(paths) > 1:
        from .autotune import choose

        paths = [choose(ctx, paths)]
    gbuffer, raster = GBUFFER_PATHS[paths[0]][0]
    compact = config.compact
    if compact == "auto":
        from .autotune import choose_compact

        compact = choose_compact(ctx) if _compact_applies(config) else "off"
    return dataclasses.replace(config, gbuffer=gbuffer, raster=raster, compact=compact)


def _compact_applies(config: BuildConfig) -> bool:
    """Only the interleaved gather and its filter at full resolution read the compact
    G-buffer (the half-resolution one is point-sampled off the pixels' centres, whose rays
    it lacks). With glossy shading only the filter does: the one-pass glossy gather needs
    the albedo and lobe of the full G-buffer. With --glossy-scale 0.5 neither does."""
    return _interleaved(config) and config.indirect_scale == 1 and not _split(config)


def _glossy_scale_applies(config: BuildConfig) -> bool:
    """Where --glossy-scale is read: glossy shading, the interleaved gather, full resolution."""
    return glossy(config) and _interleaved(config) and config.indirect_scale == 1


def _split(config: BuildConfig) -> bool:
    """--glossy-scale 0.5: the glossy part at half resolution beside the diffuse interleaved
    gather at full (_half_glossy_stages). The stages there tell glossy receivers from
    Lambertian ones by the G-buffer's roughness, which the compact G-buffer lacks."""
    return _glossy_scale_applies(config) and config.glossy_scale < 1


def _interleaved(config: BuildConfig) -> bool:
    return config.indirect == "interleaved" and config.interleave > 1


def unused_settings(config: BuildConfig) -> set[str]:
    """The settings that this config's stages never read (a UI hides their widgets)."""
    unused = set()
    if config.indirect != "interleaved":
        unused |= {"interleave", "compact"}
    if not config.indirect.startswith("splat"):
        unused |= {"splat_threshold", "radius_scale"}
    if config.visibility != "ism":
        unused |= {"ism_quality", "ism_size", "ism_points", "ism_splat", "ism_triangles",
                   "ism_exact"}  # fmt: skip
    elif config.ism_triangles == 0 or config.ism_splat == "raster":
        unused.add("ism_exact")  # no exact triangles to cast
    if not _glossy_scale_applies(config):
        unused.add("glossy_scale")
    if _split(config):  # its stages need the roughness, which the compact G-buffer lacks
        unused.add("compact")
    return unused


def light_kinds(config: BuildConfig) -> dict:
    """Light class → kind where the config replaces the default kind (rsmgi.lights)."""
    return POINT_RSMS[config.point_rsm]


def _programs(config: BuildConfig) -> tuple:
    """Every light kind the stages compile a program for."""
    return tuple({**KINDS, **light_kinds(config)}.values())


def _rsm_flux_scale(f) -> float:
    return f["lights"].flux_display_scale()


def _per_diameter(f) -> float:
    return 1.0 / (2.0 * f.sphere[1])


def _per_radius(f) -> float:
    return 1.0 / f.sphere[1]


# Every resource a frame can hold, with how it is shown as a view.
CATALOGUE: dict[str, Output] = {
    o.name: o
    for o in (
        data("rsm", "the RSM atlas: every view of every light as a tile"),
        gray("rsm-position", "RSM world positions (signed, per scene radius)", _per_radius),
        normal("rsm-normal", "RSM normals"),
        color(
            "rsm-flux",
            "RSM texel flux, per the brightest light's on-axis texel",
            _rsm_flux_scale,
            scaled=True,
        ),
        data("gbuffer", "the G-buffer"),
        gray("position", "G-buffer world positions (signed, per scene radius)", _per_radius),
        normal("normal", "G-buffer normals"),
        color("albedo", "G-buffer albedo"),
        radiance("direct", "direct radiance of every light, shadowed"),
        data("vpls", "the VPL buffer"),
        *(data(f"vpls-{g}", f"the VPLs of the first {g} generations") for g in (1, 2, 3)),
        *(data(f"ism-{g}", f"the shadow maps of vpls-{g}") for g in (1, 2, 3)),
        *(gray(f"ism-maps-{g}", f"the shadow maps of vpls-{g}", _per_diameter) for g in (1, 2, 3)),
        data("ism", "the imperfect shadow maps and their lookup parameters"),
        gray(
            "ism-maps",
            "imperfect shadow maps: distance per scene diameter, blue = nothing",
            _per_diameter,
        ),
        data("gbuffer-half", "the G-buffer at half resolution"),
        data("gbuffer-compact", "ray distance and packed normal, de-interleaved (compact.glsl)"),
        color(
            "irradiance-far",
            "the VPLs' irradiance, each clamped at its disc, before the near field (W/m²; "
            "demodulated at glossy pixels, as irradiance)",
            scaled=True,
        ),
        color(
            "irradiance-raw",
            "interleaved irradiance before the filter (W/m²; as irradiance)",
            scaled=True,
        ),
        color(
            "irradiance-half",
            "indirect irradiance at half resolution (W/m²; as irradiance)",
            scaled=True,
        ),
        color(
            "irradiance",
            "indirect irradiance (W/m²); with --glossy and a gather, glossy receivers' is "
            "demodulated by the base colour (docs/technique.md)",
            scaled=True,
        ),
        data("glossy-delta-raw", "--glossy-scale 0.5's irradiance at half resolution, interleaved"),
        data(
            "glossy-delta-half",
            "--glossy-scale 0.5's irradiance at half resolution: glossy receivers' all, and "
            "what glossy VPLs change at Lambertian ones (the filter upsamples and adds it)",
        ),
        radiance("glossy-raw", "glossy before the filter", scaled=True),
        radiance("glossy-half", "glossy at half resolution", scaled=True),
        radiance(
            "glossy",
            "the glossy part of the indirect radiance: what glossy receivers and VPLs add to "
            "albedo/π · irradiance (signed with the splats; with a gather the part that does "
            "not depend on the base colour)",
            scaled=True,
        ),
        radiance("combined", "direct + indirect radiance"),
        radiance("indirect", "indirect radiance: gi-intensity · albedo/π · irradiance"),
        Output("display", -1, about="the tone-mapped sRGB image of combined"),
        radiance("vpls-view", "combined with every VPL drawn as a small sphere"),
    )
}
# View names that differ from their resource: `--view vpls` shows the overlay.
VIEW_ALIASES = {"vpls": "vpls-view", "ism": "ism-maps"}
_ALIAS_OF = {target: name for name, target in VIEW_ALIASES.items()}
VIEWS = tuple(
    _ALIAS_OF.get(n, n)
    for n in ["combined", *(n for n, o in CATALOGUE.items() if o.viewable and n != "combined")]
)


class GraphError(RuntimeError):
    """A stage's input that no earlier stage produces (a bug in a plan, not bad input)."""


def _same(*names: str) -> dict[str, str]:
    """Roles named like the resources they bind to."""
    return {n: n for n in names}


def _spec(
    cls: type[Stage], name: str, inputs: dict[str, str], outputs: dict[str, str], **options
) -> StageSpec:
    unknown = [res for res in outputs.values() if res not in CATALOGUE]
    if unknown:  # a stage added to plan() before its resources' CATALOGUE entries
        raise GraphError(
            f"stage '{name}' makes {', '.join(map(repr, unknown))}, which CATALOGUE does not "
            "list: give each resource an entry (how it is shown as a view)"
        )
    return StageSpec(
        cls, name, inputs, {role: CATALOGUE[res] for role, res in outputs.items()}, options
    )


def plan(config: BuildConfig) -> tuple[list[StageSpec], list[StageSpec]]:
    """The frame's stages in order, and the view stages (run only when their view is read)."""
    w, h = config.width, config.height
    size = {"width": w, "height": h}
    rsm = {
        "rsm": "rsm",
        "rsm-position": "rsm-position",
        "rsm-normal": "rsm-normal",
        "rsm-flux": "rsm-flux",
    }
    gbuf = _same("gbuffer", "position", "normal", "albedo")
    frame = [
        _spec(
            _rsm_stage(config),
            "rsm",
            _same("scene", "geometry", "lights"),
            rsm,
            rsm_size=config.rsm_size,
            kinds=_programs(config),
            glossy=glossy(config),
        ),
        _spec(
            _gbuffer_stage(config), "gbuffer", _same("scene", "geometry", "camera"), gbuf, **size
        ),
    ]
    lit = _same("gbuffer", "rsm", "lights", *(("camera",) if glossy(config) else ()))
    lighting = {"kinds": _programs(config), "glossy": glossy(config), **size}
    direct = _spec(DirectStage, "direct", lit, {"direct": "direct"}, **lighting)
    views: list[StageSpec] = []
    if config.gi:
        frame += _indirect(config)
        views.append(
            _spec(
                VplOverlay,
                "vpls-view",
                _same("combined", "gbuffer", "vpls", "camera", "params"),
                {"view": "vpls-view"},
                **size,
            )
        )
    else:
        frame.append(_spec(NoIndirect, "indirect", {}, {"irradiance": "irradiance"}, **size))
    # Compose lights each pixel with the last light itself: the frame makes `direct` alone
    # only where a stage reads it (the screen-space near field), else as a view when read.
    in_frame = any("direct" in spec.inputs.values() for spec in frame)
    if in_frame:
        frame.insert(2, direct)
    else:
        views.append(direct)
    indirect = _same("irradiance", "gbuffer", "params", "lights")
    if config.gi and glossy(config):
        indirect["glossy"] = "glossy"
    compose = {**lit, **indirect, **({"direct": "direct"} if in_frame else {})}
    frame.append(_spec(Compose, "compose", compose, _same("display"), **lighting))
    # The radiance is a view (made when read): views that read it come after it.
    views.insert(0, _spec(CombinedView, "combined-view", compose, _same("combined"), **lighting))
    views.append(_spec(IndirectView, "indirect-view", indirect, _same("indirect"), **size))
    if config.visibility == "ism" and config.ism_exact == "cast":  # the lookups' variant
        frame, views = ([dataclasses.replace(s, ism_cast="ism" in s.inputs) for s in specs]
                        for specs in (frame, views))  # fmt: skip
    check(frame, views)
    return frame, views


def _indirect(config: BuildConfig) -> list[StageSpec]:
    mode = config.indirect
    interleaved = _interleaved(config)
    k = config.interleave if mode == "interleaved" else 1
    grid = math.isqrt(config.vpls)
    if mode == "interleaved" and grid % k:
        better = ((grid // k + 1) * k) ** 2
        raise InputError(
            f"--interleave: {k} must divide the VPL grid's side {grid} "
            f"(--vpls {config.vpls}); try --vpls {better}"
        )
    # The one route by which K reaches the sampler, the gather and the filter.
    stages = [
        _spec(
            VPL_SAMPLERS[config.vpl_sampling],
            "vpls",
            # With further bounces the generations share --vpls by power: the first's
            # share is the scene's albedo's.
            _same("rsm", "lights", "params", *(("scene",) if config.bounces > 1 else ())),
            {"vpls": "vpls" if config.bounces == 1 else "vpls-1"},
            count=config.vpls,
            k=k,
            glossy=glossy(config),
            bounces=config.bounces,
        )
    ]
    visibility = _generations(config, stages, k)
    w, h = config.width, config.height
    half = config.indirect_scale < 1
    gathers = INDIRECT[mode] in (TiledGather, InterleavedGather)
    target, iw, ih = "gbuffer", w, h
    if half:
        stages.append(
            _spec(
                Downsample,
                "downsample",
                {"gbuffer": "gbuffer"},
                {"gbuffer-half": "gbuffer-half"},
                width=w,
                height=h,
                albedo=glossy(config) and gathers,  # the glossy part follows the irradiance
                depth=not gathers,  # for the splats' depth test
            )
        )
        target, iw, ih = "gbuffer-half", (w + 1) // 2, (h + 1) // 2
    out = "irradiance-half" if half else "irradiance"
    inputs = {"gbuffer": target, "vpls": "vpls", **visibility}
    # The interleaved gather and its filter read 8 bytes a pixel, each subset's contiguous.
    packed = {}
    if config.compact == "on" and _compact_applies(config):
        stages.append(
            _spec(Compact, "compact", _same("gbuffer", "camera"),
                  _same("gbuffer-compact"), width=w, height=h, k=k)
        )  # fmt: skip
        packed = {"compact": "gbuffer-compact"}
        inputs.update(packed)
    cls = INDIRECT[mode]
    options = {"width": iw, "height": ih}
    outputs = {"irradiance": "irradiance-far"}
    if cls in (TiledGather, InterleavedGather):
        options["k"] = k
    if cls in (SphereSplat, QuadSplat):
        inputs["camera"] = "camera"
    # A gather makes the glossy part in its own pass (GlossyDiffuseGather), at its
    # resolution: one geometry term and shadow-map lookup a pair for both. With
    # --glossy-scale 0.5 the interleaved gather at full resolution is the diffuse one, and
    # the glossy part comes from half resolution (_half_glossy_stages), added in the filter.
    split = _split(config)
    one_pass = glossy(config) and gathers and not split
    if split:  # glossy receivers' light comes from half resolution
        options["skip_glossy"] = True
    glossy_out = "glossy-half" if half else "glossy"
    if one_pass:
        cls = GlossyDiffuseGather
        inputs = {"gbuffer": target, **_same("vpls", "camera"), **visibility}
        outputs["radiance"] = "glossy-raw" if k > 1 else glossy_out
    stages.append(_spec(cls, "indirect", inputs, outputs, **options))
    # The near field's taps are interleaved and filtered: with the VPLs' subsets when they
    # are interleaved, else alone, the filter adding the smooth VPL sum afterwards.
    near_inputs = {
        "gbuffer": target,
        "direct": "direct",
        **_same("vpls", "camera", "params", "lights"),
    }
    near_cls, near_options = NearField, {}
    if config.near_field == "rsm":
        near_cls, near_options = RsmNearField, {"kinds": _programs(config)}
        near_inputs = {"gbuffer": target, **_same("vpls", "params", "rsm", "lights")}
    filter_inputs = {"raw": "irradiance-raw", "gbuffer": target, "camera": "camera", **packed}
    if interleaved:
        near_inputs["far"] = "irradiance-far"
    else:
        filter_inputs["add"] = "irradiance-far"
    pattern = k if interleaved else PATTERN
    # The glossy radiance is interleaved with the same K at the irradiance's resolution:
    # then one filter takes both signals (the weights and the G-buffer's taps shared).
    fuse = glossy(config) and interleaved and (one_pass or not half) and not split
    filter_cls, filter_outputs = InterleaveFilter, {"irradiance": out}
    filter_options = {}
    if split:  # the filter upsamples the half-resolution glossy part and adds it
        stages += _half_glossy_stages(config, k, visibility)
        filter_cls, filter_outputs["radiance"] = InterleaveFilterUpsample, "glossy"
        filter_inputs.update(low="glossy-delta-half", low2="glossy-half", **_same("gbuffer-half"))
        filter_options["material_classes"] = True
    elif glossy(config) and not one_pass:
        stages += _glossy_stages(config, k, visibility, filtered=not fuse)
    if fuse:
        filter_cls, filter_inputs["raw2"] = InterleaveFilterPair, "glossy-raw"
        filter_outputs["radiance"] = glossy_out if one_pass else "glossy"
    stages += [
        _spec(
            near_cls,
            "nearfield",
            near_inputs,
            {"irradiance": "irradiance-raw"},
            width=iw,
            height=ih,
            k=pattern,
            **near_options,
        ),
        _spec(
            filter_cls,
            "filter",
            filter_inputs,
            filter_outputs,
            width=iw,
            height=ih,
            k=pattern,
            **filter_options,
        ),
    ]
    if half:
        up_cls, up_inputs, up_outputs = Upsample, {"low": out}, {"irradiance": "irradiance"}
        if one_pass:  # the glossy part at half resolution too, the same weights
            up_cls, up_inputs["low2"], up_outputs["radiance"] = UpsamplePair, glossy_out, "glossy"
        up_inputs.update(_same("gbuffer-half", "gbuffer", "camera"))
        stages.append(_spec(up_cls, "upsample", up_inputs, up_outputs, width=w, height=h))
    return stages


def _half_glossy_stages(config: BuildConfig, k: int, visibility: dict) -> list[StageSpec]:
    """The glossy part at half resolution beside the diffuse gather at full
    (--glossy-scale 0.5): the G-buffer halved (a glossy pixel of each block where it has
    one), the pairs with a glossy end gathered there (GlossyDeltaGather: glossy receivers'
    whole VPL light, and at Lambertian ones the glossy radiance and what their glossy
    VPLs change in the irradiance, all demodulated) and filtered together, glossy and
    Lambertian receivers apart. The full-resolution filter upsamples both (the factory's
    InterleaveFilterUpsample)."""
    w, h = config.width, config.height
    half = {"width": (w + 1) // 2, "height": (h + 1) // 2}
    low = {"gbuffer": "gbuffer-half", "camera": "camera"}
    return [
        _spec(Downsample, "downsample", {"gbuffer": "gbuffer"}, _same("gbuffer-half"),
              width=w, height=h, albedo=True, depth=False, prefer_glossy=True),
        _spec(GlossyDeltaGather, "glossy", {**low, "vpls": "vpls", **visibility},
              {"irradiance": "glossy-delta-raw", "radiance": "glossy-raw"}, k=k, **half),
        _spec(InterleaveFilterPair, "glossy-filter",
              {"raw": "glossy-delta-raw", "raw2": "glossy-raw", **low},
              {"irradiance": "glossy-delta-half", "radiance": "glossy-half"}, k=k,
              material_classes=True, **half),
    ]  # fmt: skip


def _glossy_stages(
    config: BuildConfig, k: int, visibility: dict, filtered: bool
) -> list[StageSpec]:
    """The glossy part in a pass of its own, at full resolution (with the splats: a gather
    makes it in its own pass, GlossyDiffuseGather), interleaved with the VPLs' subsets and,
    where they are (K > 1), filtered: by its own filter, or with `filtered` False by the
    irradiance's (InterleaveFilterPair)."""
    size = {"width": config.width, "height": config.height}
    k = k if _interleaved(config) else 1
    inputs = {**_same("gbuffer", "vpls", "camera"), **visibility}
    out = "glossy-raw" if k > 1 else "glossy"
    stages = [_spec(GlossyGather, "glossy", inputs, {"radiance": out}, k=k, **size)]
    if k > 1 and filtered:
        stages.append(
            _spec(
                InterleaveFilter,
                "glossy-filter",
                {"raw": "glossy-raw", **_same("gbuffer", "camera")},
                {"irradiance": "glossy"},
                k=k,
                **size,
            )
        )
    return stages


def _ism(config: BuildConfig, vpls: str, suffix: str, count: int, g: int = 1) -> StageSpec:
    """The shadow maps of `vpls` (generations 1..g): those of generations 1..g-1 are the
    previous build's (ism-{g-1}), copied."""
    inputs = {"scene": "scene", "vpls": vpls}
    if g > 1:
        inputs["previous"] = f"ism-{g - 1}"
    return _spec(
        ISM_SPLATS[config.ism_splat],
        "ism" + suffix,
        inputs,
        {"ism": "ism" + suffix, "ism-maps": "ism-maps" + suffix},
        vpl_count=count,
        points=config.ism_points,
        map_size=config.ism_size,
        quality=config.ism_quality,
        triangles=config.ism_triangles,
        cast_exact=config.ism_exact == "cast",
    )


def _generations(config: BuildConfig, stages: list[StageSpec], k: int) -> dict[str, str]:
    """After the sampler (which made vpls, or vpls-1 with further bounces): each further
    bounce's stage, each generation's shadow maps before the next is made from its light,
    and the visibility input of the indirect stage."""
    ism = config.visibility == "ism"
    # The generations share the budget: a frame's VPLs, of any generations, fit this.
    most = budget_capacity(config.vpls, config.bounces, k * k)
    for g in range(1, config.bounces):
        if ism:
            stages.append(_ism(config, f"vpls-{g}", f"-{g}", most, g))
        last = g == config.bounces - 1
        inputs = {"scene": "scene", "vpls": f"vpls-{g}", "params": "params"}
        if ism:
            inputs["ism"] = f"ism-{g}"
        out = "vpls" if last else f"vpls-{g + 1}"
        stages.append(
            _spec(Bounce, f"bounce-{g + 1}", inputs, {"vpls": out}, first=config.vpls, k=k)
        )
    if not ism:
        return {}
    stages.append(_ism(config, "vpls", "", most, config.bounces))
    return {"ism": "ism"}


def check(frame: list[StageSpec], views: list[StageSpec]) -> None:
    """Every input has a producer before it; every stage gets exactly its roles."""
    available = set(FRAME_INPUTS)
    for spec in [*frame, *views]:
        cls = spec.cls
        roles = set(spec.inputs)
        if not set(cls.needs) <= roles <= set(cls.needs) | set(cls.may_need):
            raise GraphError(
                f"stage '{spec.name}' ({cls.__name__}) takes {sorted(cls.needs)} "
                f"(optional {sorted(cls.may_need)}), not {sorted(roles)}"
            )
        if set(spec.outputs) != set(cls.makes):
            raise GraphError(f"stage '{spec.name}' ({cls.__name__}) makes {sorted(cls.makes)}")
        for role, resource in spec.inputs.items():
            if resource not in available:
                raise GraphError(
                    f"stage '{spec.name}' ({cls.__name__}) needs '{resource}' as its {role}, "
                    "which no earlier stage produces"
                )
        # A view stage's output is there for the views after it (Renderer makes a view's
        # inputs first), never for the frame's stages, all checked before any view.
        available |= {o.name for o in spec.outputs.values()}


def available_views(frame: list[StageSpec], views: list[StageSpec]) -> list[str]:
    """The views of a plan: each texture its frame stages make, and its view stages'."""
    made = [o.name for spec in [*frame, *views] for o in spec.outputs.values() if o.viewable]
    return [_ALIAS_OF.get(name, name) for name in made]


def build(ctx: moderngl.Context, specs: list[StageSpec]) -> list[Stage]:
    return [spec.cls(ctx, spec, **spec.options) for spec in specs]


def mermaid(frame: list[StageSpec], views: list[StageSpec] = ()) -> str:
    """The plan as a Mermaid flowchart: stages are boxes, resources label the edges."""
    lines = ["flowchart TD"]
    producer = {name: "frame" for name in FRAME_INPUTS}
    lines.append('    frame(["scene, camera, lights, params"])')
    for i, spec in enumerate([*frame, *views]):
        node = f"s{i}"
        dashed = spec in views
        label = f"{spec.name}<br/><small>{spec.cls.__name__}</small>"
        lines.append(f'    {node}{"[/" if dashed else "["}"{label}"{"/]" if dashed else "]"}')
        for resource in spec.inputs.values():
            source = producer[resource]
            if source != "frame" or resource in ("scene", "lights", "camera"):
                lines.append(f"    {source} -->|{resource}| {node}")
        for o in spec.outputs.values():
            producer[o.name] = node
    return "\n".join(lines)
