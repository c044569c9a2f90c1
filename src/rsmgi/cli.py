"""Command line: `rsmgi render | scenes | info | bench`.

Bad input prints one line naming the parameter and exits with code 2, leaving no file.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from dataclasses import fields
from pathlib import Path

import numpy as np
from PIL import Image, ImageDraw, ImageFont

from . import __version__
from .errors import ContextError, InputError
from .gpu import create_context, describe
from .image_io import check_text_output, check_writable, write_exr, write_png, write_text
from .passes.factory import VIEWS
from .pipeline import Renderer
from .reference.export import BOUNCE_NAMES
from .scene import SCENES, load
from .settings import BuildConfig, FrameParams, RenderSettings, base_type, flag
from .viewer import DEFAULT_SIZE

EXIT_BAD_INPUT = 2


class _Parser(argparse.ArgumentParser):
    def __init__(self, *args, **kwargs) -> None:
        # No abbreviated flags: `--wid 20` must not lose silently to a scene file's width.
        kwargs.setdefault("allow_abbrev", False)
        super().__init__(*args, **kwargs)

    def error(self, message: str):  # one line, exit 2, like every other bad input
        raise InputError(message)


class _Help(argparse.ArgumentDefaultsHelpFormatter):
    """Every default in the help, except where there is none to show."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        flag_off = isinstance(action, argparse._StoreFalseAction)  # --no-gi: no "True"
        if action.default in (None, False, argparse.SUPPRESS) or action.required or flag_off:
            return action.help
        return super()._get_help_string(action)


def _add_settings(p: argparse.ArgumentParser, cls: type, defaults: dict | None = None) -> None:
    """One flag per field of BuildConfig or FrameParams, from its declaration."""
    for f in fields(cls):
        meta, name = f.metadata, flag(f.name)
        default = (defaults or {}).get(f.name, f.default)
        if f.type == "bool":  # every bool setting defaults to on: the flag turns it off
            p.add_argument(
                name.replace("--", "--no-"), dest=f.name, action="store_false", help=meta["help"]
            )
            continue
        base = base_type(f)
        kind = int if base == "int" else float if base.startswith("float") else str
        p.add_argument(name, type=kind, default=default, choices=meta["choices"], help=meta["help"])


def _add_scene_args(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "model", nargs="?", default=None, metavar="SCENE",
        help="a model file (.gltf, .glb, .obj) or built-in scene; overrides --scene",
    )  # fmt: skip
    p.add_argument(
        "--scene", default="spheres",
        help=f"built-in scene ({', '.join(SCENES)}) or model file",
    )  # fmt: skip
    p.add_argument(
        "--allow-missing-textures", action="store_true",
        help="a texture file that is missing: warn and use the material's factor",
    )  # fmt: skip


def _label(args: argparse.Namespace) -> str:
    """The scene's name for reports: a built-in's name or a file's stem."""
    name = args.model or args.scene
    return Path(name).stem if Path(name).suffix else name


def _scene_file(args: argparse.Namespace):
    """The scene file named on the command line (read once per command), or None."""
    name = args.model or args.scene
    if Path(name).suffix.lower() != ".toml":
        return None
    if getattr(args, "_scene_file", None) is None:
        from .scene.formats.toml_scene import load_scene_file

        args._scene_file = load_scene_file(name, args.allow_missing_textures)
    return args._scene_file


def _scene(args: argparse.Namespace):
    time = getattr(args, "time", None)
    sf = _scene_file(args)
    if time is not None and sf is None:
        raise InputError("--time: only a scene file (.toml) has a timeline")
    if time is not None and not math.isfinite(time):
        raise InputError(f"--time: {time} must be a finite number of seconds")
    if sf is not None:
        return sf.scene_at(sf.start if time is None else time)
    return load(args.model or args.scene, args.allow_missing_textures)


def _file_settings(args: argparse.Namespace) -> dict:
    """A scene file's [render] table: flags typed on the command line win over it."""
    sf = _scene_file(args)
    if sf is None:
        return {}
    typed = {a.split("=")[0] for a in getattr(args, "argv", []) if a.startswith("--")}
    return {
        k: v
        for k, v in sf.render.items()
        if flag(k) not in typed and flag(k).replace("--", "--no-") not in typed
    }


