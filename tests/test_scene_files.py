"""Scene files: every example of docs/scene-format.md loads and renders, animation poses
the scene, sequences resume and match single frames, and bad files are one line with the
file and line."""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rsmgi.cli import main
from rsmgi.scene import PointLight, load
from rsmgi.scene.formats.toml_scene import load_scene_file

ROOT = Path(__file__).resolve().parent.parent
DOC = (ROOT / "docs" / "scene-format.md").read_text(encoding="utf-8")
EXAMPLES = re.findall(r"```toml\n(.*?)```", DOC, re.S)
SMALL = ["--width", "32", "--height", "24", "--vpls", "64", "--rsm-size", "64"]


def test00_the_format_page_has_an_example_per_feature():
    assert len(EXAMPLES) >= 6


@pytest.mark.parametrize("index", range(len(EXAMPLES)))
def test01_every_documented_example_loads_and_renders(tmp_path, index, capsys):
    docs = tmp_path / "docs"
    docs.mkdir()
    (tmp_path / "tests" / "data").mkdir(parents=True)
    shutil.copy(ROOT / "tests" / "data" / "BoxTextured.gltf", tmp_path / "tests" / "data")
    path = docs / f"example{index}.toml"
    path.write_text(EXAMPLES[index])
    sf = load_scene_file(path)
    assert sf.scene.meshes
    out = tmp_path / "x.png"
    assert main(["render", str(path), *SMALL, "--out", str(out)]) == 0, capsys.readouterr().err
    assert out.stat().st_size > 0


def _example(word: str) -> str:
    return next(e for e in EXAMPLES if word in e)


def test02_the_documented_values_arrive(tmp_path):
    p = tmp_path / "s.toml"
    p.write_text(_example('[[lights]]\nkind = "spot"\nname = "key"\nposition = [0.0, 3.0, 1.0]'))
    lights = load(str(p)).lights
    assert [type(x).__name__ for x in lights] == ["SpotLight", "PointLight", "DirectionalLight"]
    assert lights[1].intensity == (2.0, 2.0, 2.5) and lights[0].cutoff == 35.0
    p.write_text(_example("[materials.crate]"))
    (mesh,) = load(str(p)).meshes
    assert mesh.material.albedo == (0.2, 0.4, 0.8) and mesh.material.two_sided
    p.write_text(_example("[render]"))
    assert load_scene_file(p).render["visibility"] == "ism"


def test03_animation_interpolates_positions_linearly_and_rotations_by_slerp(tmp_path):
    p = tmp_path / "a.toml"
    p.write_text(_example("[animation]"))
    sf = load_scene_file(p)
    assert sf.frames == 25 and sf.time_of(12) == pytest.approx(1.0)
    scene = sf.scene_at(1.0)
    assert scene.lights[0].position == pytest.approx((0.0, 3.0, 0.0))
    crate = next(m for m in scene.meshes if m.name == "crate")
    # Half of 180° about y: the box's +x axis points to −z.
    np.testing.assert_allclose(crate.transform[:3, 0], [0, 0, -1], atol=1e-6)
    assert scene.camera.eye == pytest.approx((1.0, 1.5, 3.75))
    assert sf.scene_at(5.0).lights[0].position == pytest.approx((1.5, 3.0, 0.0))  # held


def test04_a_flag_on_the_command_line_wins_over_the_render_table(tmp_path, capsys):
    p = tmp_path / "r.toml"
    p.write_text(_example("[render]"))
    out = tmp_path / "x.png"
    assert main(["render", str(p), "--width", "40", "--height", "30", "--out", str(out)]) == 0
    assert "(40x30," in capsys.readouterr().out  # [render] asked for 320x240


def _sequence(tmp_path: Path) -> Path:
    text = _example("[animation]").replace("fps = 12", "fps = 3")
    p = tmp_path / "a.toml"
    p.write_text("[render]\nwidth = 32\nheight = 24\nvpls = 64\nrsm_size = 64\n" + text)
    return p


def test05_a_sequence_frame_is_byte_identical_to_the_single_render(tmp_path, capsys):
    p = _sequence(tmp_path)
    assert main(["sequence", str(p), "--out", str(tmp_path / "f")]) == 0
    frames = sorted((tmp_path / "f").iterdir())
    assert [f.name for f in frames] == [f"frame_{k:05d}.png" for k in range(7)]
    assert main(["render", str(p), "--time", "1.0", "--out", str(tmp_path / "one.png")]) == 0
    assert (tmp_path / "one.png").read_bytes() == (tmp_path / "f" / "frame_00003.png").read_bytes()
    assert main(["sequence", str(p), "--out", str(tmp_path / "f")]) == 2  # not without --resume
    assert "--resume" in capsys.readouterr().err


