"""`rsmgi sequence`: a scene file's animation as numbered frames, one live renderer for the
whole sequence, written atomically (Ctrl-C leaves only complete frames), resumable, and
optionally encoded to MP4 with the FFmpeg that imageio-ffmpeg's wheel carries.

Frame k is the scene posed at start + k / fps, rendered exactly as `rsmgi render
scene.toml --time t` renders it, so both give the same bytes.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

from .errors import InputError
from .gpu import create_context
from .image_io import write_exr, write_png
from .pipeline import Renderer
from .progress import progress
from .settings import RenderSettings


def frame_name(k: int, fmt: str) -> str:
    return f"frame_{k:05d}.{fmt}"


def render_sequence(
    sf,
    out: Path,
    settings: RenderSettings,
    fmt: str = "png",
    resume: bool = False,
    gpu: int | None = None,
) -> tuple[int, int, float]:
    """Render every frame of a SceneFile's animation into `out`; returns (frames
    rendered, frames skipped, seconds)."""
    from .cli import check_finite, render_image

    if not sf.tracks:
        raise InputError(
            f"sequence: {sf.path} has no [animation] tracks; render it with `rsmgi render`"
        )
    out.mkdir(parents=True, exist_ok=True)
    todo = [k for k in range(sf.frames) if not (resume and (out / frame_name(k, fmt)).is_file())]
    if not resume and any(out.glob(f"frame_*.{fmt}")):
        raise InputError(
            f"--out: {out} already holds frames; add --resume or pick another directory"
        )
    ctx = create_context(gpu)
    t0 = time.perf_counter()
    try:
        with (
            Renderer(ctx, settings, scene=sf.scene_at(0.0)) as renderer,
            progress(len(todo), "frames", "frame") as update,
        ):
            for k in todo:
                renderer.render_frame(sf.scene_at(sf.time_of(k)))
                check_finite(renderer.read("combined"))
                image = render_image(renderer, "combined", False, fmt == "exr")
                (write_exr if fmt == "exr" else write_png)(out / frame_name(k, fmt), image)
                update(1)
    finally:
        ctx.release()
    return len(todo), sf.frames - len(todo), time.perf_counter() - t0


def encode_video(frames: Path, video: Path, fps: float) -> None:
    try:
        import imageio_ffmpeg
    except ImportError:
        raise InputError("--video needs imageio-ffmpeg: pip install 'rsmgi[video]'") from None
    tmp = video.with_name(f".{video.name}.part.mp4")
    cmd = [
        imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-loglevel", "error", "-framerate", f"{fps:g}",
        "-i", str(frames / "frame_%05d.png"), "-c:v", "libx264", "-pix_fmt", "yuv420p",
        "-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", str(tmp),
    ]  # fmt: skip
    done = subprocess.run(cmd, capture_output=True, text=True)
    if done.returncode != 0:
        tmp.unlink(missing_ok=True)
        reason = (done.stderr.strip().splitlines() or ["unknown error"])[-1]
        raise InputError(f"--video: FFmpeg could not encode {video} ({reason})")
    tmp.replace(video)


def cmd(args) -> int:
    from .cli import _scene_file, _settings

    sf = _scene_file(args)
    if sf is None:
        name = args.model or args.scene
        raise InputError(f"sequence: {name} is not a scene file (.toml) with an [animation]")
    settings = _settings(args)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out: {out} is not a directory")
    video = Path(args.video) if args.video else None
    if video and (args.format != "png" or video.suffix.lower() != ".mp4"):
        raise InputError("--video: encodes PNG frames (--format png) to an .mp4 file")
    rendered, skipped, seconds = render_sequence(
        sf, out, settings, args.format, args.resume, args.gpu
    )
    if video:
        encode_video(out, video, sf.fps)
    print(
        f"wrote {rendered} frames to {out} ({skipped} already there) in {seconds:.1f} s"
        + (f", video {video}" if video else ""),
        file=sys.stdout,
    )
    return 0