def _add_render_args(p: argparse.ArgumentParser, defaults: dict | None = None) -> None:
    _add_scene_args(p)
    _add_settings(p, BuildConfig, defaults)
    _add_settings(p, FrameParams, defaults)
    p.add_argument("--gpu", type=int, default=None, help="EGL device index (default: the first)")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="rsmgi",
        description="Real-time one-bounce global illumination with reflective shadow maps "
        "and instant radiosity, in physical units.",
        epilog="`rsmgi COMMAND --help` shows each command's options and defaults.",
        formatter_class=_Help,
    )
    parser.add_argument("--version", action="version", version=f"rsmgi {__version__}")
    sub = parser.add_subparsers(
        dest="command", metavar="COMMAND", required=True, parser_class=_Parser
    )

    def command(name: str, help: str) -> argparse.ArgumentParser:
        return sub.add_parser(name, help=help, description=help, formatter_class=_Help)

    r = command("render", "render a scene to .png (tone-mapped sRGB) or .exr (linear radiance)")
    _add_render_args(r)
    r.add_argument(
        "--view", default="combined", choices=VIEWS, help="what to write (`rsmgi views` lists them)"
    )
    r.add_argument(
        "--side-by-side", action="store_true", help="write direct only | with GI next to each other"
    )
    r.add_argument("--out", required=True, help="output .png or .exr")
    r.add_argument("--time", type=float, default=None, help="a scene file's time in seconds")

    q = command("sequence", "render a scene file's animation to numbered frames (and a video)")
    _add_render_args(q)
    q.add_argument("--out", required=True, help="directory for frame_00000.png ...")
    q.add_argument("--format", default="png", choices=("png", "exr"), help="frame file type")
    q.add_argument("--video", default=None, help="also encode the PNG frames to this .mp4")
    q.add_argument("--resume", action="store_true", help="skip frames already written")

    b = command("batch", "render a job file's scenes × frames × settings variants, resumably")
    b.add_argument("jobs", help="the job file (.toml; rsmgi/batch.py describes it)")
    b.add_argument("--out", required=True, help="directory for the frames and manifest.jsonl")
    b.add_argument(
        "--executor", default="local", choices=("local", "ray"),
        help="local: worker processes on this machine; ray: one actor per GPU of a Ray "
        "cluster (pip install 'rsmgi[ray]')",
    )  # fmt: skip
    b.add_argument(
        "--workers", type=int, default=None,
        help="workers: local processes on the first device, or Ray actors (default: one "
        "per GPU, or one per two cores without one)",
    )  # fmt: skip
    b.add_argument("--address", default=None, help="a Ray cluster's address (default: local)")

    command("scenes", "list the built-in scenes")
    v = command("views", "list the views (--view) of a configuration, without a GPU")
    _add_settings(v, BuildConfig)
    g = command("graph", "the stage graph of a configuration as a Mermaid flowchart")
    _add_settings(g, BuildConfig)
    g.add_argument("--out", default=None, help="write it to this .md file instead of stdout")
    i = command("info", "print the GL renderer, version and limits")
    i.add_argument("--gpu", type=int, default=None, help="EGL device index (default: the first)")
    i.add_argument(
        "--measure", action="store_true",
        help="measure the --gbuffer/--raster auto choice for this GPU again and cache it",
    )  # fmt: skip

    ref = command("reference", "path-traced reference with Mitsuba 3 (.exr)")
    _add_scene_args(ref)
    ref.add_argument("--width", type=int, default=256, help="image width in pixels")
    ref.add_argument("--height", type=int, default=256, help="image height in pixels")
    ref.add_argument("--spp", type=int, default=256, help="samples per pixel")
    ref.add_argument(
        "--bounces",
        default="one",
        choices=BOUNCE_NAMES,
        help="direct only (path depth 2), or direct + one bounce (depth 3), two, three, four",
    )
    ref.add_argument("--seed", type=int, default=0, help="the path tracer's seed")
    ref.add_argument("--out", required=True, help="output .exr (linear radiance)")

    c = command("compare", "rsmgi against the Mitsuba reference, per component")
    _add_render_args(c, {"width": 256, "height": 256})
    c.add_argument("--spp", type=int, default=256, help="reference samples per pixel")
    c.add_argument("--json", default=None, help="write the metrics as JSON here")
    c.add_argument("--figure", default=None, help="write the comparison figure (.png) here")

    w = sub.add_parser(
        "view", help="the interactive viewer: move lights and camera, watch the light bounce",
        description="The interactive viewer: the same renderer as `rsmgi render` in a window "
        "with a panel of every setting, per-pass GPU times and the controls below.",
        epilog=_view_epilog(), formatter_class=_ViewHelp,
    )  # fmt: skip
    _add_render_args(w, {"width": DEFAULT_SIZE[0], "height": DEFAULT_SIZE[1]})
    w.add_argument(
        "--size", default=None,
        help="window size WxH, as --width W --height H, over which it wins (the image "
        f"follows it; default {DEFAULT_SIZE[0]}x{DEFAULT_SIZE[1]})",
    )  # fmt: skip
    w.add_argument("--script", default=None, help="a scripted session (actions.toml), then exit")
    w.add_argument("--frames", type=int, default=0, help="with --script: at least this many frames")
    w.add_argument(
        "--screenshot",
        default=None,
        help="with --script: at the end, the window (.png) or image (.exr)",
    )
    w.add_argument(
        "--offscreen", action="store_true",
        help="with --script: draw into an EGL framebuffer, no window or display needed",
    )  # fmt: skip
    w.add_argument(
        "--shader-dir", default=None,
        help="read .glsl files from here first (edit copies, reload with F5)",
    )  # fmt: skip

    b = command("bench", "per-pass milliseconds over many frames")
    _add_render_args(b)
    b.add_argument("--frames", type=int, default=50, help="timed frames")
    b.add_argument("--warmup", type=int, default=5, help="untimed frames first")
    b.add_argument("--json", default=None, help="also write the results as JSON here")
    return parser