def test06_resume_after_a_kill_writes_only_the_missing_frames(tmp_path):
    p = _sequence(tmp_path)
    out = tmp_path / "f"
    cmd = [sys.executable, "-m", "rsmgi", "sequence", str(p), "--out", str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    while not (out.is_dir() and any(out.glob("frame_*.png"))) and proc.poll() is None:
        pass
    proc.send_signal(signal.SIGINT)  # Ctrl-C, mid-sequence (or just after the end)
    proc.wait(timeout=60)
    done = sorted(f.name for f in out.iterdir())
    assert all(re.fullmatch(r"frame_\d{5}\.png", n) for n in done), done  # no partial files
    before = {n: (out / n).stat().st_mtime_ns for n in done}
    done2 = subprocess.run([*cmd, "--resume"], capture_output=True, text=True)
    assert done2.returncode == 0, done2.stderr
    assert len(list(out.iterdir())) == 7
    assert all((out / n).stat().st_mtime_ns == t for n, t in before.items())  # kept


def test07_video_is_encoded_offline_with_the_wheels_ffmpeg(tmp_path):
    pytest.importorskip(
        "imageio_ffmpeg", reason="needs the video extra: pip install 'rsmgi[video]'"
    )
    p = _sequence(tmp_path)
    video = tmp_path / "a.mp4"
    env = {**os.environ, "no_proxy": "*", "http_proxy": "http://127.0.0.1:9"}  # no network
    done = subprocess.run(
        [sys.executable, "-m", "rsmgi", "sequence", str(p), "--out", str(tmp_path / "f"), "--video", str(video)],
        capture_output=True, text=True, env=env,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert video.read_bytes()[4:8] == b"ftyp"


BAD = {
    "syntax": ("[camera\neye = [0, 1, 2]\n", "TOML syntax error", ":"),
    "unknown top key": ("[[primitives]]\nkind = \"plane\"\n[rendr]\nwidth = 3\n", "did you mean 'render'", ":3"),
    "unknown primitive key": ("[[primitives]]\nkind = \"plane\"\nsise = 3.0\n", "did you mean 'size'", ":3"),
    "unknown render key": ("[render]\nwidht = 3\n[[primitives]]\nkind = \"plane\"\n", "did you mean 'width'", ":2"),
    "unknown light key": ("[[primitives]]\nkind = \"plane\"\n[[lights]]\nkind = \"point\"\nintensty = [1, 1, 1]\n", "did you mean 'intensity'", ":5"),
    "wrong type": ("[[primitives]]\nkind = \"sphere\"\nradius = \"big\"\n", "'radius' must be a number", ":3"),
    "wrong vector": ("[[primitives]]\nkind = \"plane\"\ntranslate = [1, 2]\n", "'translate' must be 3 numbers", ":3"),
    "negative intensity": ("[[primitives]]\nkind = \"plane\"\n[[lights]]\nkind = \"point\"\nintensity = [1, -1, 1]\n", "must be >= 0", ":5"),
    "unknown light kind": ("[[primitives]]\nkind = \"plane\"\n[[lights]]\nkind = \"area\"\n", "light kind 'area' unknown", ":"),
    "unknown primitive": ("[[primitives]]\nkind = \"torus\"\n", "primitive kind 'torus' unknown", ":2"),
    "missing model": ("[[models]]\nfile = \"nope.glb\"\n", "nope.glb does not exist", ":2"),
    "model without file": ("[[models]]\nname = \"x\"\n", "needs a 'file'", ":1"),
    "nothing": ("[camera]\nfov_y = 40\n", "no [[models]] and no [[primitives]]", ""),
    "keys out of order": ("[[primitives]]\nkind = \"plane\"\nname = \"p\"\n[animation]\nend = 1.0\n[[animation.tracks]]\ntarget = \"object:p\"\nchannel = \"translate\"\nkeys = [[1.0, [0, 0, 0]], [0.5, [1, 0, 0]]]\n", "times must increase", ":9"),
    "unknown track target": ("[[primitives]]\nkind = \"plane\"\n[animation]\n[[animation.tracks]]\ntarget = \"object:ghost\"\nchannel = \"translate\"\nkeys = [[0, [0, 0, 0]]]\n", "no object of that name", ":5"),
    "bad channel": ("[[primitives]]\nkind = \"plane\"\nname = \"p\"\n[animation]\n[[animation.tracks]]\ntarget = \"object:p\"\nchannel = \"colour\"\nkeys = [[0, [0, 0, 0]]]\n", "object tracks animate", ":7"),
    "end before start": ("[[primitives]]\nkind = \"plane\"\n[animation]\nstart = 2.0\nend = 1.0\n", "is before start", ":5"),
    "bad render value": ("[render]\nexposure = -1.0\n[[primitives]]\nkind = \"plane\"\n", "--exposure", ""),
    "unknown material": ("[[primitives]]\nkind = \"box\"\nname = \"crate\"\n[materials.crat]\nalbedo = [1, 0, 0]\n", "did you mean 'crate'", ":4"),
    "duplicate names": ("[[primitives]]\nkind = \"box\"\nname = \"a\"\n[[primitives]]\nkind = \"box\"\nname = \"a\"\n", "names must be unique", ":"),
}  # fmt: skip


@pytest.mark.parametrize("case", list(BAD))
def test08_a_bad_scene_file_is_one_line_with_file_and_line(tmp_path, capsys, case):
    text, needle, line = BAD[case]
    p = tmp_path / "bad.toml"
    p.write_text(text)
    out = tmp_path / "x.png"
    assert main(["render", str(p), *SMALL, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "bad.toml" in err and needle in err, err
    assert f"bad.toml{line}" in err or line == "", err
    assert not out.exists()


def test09_time_without_a_scene_file_is_refused(capsys, tmp_path):
    assert main(["render", "spheres", *SMALL, "--time", "1", "--out", str(tmp_path / "x.png")]) == 2
    assert "--time" in capsys.readouterr().err


def test10_point_lights_from_scene_files_are_point_lights(tmp_path):
    p = tmp_path / "p.toml"
    p.write_text(
        '[[primitives]]\nkind = "plane"\n[[lights]]\nkind = "point"\nposition = [0, 1, 0]\n'
    )
    assert isinstance(load(str(p)).light, PointLight)


def test11_a_scene_file_can_start_from_a_built_in_scene():
    sf = load_scene_file(ROOT / "examples" / "atrium-sweep.toml")
    assert "columns" in sf.objects and set(sf.lights) == {"base0", "base1", "lamp"}
    assert sf.frames == 25
    first, last = (tuple(sf.scene_at(t).lights[-1].position) for t in (0.0, 3.0))
    assert first[2] == -8.0 and last[2] == 8.0


def test12_an_unknown_base_suggests_the_nearest(tmp_path, capsys):
    p = tmp_path / "bad.toml"
    p.write_text('base = "atrum"\n')
    assert main(["render", str(p), *SMALL, "--out", str(tmp_path / "x.png")]) == 2
    assert "did you mean 'atrium'" in capsys.readouterr().err


MORE_BAD = {
    "animation not a table": ("animation = 5\n[[primitives]]\nkind = \"plane\"\n", "must be a table"),
    "material not a table": ("[[primitives]]\nkind = \"box\"\nname = \"crate\"\n[materials]\ncrate = 5\n", "must be a table"),
    "lights not tables": ("lights = [1, 2]\n[[primitives]]\nkind = \"plane\"\n", "array of tables"),
    "kind a list": ("[[primitives]]\nkind = [\"box\"]\n", "kind"),
    "base a list": ("base = [\"atrium\"]\n", "base must be"),
    "name a list": ("[[primitives]]\nkind = \"plane\"\nname = [1]\n", "'name' must be"),
    "string bool": ("[[primitives]]\nkind = \"plane\"\ntwo_sided = \"false\"\n", "true or false"),
    "too many frames": ("[[primitives]]\nkind = \"plane\"\n[animation]\nend = 1e300\nfps = 1e300\n", "frames"),
    "channel the light lacks": ("[[primitives]]\nkind = \"plane\"\n[[lights]]\nkind = \"point\"\nname = \"p\"\n[animation]\n[[animation.tracks]]\ntarget = \"light:p\"\nchannel = \"direction\"\nkeys = [[0, [0, -1, 0]]]\n", "has no direction"),
    "bad key value": ("[[primitives]]\nkind = \"plane\"\n[animation]\nend = 1.0\n[[animation.tracks]]\ntarget = \"camera\"\nchannel = \"fov_y\"\nkeys = [[0, 45], [1, 200]]\n", "at t = 1 s"),
}  # fmt: skip


@pytest.mark.parametrize("case", list(MORE_BAD))
def test13_more_bad_scene_files_are_one_line(tmp_path, capsys, case):
    text, needle = MORE_BAD[case]
    p = tmp_path / "bad.toml"
    p.write_text(text)
    assert main(["render", str(p), *SMALL, "--out", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "bad.toml" in err and needle in err, err


def test14_time_nan_abbreviations_and_sequences_without_animation(tmp_path, capsys):
    p = tmp_path / "s.toml"
    p.write_text(_example("[render]"))
    out = str(tmp_path / "x.png")
    assert main(["render", str(p), *SMALL, "--time", "nan", "--out", out]) == 2
    assert "--time" in capsys.readouterr().err
    assert main(["render", str(p), "--wid", "20", "--out", out]) == 2  # no abbreviations
    capsys.readouterr()
    assert main(["sequence", str(p), "--out", str(tmp_path / "f")]) == 2
    assert "no [animation]" in capsys.readouterr().err