def _settings(args: argparse.Namespace) -> RenderSettings:
    """Every BuildConfig and FrameParams field from the flag generated for it, or from a
    scene file's [render] table where no flag was typed."""
    given = vars(args)
    names = [f.name for cls in (BuildConfig, FrameParams) for f in fields(cls)]
    values = {name: given[name] for name in names if name in given}
    if "model" in given:
        values.update(_file_settings(args))
    return RenderSettings(**values)


def _config(args: argparse.Namespace) -> BuildConfig:
    given = vars(args)
    return BuildConfig(**{f.name: given[f.name] for f in fields(BuildConfig)})


def cmd_render(args: argparse.Namespace) -> int:
    settings = _settings(args)
    scene = _scene(args)
    out = check_writable(args.out)
    if args.side_by_side and args.view != "combined":
        raise InputError("--side-by-side: shows direct | combined; leave --view at combined")
    if args.side_by_side and not settings.gi:
        raise InputError("--side-by-side: compares with GI; drop --no-gi")
    exr = out.suffix.lower() == ".exr"
    if exr and settings.exposure != 1.0:
        print(
            f"rsmgi: note: --exposure {settings.exposure:g} is not applied to {out.name}: "
            ".exr files hold linear radiance",
            file=sys.stderr,
        )
    ctx = create_context(args.gpu)
    try:
        with Renderer(ctx, settings, scene=scene) as renderer:
            t0 = time.perf_counter()
            renderer.render_frame(scene)
            ctx.finish()
            seconds = time.perf_counter() - t0
            check_finite(renderer.read("combined"))
            image = render_image(renderer, args.view, args.side_by_side, exr)
    finally:
        ctx.release()
    (write_exr if exr else write_png)(out, image)
    h, w = image.shape[:2]
    print(
        f"wrote {out} ({w}x{h}, {_label(args)}, view {args.view}"
        f"{', direct | combined' if args.side_by_side else ''}, "
        f"{settings.vpls} VPLs, frame rendered in {seconds:.2f} s)"
    )
    return 0


def render_image(renderer: Renderer, view: str, side: bool, exr: bool) -> np.ndarray:
    if side and exr:
        return np.concatenate([renderer.read("direct"), renderer.read("combined")], 1)
    if side:
        return side_by_side(renderer.read_display("direct"), renderer.read_display("combined"))
    return renderer.read(view) if exr else renderer.read_display(view)


def check_finite(radiance: np.ndarray) -> None:
    """Refuse to write an image whose radiance overflowed float32 (it would be black or NaN)."""
    if not np.isfinite(radiance).all():
        raise InputError(
            "the rendered radiance is not finite (float32 overflow): lower the light's "
            "intensity, --exposure or --gi-intensity"
        )


def side_by_side(
    left: np.ndarray,
    right: np.ndarray,
    labels: tuple[str, str] = ("direct only", "direct + one bounce (rsmgi)"),
) -> np.ndarray:
    image = Image.fromarray(np.concatenate([left, right], 1))
    draw = ImageDraw.Draw(image)
    size = max(10, min(16, left.shape[0] // 24))
    font = ImageFont.load_default(size=size)
    # The default font's space is 0.2 em, too narrow to read at small sizes: set words apart.
    gap = 0.35 * size
    for k, text in enumerate(labels):
        x = k * left.shape[1] + 6.0
        for word in text.split():
            draw.text((x, 4), word, fill=(255, 255, 255), font=font)
            x += font.getlength(word) + gap
    return np.asarray(image)


def cmd_scenes(_: argparse.Namespace) -> int:
    width = max(map(len, SCENES)) + 2
    for name, make in SCENES.items():
        print(f"{name:<{width}}{make().description}")
    return 0


def cmd_batch(args: argparse.Namespace) -> int:
    from .batch import cmd

    return cmd(args)


def cmd_sequence(args: argparse.Namespace) -> int:
    from .sequence import cmd

    return cmd(args)


def cmd_views(args: argparse.Namespace) -> int:
    from .passes.factory import CATALOGUE, VIEW_ALIASES, available_views, plan

    for name in available_views(*plan(_config(args))):
        print(f"{name:<16}{CATALOGUE[VIEW_ALIASES.get(name, name)].about}")
    return 0


def cmd_graph(args: argparse.Namespace) -> int:
    from .passes.factory import mermaid, plan

    text = mermaid(*plan(_config(args)))
    if args.out:
        path = check_text_output(args.out, "--out", ".md")
        write_text(path, f"```mermaid\n{text}\n```\n", "--out")
    else:
        print(text)
    return 0


def cmd_info(args: argparse.Namespace) -> int:
    from .passes.autotune import MARGIN, cached, compact_wins, device_key

    ctx = create_context(args.gpu)
    for key, value in describe(ctx).items():
        print(f"{key:<40}{value}")
    if args.measure:
        from .passes.autotune import entry_for

        entry_for(ctx, again=True)
    entry = cached().get(device_key(ctx))
    ctx.release()
    label = "--gbuffer/--raster auto"
    if entry:
        ms = ", ".join(f"{k} {v:.3f} ms" for k, v in entry["ms"].items()) or "not measured"
        print(f"{label:<40}{entry['choice']} ({ms}, {entry.get('date', '?')}; another "
              f"must be {1 - MARGIN:.0%} faster than full)")  # fmt: skip
        compact = ", ".join(f"{k} {v:.3f} ms" for k, v in entry["compact_ms"].items())
        choice = "on" if compact_wins(entry) else "off"
        rule = f"; on must be {1 - MARGIN:.0%} faster" if compact else ""
        print(f"{'--compact auto':<40}{choice} ({compact or 'not measured'}{rule})")
        for path, reason in entry.get("failed", {}).items():
            print(f"{'':<40}{path} failed: {reason}")
    else:
        print(f"{label:<40}not measured yet (the first renderer measures it; "
              "or `rsmgi info --measure`)")  # fmt: skip
    return 0


def cmd_bench(args: argparse.Namespace) -> int:
    from .bench import format_table, run_bench

    settings = _settings(args)
    _positive_int("--frames", args.frames, MAX_FRAMES)
    if not 0 <= args.warmup <= MAX_FRAMES:
        raise InputError(f"--warmup: {args.warmup} must be a whole number from 0 to {MAX_FRAMES}")
    json_path = check_text_output(args.json, "--json", ".json") if args.json else None
    t0 = time.perf_counter()
    scene = _scene(args)
    load_s = time.perf_counter() - t0
    ctx = create_context(args.gpu)
    try:
        result = run_bench(ctx, scene, settings, args.frames, args.warmup)
    finally:
        ctx.release()
    result["scene_load_s"] = load_s  # building or reading the scene, on the CPU
    result["triangles"] = sum(len(m.indices) for m in scene.meshes)
    print(format_table(result))
    print(f"scene load   {load_s:.3f} s on the CPU ({result['triangles']} triangles)")
    if json_path:
        write_text(json_path, json.dumps(result, indent=2), "--json")
    return 0


def cmd_reference(args: argparse.Namespace) -> int:
    from .progress import progress
    from .reference.mitsuba_backend import choose_variant, render_reference

    RenderSettings.from_kwargs(width=args.width, height=args.height)  # size checks
    _positive_int("--spp", args.spp)
    if not 0 <= args.seed < 1 << 20:
        raise InputError(f"--seed: {args.seed} must be a whole number from 0 to {(1 << 20) - 1}")
    out = check_writable(args.out)
    if out.suffix.lower() != ".exr":
        raise InputError(f"--out: '{out}' must end in .exr (the reference is linear radiance)")
    scene = _scene(args)
    variant = choose_variant()
    t0 = time.perf_counter()
    with progress(args.spp, f"Mitsuba {variant}") as update:
        image = render_reference(
            scene, args.width, args.height, args.spp, args.bounces, args.seed, update
        )
    check_finite(image)
    about = {"scene": _label(args), "spp": args.spp, "bounces": args.bounces, "seed": args.seed}
    write_exr(out, image, {f"rsmgi_{k}": v for k, v in {**about, "variant": variant}.items()})
    print(
        f"wrote {out} ({args.width}x{args.height}, {_label(args)}, {args.spp} spp, "
        f"bounces {args.bounces}, Mitsuba {variant}, {time.perf_counter() - t0:.1f} s)"
    )
    return 0


MAX_SPP = 1 << 24  # Mitsuba's sample count is 32-bit; far beyond any useful reference
MAX_FRAMES = 1 << 20


def _positive_int(flag: str, value: int, limit: int = MAX_SPP) -> None:
    if not 0 < value <= limit:
        raise InputError(f"{flag}: {value} must be a whole number from 1 to {limit}")


def _output_path(flag: str, value: str | None, suffix: str) -> Path | None:
    return None if value is None else check_text_output(value, flag, suffix)


def cmd_compare(args: argparse.Namespace) -> int:
    from .reference.compare import compare, render_references
    from .reference.mitsuba_backend import require_mitsuba

    settings = _settings(args)
    _positive_int("--spp", args.spp)
    json_path = _output_path("--json", args.json, ".json")
    figure_path = _output_path("--figure", args.figure, ".png")
    if not settings.gi:
        raise InputError("--no-gi: compare measures the indirect term too; drop it")
    require_mitsuba()
    scene = _scene(args)
    reference = render_references(
        scene, settings.width, settings.height, args.spp, settings.bounces
    )
    ctx = create_context(args.gpu)
    try:
        result = compare(Renderer(ctx, settings, scene=scene), scene, reference)
    finally:
        ctx.release()
    report = {
        "scene": _label(args),
        "settings": settings.as_dict(),
        "spp": reference.spp,
        "variant": reference.variant,
        "threshold": result["threshold"],
        "components": result["components"],
    }
    print(format_comparison(report))
    if reference.spp != args.spp:
        print(f"(--spp {args.spp}: {reference.spp} spp, two equal halves per path depth)")
    if json_path:
        write_text(json_path, json.dumps(report, indent=2), "--json")
        print(f"wrote {json_path}")
    if figure_path:
        from .reference.figure import write_figure

        title = (
            f"{_label(args)} {settings.width}×{settings.height}, {settings.vpls} VPLs, "
            f"reference {reference.spp} spp ({reference.variant})"
        )
        write_figure(result, figure_path, title, settings.exposure)
        print(f"wrote {figure_path}")
    return 0


def format_comparison(report: dict) -> str:
    lines = [
        f"{report['scene']}: rsmgi vs Mitsuba ({report['variant']}, {report['spp']} spp)",
        f"{'component':<10}{'mean ratio (R G B)':<26}{'±noise':>8}{'rel L1':>9}"
        f"{'noise':>8}{'rel RMSE':>10}{'noise':>8}",
    ]
    for name, m in report["components"].items():
        if not m.get("pixels"):
            lines.append(f"{name:<10}(no pixel above the threshold)")
            continue
        ratio = " ".join(f"{v:.3f}" for v in m["mean_ratio"])
        lines.append(
            f"{name:<10}{ratio:<26}{max(m['mean_ratio_noise']):>8.3f}"
            f"{m['rel_l1']:>9.3f}{m['rel_l1_noise']:>8.3f}"
            f"{m['rel_rmse']:>10.3f}{m['rel_rmse_noise']:>8.3f}"
        )
    return "\n".join(lines)


class _ViewHelp(_Help, argparse.RawDescriptionHelpFormatter):
    """Keeps the controls table of the epilog as written."""


def _view_epilog() -> str:
    from .viewer.controls import controls_text
    from .viewer.script import __doc__ as script_doc

    fmt = script_doc.split("\n\n", 1)[1] if script_doc else ""
    return controls_text() + "\n\nscripts (--script):\n" + fmt


def _window_size(value: str, flag: str = "--size") -> tuple[int, int]:
    try:
        w, h = (int(v) for v in value.lower().split("x"))
    except ValueError:
        raise InputError(f"{flag}: {value!r} must be WxH, e.g. 1280x720") from None
    if not (16 <= w <= 16384 and 16 <= h <= 16384):
        raise InputError(f"{flag}: {value} must be from 16x16 to 16384x16384")
    return w, h


def cmd_view(args: argparse.Namespace) -> int:
    from .viewer import run_viewer

    settings = _settings(args)  # a scene file's [render] size, where no flag was typed
    if args.size:
        size = _window_size(args.size)
    else:
        size = _window_size(f"{settings.width}x{settings.height}", "--width/--height")
    if args.frames < 0:
        raise InputError(f"--frames: {args.frames} must be >= 0")
    for name in ("frames", "screenshot", "offscreen"):
        given = getattr(args, name)
        if given and not args.script:
            raise InputError(
                f"--{name} needs --script (an interactive session ends when you close it)"
            )
    return run_viewer(
        args.model or args.scene, settings, script=args.script, frames=args.frames,
        screenshot=args.screenshot, offscreen=args.offscreen, size=size,
        shader_dir=args.shader_dir, allow_missing_textures=args.allow_missing_textures,
        gpu=args.gpu,
    )  # fmt: skip


COMMANDS = {
    "render": cmd_render,
    "scenes": cmd_scenes,
    "views": cmd_views,
    "sequence": cmd_sequence,
    "batch": cmd_batch,
    "graph": cmd_graph,
    "info": cmd_info,
    "bench": cmd_bench,
    "reference": cmd_reference,
    "compare": cmd_compare,
    "view": cmd_view,
}


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser()
    if not argv:  # bare `rsmgi`: what it can do, not just "a command is required"
        parser.print_help(sys.stderr)
        return EXIT_BAD_INPUT
    try:
        args = parser.parse_args(argv)
        args.argv = list(argv)
        code = COMMANDS[args.command](args)
        sys.stdout.flush()  # a closed pipe shows here, inside the try, not at exit
        return code
    except (InputError, ContextError) as exc:
        print(f"rsmgi: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:  # Ctrl-C: no traceback; atomic writes left no partial file
        print("rsmgi: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # `rsmgi scenes | head`: the reader left; stop quietly
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # Python's flush at exit must not fail again
        return 1
