"""The viewer in a real window: `rsmgi view --script` under Xvfb on Mesa (started here if
no display is set), each session a subprocess, as a person would run it. Its pictures are
compared with `rsmgi render` of the same camera, lights and settings, at the golden
tolerance of test_golden.py."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from rsmgi.image_io import read_exr

MEAN_LIMIT, P995_LIMIT = 0.5, 6.0  # test_golden.py's tolerance (8-bit sRGB levels)
SIZE = (160, 120)
SESSION = ["--vpls", "64", "--rsm-size", "256"]  # the settings of the scripted sessions
SCENE_TOML = """\
[camera]
eye = [0.0, 1.2, 3.2]
target = [0.0, 0.6, 0.0]

[[primitives]]
kind = "plane"
size = 4.0
albedo = [0.8, 0.8, 0.8]

[[primitives]]
kind = "box"
size = [0.6, 0.6, 0.6]
translate = [0.0, 0.3, 0.0]
albedo = [0.9, 0.2, 0.1]

[[primitives]]
kind = "plane"
size = 3.0
translate = [0.0, 1.0, -1.0]
rotate = [90.0, 0.0, 0.0]
albedo = [0.2, 0.7, 0.3]

[[lights]]
kind = "spot"
position = [0.8, 2.2, 1.2]
direction = [-0.3, -1.0, -0.4]
intensity = [20.0, 20.0, 20.0]
beam_width = 35.0
cutoff = 50.0
"""


@pytest.fixture(scope="module")
def display_env():
    """An environment with DISPLAY: the caller's, or an Xvfb server started here."""
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    if env.get("DISPLAY"):
        yield env
        return
    xvfb = shutil.which("Xvfb")
    if xvfb is None:
        pytest.fail("Xvfb is missing: `make test` and .ci/run install Debian's xvfb")
    with tempfile.TemporaryFile() as log:
        read, write = os.pipe()
        server = subprocess.Popen(
            [xvfb, "-displayfd", str(write), "-screen", "0", "640x480x24", "-nolisten", "tcp"],
            pass_fds=(write,), stdout=subprocess.DEVNULL, stderr=log,
        )  # fmt: skip
        os.close(write)
        # Read up to the newline, and keep the pipe open while the server runs: Xvfb may
        # write the number and the newline separately, and a write to a closed pipe is
        # fatal to it ("Cannot write display number to fd").
        number = b""
        while not number.endswith(b"\n"):
            chunk = os.read(read, 16)
            if not chunk:
                break
            number += chunk
        number = number.decode().strip()
        env["DISPLAY"] = f":{number}"
        try:
            yield env
        finally:
            alive = server.poll() is None
            server.terminate()
            server.wait(10)
            os.close(read)
            log.seek(0)
            if not alive:  # a failure of every window test after this: say why
                warnings.warn(
                    f"Xvfb :{number} exited during the tests: {log.read().decode()[-500:]}",
                    stacklevel=2,
                )


def view(env, tmp: Path, steps: str, *args: str, source: str = "scene.toml", wait=True):
    """Run `rsmgi view SOURCE --script` with these [[step]]s; the process (or its result)."""
    (tmp / "scene.toml").write_text(SCENE_TOML)
    (tmp / "actions.toml").write_text(steps)
    size = f"{SIZE[0]}x{SIZE[1]}"
    cmd = [sys.executable, "-m", "rsmgi", "view", source, "--script", "actions.toml",
           "--size", size, *SESSION, *args]  # fmt: skip
    if not wait:
        return subprocess.Popen(cmd, cwd=tmp, env=env, stderr=subprocess.PIPE, text=True)
    return subprocess.run(cmd, cwd=tmp, env=env, capture_output=True, text=True, timeout=300)


def render_cli(tmp: Path, scene: str, *args: str, same: bool = True) -> None:
    """`rsmgi render SCENE ARGS` in `tmp`; `same`: at the viewer sessions' size and
    settings (view() above)."""
    like = ["--width", str(SIZE[0]), "--height", str(SIZE[1]), *SESSION] if same else []
    done = subprocess.run(
        [sys.executable, "-m", "rsmgi", "render", scene, *like, *args],
        cwd=tmp, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr


def png(path: Path) -> np.ndarray:
    return np.asarray(Image.open(path).convert("RGB")).astype(np.float64)


def assert_close(
    image: np.ndarray, expected: np.ndarray, name: str, tmp: Path, mean_limit: float = MEAN_LIMIT
) -> None:
    assert image.shape == expected.shape
    diff = np.abs(image - expected)
    mean, p995 = diff.mean(), np.percentile(diff, 99.5)
    if mean > mean_limit or p995 > P995_LIMIT:
        failures = Path(__file__).parent / "failures"
        failures.mkdir(exist_ok=True)
        for suffix, a in (("viewer", image), ("render", expected), ("diff", diff * 8)):
            Image.fromarray(np.clip(a, 0, 255).astype(np.uint8)).save(
                failures / f"{name}-{suffix}.png"
            )
    assert mean <= mean_limit and p995 <= P995_LIMIT, f"{name}: mean {mean:.2f}, p99.5 {p995}"


def scene_file_of(state: dict) -> str:
    """SCENE_TOML with the viewer's camera and lights (as `rsmgi render` reads them)."""
    body = SCENE_TOML.split("[[primitives]]", 1)[1]
    cam = state["camera"]
    text = "[camera]\n" + "".join(
        f"{k} = {json.dumps(cam[k])}\n" for k in ("eye", "target", "up", "fov_y")
    )
    text += "\n[[primitives]]" + body.split("[[lights]]")[0]
    for light in state["lights"]:
        text += "\n[[lights]]\n" + "".join(
            f"{k} = {json.dumps(v)}\n" for k, v in light.items() if v is not None
        )
    return text


def test01_orbit_and_light_drag_equal_rsmgi_render_of_the_same_camera_and_light(
    display_env, tmp_path
):
    steps = """
[[step]]
key = "TAB"
[[step]]
drag = { from = [60, 60], to = [100, 50], steps = 5 }
[[step]]
drag = { from = [80, 60], to = [60, 70], steps = 4 }
mods = ["ctrl"]
[[step]]
scroll = 1
[[step]]
state = "state.json"
[[step]]
screenshot = "viewer.png"
"""
    done = view(display_env, tmp_path, steps)
    assert done.returncode == 0, done.stderr
    state = json.loads((tmp_path / "state.json").read_text())
    assert state["camera"]["eye"] != [0.0, 1.2, 3.2]  # the orbit moved the camera
    assert state["lights"][0]["position"] != [0.8, 2.2, 1.2]  # the drag moved the light
    (tmp_path / "same.toml").write_text(scene_file_of(state))
    render_cli(tmp_path, "same.toml", "--out", "render.png")
    assert_close(png(tmp_path / "viewer.png"), png(tmp_path / "render.png"), "viewer", tmp_path)


def test02_gi_off_makes_the_indirect_exactly_zero(display_env, tmp_path):
    steps = """
[[step]]
screenshot = "gi.exr"
[[step]]
key = "G"
[[step]]
screenshot = "nogi.exr"
[[step]]
set = { view = "direct" }
[[step]]
screenshot = "direct.exr"
[[step]]
set = { view = "combined" }
[[step]]
key = "G"
[[step]]
screenshot = "gi-again.exr"
"""
    done = view(display_env, tmp_path, steps)
    assert done.returncode == 0, done.stderr
    gi, nogi = read_exr(tmp_path / "gi.exr"), read_exr(tmp_path / "nogi.exr")
    direct = read_exr(tmp_path / "direct.exr")  # an EXR screenshot is the view shown
    assert (gi - nogi).mean() > 1e-3  # there was indirect light to turn off
    np.testing.assert_array_equal(nogi, direct)
    render_cli(tmp_path, "scene.toml", "--view", "direct", "--out", "direct-render.exr")
    np.testing.assert_array_equal(nogi, read_exr(tmp_path / "direct-render.exr"))
    np.testing.assert_array_equal(read_exr(tmp_path / "gi-again.exr"), gi)  # G again: back


def test03_per_frame_sliders_compile_no_shader_and_change_the_picture(display_env, tmp_path):
    steps = """
[[step]]
wait = 2
[[step]]
state = "before.json"
[[step]]
screenshot = "before.png"
[[step]]
set = { exposure = 2.5, gi_intensity = 3.0, seed = 7, clamp_distance = 0.05 }
[[step]]
set = { split = true, overlay = true, fly = true }
[[step]]
set = { split = false, overlay = false, "light.intensity" = [5.0, 5.0, 9.0] }
[[step]]
state = "after.json"
[[step]]
screenshot = "after.png"
"""
    done = view(display_env, tmp_path, steps)
    assert done.returncode == 0, done.stderr
    before = json.loads((tmp_path / "before.json").read_text())
    after = json.loads((tmp_path / "after.json").read_text())
    assert after["params"]["exposure"] == 2.5 and after["params"]["seed"] == 7
    assert after["compiles"] == before["compiles"]
    assert np.abs(png(tmp_path / "after.png") - png(tmp_path / "before.png")).mean() > 5


def test04_fifty_rebuilds_leak_no_gpu_objects(display_env, tmp_path):
    # Few VPLs (the rebuilds, not the frames, take the time), each grid's side divisible
    # by the interleaving's K = 4 but for 36's.
    counts = [4, 64, 36, 16]
    steps = "".join(f"[[step]]\nset = {{ vpls = {counts[i % 4]} }}\n" for i in range(4))
    steps += '[[step]]\nstate = "first.json"\n'
    steps += "".join(f"[[step]]\nset = {{ vpls = {counts[i % 4]} }}\n" for i in range(4, 48))
    steps += '[[step]]\nset = { visibility = "ism", indirect = "interleaved" }\n'
    steps += '[[step]]\nstate = "ism.json"\n'
    steps += '[[step]]\nset = { visibility = "none", indirect = "tiled" }\n'  # 50 rebuilds
    steps += '[[step]]\nstate = "last.json"\n'
    done = view(display_env, tmp_path, steps)
    assert done.returncode == 0, done.stderr
    first, ism, last = (json.loads((tmp_path / f"{n}.json").read_text())
                        for n in ("first", "ism", "last"))  # fmt: skip
    assert (ism["config"]["indirect"], ism["config"]["visibility"]) == ("interleaved", "ism")
    assert last["config"]["vpls"] == first["config"]["vpls"] == 16
    assert last["gl_objects"] == first["gl_objects"]
    assert last["compiles"] > first["compiles"]  # each rebuild really built new stages


def test05_shader_reload_changes_the_picture_and_a_broken_shader_keeps_the_last_good(
    display_env, tmp_path
):
    shaders = tmp_path / "shaders"
    shaders.mkdir()
    from rsmgi.gpu.shaders import _read

    compose = _read("compose.glsl")
    (shaders / "compose.glsl").write_text(compose)
    steps = """
[[step]]
screenshot = "a.exr"
[[step]]
wait_for = "edited"
[[step]]
key = "F5"
[[step]]
screenshot = "b.exr"
[[step]]
wait_for = "broken"
[[step]]
key = "F5"
[[step]]
screenshot = "c.exr"
[[step]]
state = "state.json"
"""
    proc = view(display_env, tmp_path, steps, "--shader-dir", "shaders", wait=False)
    try:
        wait_for(tmp_path / "a.exr", proc)
        marker = "imageStore(u_combined, px, vec4(combined, 1.0));"
        assert marker in compose, "compose.glsl changed: update this test's edit"
        # Black, and every input still read (an unused uniform would be an error).
        edited = compose.replace(marker, "imageStore(u_combined, px, vec4(min(combined, 0.0), 1));")
        (shaders / "compose.glsl").write_text(edited)
        (tmp_path / "edited").touch()
        wait_for(tmp_path / "b.exr", proc)
        (shaders / "compose.glsl").write_text(compose + "\nthis is not GLSL\n")
        (tmp_path / "broken").touch()
        _, err = proc.communicate(timeout=300)
    finally:
        proc.kill()
    assert proc.returncode == 0, err
    a, b, c = (read_exr(tmp_path / f"{n}.exr") for n in "abc")
    assert a.max() > 0 and b.max() == 0  # the edit blanked the combined image
    np.testing.assert_array_equal(c, b)  # the broken shader did not replace the good one
    state = json.loads((tmp_path / "state.json").read_text())
    assert state["shader_error"] and "compiler" in state["shader_error"].lower()
    assert "shader error" in err


def wait_for(path: Path, proc: subprocess.Popen, timeout: float = 120.0) -> None:
    t0 = time.monotonic()
    while not path.exists():
        assert proc.poll() is None, f"the viewer exited early: {proc.stderr.read()}"
        assert time.monotonic() - t0 < timeout, f"{path} did not appear"
        time.sleep(0.05)


def test06_the_readme_screenshot_script_shows_the_panel(display_env, tmp_path):
    """docs/viewer.toml makes docs/img/viewer.png (`make docs-img`): the same session
    here, but for its wait (24 frames fill the timing graphs and the fps average; after 4
    every widget, timings included, is drawn)."""
    text = (Path(__file__).parents[1] / "docs" / "viewer.toml").read_text()
    assert "wait = 24" in text, "docs/viewer.toml changed: update this test's wait"
    (tmp_path / "viewer.toml").write_text(text.replace("wait = 24", "wait = 4"))
    done = subprocess.run(
        [sys.executable, "-m", "rsmgi", "view", "room", "--script", "viewer.toml", "--size",
         "480x300", "--vpls", "64", "--screenshot", "viewer.png"],
        cwd=tmp_path, env=display_env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    image = png(tmp_path / "viewer.png")
    assert image.shape == (300, 480, 3)
    panel, scene = image[20:200, 20:150], image[20:200, 350:470]
    assert panel.std() > 20 and scene.std() > 5  # text and widgets; a lit room


@pytest.mark.parametrize(
    ("args", "env_change", "message"),
    [
        ((), {"DISPLAY": None, "WAYLAND_DISPLAY": None}, "rsmgi render"),
        (("--script", "missing.toml"), {}, "does not exist"),
        (("--frames", "3"), {}, "needs --script"),
        (("--size", "12x"), {}, "--size"),
        (("--offscreen",), {}, "needs --script"),
    ],
)
def test07_bad_input_is_one_line_and_exit_2(display_env, tmp_path, args, env_change, message):
    env = {**display_env}
    for k, v in env_change.items():
        env.pop(k, None) if v is None else env.__setitem__(k, v)
    done = subprocess.run(
        [sys.executable, "-m", "rsmgi", "view", "cornell", *args],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], done.stderr


def test08_a_bad_script_step_names_the_step(display_env, tmp_path):
    done = view(display_env, tmp_path, "[[step]]\nwait = 1\n[[step]]\nsquish = 3\n")
    assert done.returncode == 2
    assert "step 2" in done.stderr and "needs exactly one of" in done.stderr
    done = view(display_env, tmp_path, "[[step]]\nset = { vpls = 65 }\n")
    assert done.returncode == 2 and "step 1" in done.stderr and "perfect square" in done.stderr
    done = view(display_env, tmp_path, '[[step]]\nkey = "x"\n')  # the names are upper case
    assert done.returncode == 2 and "step 1: unknown key 'x'" in done.stderr, done.stderr
    # Outputs into a missing folder fail before the session, naming the step or the flag.
    done = view(display_env, tmp_path, '[[step]]\nscreenshot = "nodir/a.png"\n')
    assert done.returncode == 2 and "step 1: screenshot: directory 'nodir'" in done.stderr
    done = view(display_env, tmp_path, "[[step]]\nwait = 1\n", "--screenshot", "nodir/a.png")
    assert done.returncode == 2 and "--screenshot: directory 'nodir'" in done.stderr


ANIMATED = (
    SCENE_TOML.replace('kind = "box"\n', 'kind = "box"\nname = "crate"\n').replace(
        '[[lights]]\nkind = "spot"\n', '[[lights]]\nkind = "spot"\nname = "key"\n'
    )
    + """
[animation]
start = 0.0
end = 1.0
fps = 10

[[animation.tracks]]
target = "light:key"
channel = "position"
keys = [[0.0, [0.8, 2.2, 1.2]], [1.0, [-0.8, 2.2, 1.2]]]
"""
)


def test09_timeline_objects_and_lights_from_the_panel_and_the_mouse(display_env, tmp_path):
    """Play and scrub a scene file's animation, drag an object picked under the cursor,
    add and remove lights of every kind and edit them, in one session."""
    steps = """
[[step]]
set = { panel = false }
[[step]]
key = "SPACE"
[[step]]
wait = 12
[[step]]
state = "playing.json"
[[step]]
set = { playing = false, time = 0.5 }
[[step]]
state = "scrubbed.json"
[[step]]
drag = { from = [80, 72], to = [100, 72], steps = 4 }
mods = ["shift"]
[[step]]
state = "dragged.json"
[[step]]
set = { light = 0, "light.intensity" = [1.0, 2.0, 3.0] }
[[step]]
key = "F"
[[step]]
set = { fly = true }
[[step]]
key = "W"
frames = 5
[[step]]
state = "flown.json"
"""
    (tmp_path / "anim.toml").write_text(ANIMATED)
    done = view(display_env, tmp_path, steps, source="anim.toml")
    assert done.returncode == 0, done.stderr
    playing, scrubbed, dragged, flown = (
        json.loads((tmp_path / f"{n}.json").read_text())
        for n in ("playing", "scrubbed", "dragged", "flown")
    )
    # 12 frames at the scripted 60 fps: 0.2 s on, and the light moved with its track.
    assert playing["time"] == pytest.approx(13 / 60, abs=0.02)
    assert playing["lights"][0]["position"][0] < 0.8
    assert scrubbed["time"] == 0.5
    assert scrubbed["lights"][0]["position"][0] == pytest.approx(0.0, abs=1e-9)
    assert list(dragged["offsets"]) == ["1"]  # the box (the floor is mesh 0)
    assert dragged["offsets"]["1"][0][3] > 0.0  # moved to the right (+x)
    assert flown["lights"][0]["intensity"] == [1.0, 2.0, 3.0]
    assert flown["options"]["fly"] is True
    assert flown["camera"]["eye"] != dragged["camera"]["eye"]


def test10_lights_are_added_and_removed_by_kind(display_env, tmp_path):
    steps = ""
    for kind in ("spot", "point", "directional"):
        steps += f'[[step]]\nset = {{ add_light = "{kind}" }}\n'
    steps += '[[step]]\nstate = "added.json"\n[[step]]\nscreenshot = "added.png"\n'
    steps += '[[step]]\nset = { remove_light = true }\n[[step]]\nstate = "removed.json"\n'
    done = view(display_env, tmp_path, steps)
    assert done.returncode == 0, done.stderr
    added = json.loads((tmp_path / "added.json").read_text())
    removed = json.loads((tmp_path / "removed.json").read_text())
    assert [lt["kind"] for lt in added["lights"]] == ["spot", "spot", "point", "directional"]
    assert [lt["kind"] for lt in removed["lights"]] == ["spot", "spot", "point"]


def test11_what_a_session_survives_and_what_a_script_may_not_do(display_env, tmp_path):
    """A view the new stages don't make falls back to combined; zooming far out stops at
    a limit; a light dragged out of bounds is put back; bad values in a script stop it
    with one line naming the step."""
    steps = """
[[step]]
set = { panel = false, visibility = "ism" }
[[step]]
set = { view = "ism" }
[[step]]
set = { visibility = "none" }
[[step]]
scroll = -300
[[step]]
drag = { from = [80, 60], to = [80, 60000], steps = 2 }
mods = ["ctrl"]
[[step]]
state = "state.json"
"""
    done = view(display_env, tmp_path, steps)
    assert done.returncode == 0, done.stderr
    state = json.loads((tmp_path / "state.json").read_text())
    assert state["options"]["view"] == "combined"
    assert "not made by these stages" in done.stderr
    assert max(abs(v) for v in state["lights"][0]["position"]) <= 1e6
    for bad, message in (
        ('set = { "light.validate" = 1 }', "has no 'validate'"),
        ('set = { "light.position" = [0, "a", 1] }', "must be numbers"),
        ('set = { time = "abc" }', "must be a number"),
        ("set = { gi = 3 }", "true or false"),
    ):
        done = view(display_env, tmp_path, f"[[step]]\n{bad}\n")
        assert done.returncode == 2, (bad, done.stderr)
        lines = done.stderr.strip().splitlines()
        assert len(lines) == 1 and "step 1" in lines[0] and message in lines[0], done.stderr


def test12_a_light_is_picked_and_moved_by_its_marker(display_env, tmp_path):
    """With the panel shown, spot and point lights are drawn as markers; dragging one
    selects that light and moves it in the view plane."""
    from rsmgi.scene import load

    scene = load("shelf")
    w, h = 1000, 400
    cam, light = scene.camera, scene.light
    clip = cam.projection(w / h, 1e-3, None) @ cam.view() @ np.array([*light.position, 1.0])
    x, y = (clip[0] / clip[3] + 1) * w / 2, (1 - clip[1] / clip[3]) * h / 2
    steps = f"""
[[step]]
set = {{ add_light = "point" }}
[[step]]
drag = {{ from = [{x:.1f}, {y:.1f}], to = [{x + 60:.1f}, {y:.1f}], steps = 3 }}
[[step]]
state = "state.json"
"""
    (tmp_path / "actions.toml").write_text(steps)
    done = subprocess.run(
        [sys.executable, "-m", "rsmgi", "view", "shelf", "--script", "actions.toml", "--size",
         f"{w}x{h}", "--vpls", "16", "--rsm-size", "64"],
        cwd=tmp_path, env=display_env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    state = json.loads((tmp_path / "state.json").read_text())
    moved = state["lights"][0]["position"]
    assert moved[0] > light.position[0] + 0.05  # to the right, as dragged
    assert moved[1] == pytest.approx(light.position[1], abs=0.02)
    assert state["lights"][1]["kind"] == "point"  # added, then the marker drag reselected 0


@pytest.mark.parametrize("source", ["shelf", "anim.toml"])
def test13_a_saved_view_renders_as_the_viewer_showed_it(display_env, tmp_path, source):
    """ctrl+S (the script's `save`) writes the camera and lights as a scene file: a
    built-in as its base without its lights, a scene file with its animation; `rsmgi
    render` of it (at the viewer's time) is the viewer's picture."""
    (tmp_path / "anim.toml").write_text(ANIMATED)
    steps = """
[[step]]
set = { panel = false, time = 0.3 }
[[step]]
drag = { from = [60, 60], to = [90, 55], steps = 3 }
[[step]]
drag = { from = [80, 60], to = [95, 70], steps = 3 }
mods = ["ctrl"]
[[step]]
set = { add_light = "point" }
[[step]]
save = "saved.toml"
[[step]]
screenshot = "viewer.png"
"""
    if source == "shelf":
        steps = steps.replace("set = { panel = false, time = 0.3 }", "set = { panel = false }")
    done = view(display_env, tmp_path, steps, source=source)
    assert done.returncode == 0, done.stderr
    text = (tmp_path / "saved.toml").read_text()
    assert text.startswith("# Saved by rsmgi view")
    when = ["--time", "0.3"] if source == "anim.toml" else []
    render_cli(tmp_path, "saved.toml", "--out", "render.png", *when)
    assert_close(png(tmp_path / "viewer.png"), png(tmp_path / "render.png"), "saved", tmp_path)


@pytest.mark.parametrize(
    "config",
    [
        {"indirect": "interleaved", "visibility": "ism"},
        {"indirect": "splat", "clamp_distance": 0.05},
        {"indirect": "interleaved", "glossy": "on", "glossy_scale": 1.0},  # its widget too
    ],
)
def test14_every_widget_of_the_panel_draws(display_env, tmp_path, config):
    """Every section open, on an animated scene with lights of every kind: each widget
    is drawn for some frames (a wrong ImGui call fails the session). The panel scrolls
    in this small window: ImGui clips what is off screen, but every widget's call runs."""
    (tmp_path / "anim.toml").write_text(ANIMATED)
    sets = ", ".join(f"{k} = {json.dumps(v)}" for k, v in config.items())
    steps = f"""
[[step]]
set = {{ panel_open = true, add_light = "directional", vpls = 16 }}
[[step]]
set = {{ add_light = "point" }}
[[step]]
set = {{ {sets} }}
[[step]]
wait = 3
[[step]]
set = {{ light = 0, object = 1 }}
[[step]]
wait = 1
[[step]]
screenshot = "panel.png"
[[step]]
key = "P"
[[step]]
set = {{ split = true, vpls = 64 }}
[[step]]
screenshot = "split.png"
[[step]]
state = "state.json"
"""
    done = view(display_env, tmp_path, steps, "--size", "360x540", source="anim.toml")
    assert done.returncode == 0, done.stderr
    assert png(tmp_path / "panel.png").shape == (540, 360, 3)
    # Screenshots, a rebuild after them and the split view leave no GL error behind.
    state = json.loads((tmp_path / "state.json").read_text())
    assert state["config"]["vpls"] == 64 and state["options"]["split"]  # the rebuild ran
    assert state["gl_error"] == "GL_NO_ERROR"


def random_session(seed: int, steps: int = 30) -> str:
    """A seeded random script: keys, drags with any button and modifier, scrolls and
    widget changes, build-time ones included."""
    import random

    r = random.Random(seed)
    keys = ["F", "C", "V", "SPACE", "LEFT", "RIGHT", "G", "X", "O", "L", "TAB", "W", "S", "Q"]
    sets = {
        "exposure": [0.1, 1.0, 10.0], "gi_intensity": [0.0, 3.0], "seed": [0, 7],
        "clamp_distance": [0.01, 0.5], "vpls": [16, 64], "indirect": ["tiled", "interleaved",
        "splat", "splat-gs"], "visibility": ["none", "ism"], "indirect_scale": [1.0, 0.5],
        "ism_quality": ["fast", "fine"], "gbuffer": ["full", "visibility"],
        "view": ["combined", "direct", "normal", "rsm-flux", "vpls"], "split": [True, False],
        "overlay": [True, False], "panel_open": [True, False], "add_light": ["spot", "point",
        "directional"], "remove_light": [True], "vpl_sampling": ["grid", "jitter"],
    }  # fmt: skip
    out = []
    for _ in range(steps):
        mods = f'mods = ["{r.choice(["shift", "ctrl"])}"]\n' if r.random() < 0.3 else ""
        kind = r.random()
        if kind < 0.3:
            out.append(f'[[step]]\nkey = "{r.choice(keys)}"\nframes = {r.randint(1, 2)}\n' + mods)
        elif kind < 0.55:
            x, y = r.uniform(0, SIZE[0]), r.uniform(0, SIZE[1])
            dx, dy = r.uniform(-80, 80), r.uniform(-80, 80)
            button = r.choice(["left", "right", "middle"])
            out.append(
                f"[[step]]\ndrag = {{ from = [{x:.0f}, {y:.0f}], to = [{x + dx:.0f}, "
                f'{y + dy:.0f}], button = "{button}", steps = 2 }}\n' + mods
            )
        elif kind < 0.65:
            out.append(f"[[step]]\nscroll = {r.choice([-40, -1, 1, 40])}\n")
        else:
            name = r.choice(sorted(sets))
            out.append(f"[[step]]\nset = {{ {name} = {json.dumps(r.choice(sets[name]))} }}\n")
    out.append('[[step]]\nstate = "state.json"\n')
    return "\n".join(out)


@pytest.mark.parametrize("seed", [1, 2])
def test15_random_sessions_end_cleanly(display_env, tmp_path, seed):
    """Whatever a person does in any order ends in no traceback and no GL error."""
    (tmp_path / "anim.toml").write_text(ANIMATED)
    done = view(display_env, tmp_path, random_session(seed), source="anim.toml")
    assert done.returncode == 0, done.stderr
    assert "Traceback" not in done.stderr
    assert json.loads((tmp_path / "state.json").read_text())["gl_error"] == "GL_NO_ERROR"


MATERIALS_AND_NAMES = (
    ANIMATED
    + """
[materials."crate"]
albedo = [0.3, 0.3, 0.9]
"""
)


def test16_saved_views_load_whatever_was_removed_added_or_named(display_env, tmp_path):
    """Quoted keys, the animated light removed with its track, lights added under free
    names, and the viewer's own settings in [render]."""
    (tmp_path / "anim.toml").write_text(MATERIALS_AND_NAMES.replace('"crate"]', '"crate.001"]')
                                        .replace('name = "crate"', 'name = "crate.001"')
                                        .replace("object:crate", "object:crate.001"))  # fmt: skip
    steps = """
[[step]]
set = { add_light = "point" }
[[step]]
set = { light = 0, remove_light = true, exposure = 2.0 }
[[step]]
set = { add_light = "spot" }
[[step]]
key = "G"
[[step]]
save = "saved.toml"
"""
    done = view(display_env, tmp_path, steps, source="anim.toml")
    assert done.returncode == 0, done.stderr
    import tomllib

    saved = tomllib.loads((tmp_path / "saved.toml").read_text())
    assert [lt["name"] for lt in saved["lights"]] == ["light0", "light1"]
    assert saved["render"]["exposure"] == 2.0 and saved["render"]["gi_intensity"] == 0.0
    assert (saved["render"]["width"], saved["render"]["vpls"]) == (SIZE[0], 64)
    render_cli(tmp_path, "saved.toml", "--out", "r.png", same=False)  # its own [render]


def test17_offscreen_the_viewer_shows_what_a_window_shows_without_a_copy(display_env, tmp_path):
    """`--offscreen` (the GPU machine's timings) draws the panel over the display image
    itself instead of a copy of it: its screenshots, panel and split view included, are
    the window's, and a screenshot after the panel is hidden is `rsmgi render`'s image."""
    steps = """
[[step]]
screenshot = "panel.png"
[[step]]
key = "X"
[[step]]
screenshot = "split.png"
[[step]]
key = "X"
[[step]]
key = "TAB"
[[step]]
screenshot = "bare.png"
[[step]]
state = "state.json"
"""
    shots = ("panel.png", "split.png", "bare.png")
    for where, args in (("window", ()), ("offscreen", ("--offscreen",))):
        (tmp_path / where).mkdir()
        done = view(display_env, tmp_path / where, steps, *args)
        assert done.returncode == 0, done.stderr
        state = json.loads((tmp_path / where / "state.json").read_text())
        assert state["gl_error"] == "GL_NO_ERROR"
    for name in shots:
        window, offscreen = png(tmp_path / "window" / name), png(tmp_path / "offscreen" / name)
        # The panel prints each run's own fps: a few glyphs differ (mean 0.51 seen on a
        # loaded CPU, every other pixel the same); the p99.5 bound still holds the picture.
        limit = 2 * MEAN_LIMIT if name != "bare.png" else MEAN_LIMIT
        assert_close(offscreen, window, f"offscreen-{name[:-4]}", tmp_path, limit)
    panel, bare = (
        png(tmp_path / "offscreen" / "panel.png"),
        png(tmp_path / "offscreen" / "bare.png"),
    )
    assert np.abs(panel - bare).mean() > 5  # the panel was drawn, and hidden again
    render_cli(tmp_path, "offscreen/scene.toml", "--out", "render.png")
    assert_close(bare, png(tmp_path / "render.png"), "offscreen-render", tmp_path)


def test18_offscreen_a_rebuild_from_the_panel_puts_the_screenshot_off_a_frame(tmp_path):
    """A panel widget that rebuilds the stages (a build-time setting, "reload shaders")
    releases the display image that is the offscreen window mid-frame: that frame's
    screenshot is taken the next frame, of a whole picture, and no GL call touches the
    released image."""
    from rsmgi.gpu.window import OffscreenSurface
    from rsmgi.settings import RenderSettings
    from rsmgi.viewer.app import Viewer

    (tmp_path / "scene.toml").write_text(SCENE_TOML)
    surface = OffscreenSurface(SIZE)
    settings = RenderSettings.from_kwargs(vpls=64, rsm_size=256)
    viewer = Viewer(surface, str(tmp_path / "scene.toml"), settings)
    try:
        viewer.options.panel = False  # its timings change from frame to frame
        viewer.draw(1 / 60)
        viewer.request_screenshot(tmp_path / "before.png")
        viewer.draw(1 / 60)
        panel_draw = viewer.panel.draw

        def rebuilding(dt: float) -> None:
            assert viewer.rebuild(viewer.config)
            panel_draw(dt)

        viewer.panel.draw = rebuilding
        viewer.request_screenshot(tmp_path / "rebuilt.png")
        viewer.draw(1 / 60)
        assert not (tmp_path / "rebuilt.png").exists()
        viewer.panel.draw = panel_draw
        viewer.draw(1 / 60)
        assert viewer.ctx.error == "GL_NO_ERROR"
        before, rebuilt = png(tmp_path / "before.png"), png(tmp_path / "rebuilt.png")
        assert before.std() > 5
        assert_close(rebuilt, before, "offscreen-rebuilt", tmp_path)
    finally:
        viewer.release()
        surface.destroy()


def test19_width_and_height_size_the_window_as_size_does(display_env, tmp_path):
    """`rsmgi view --width W --height H` (flags `render` shares) give the window's size, as
    a scene file's [render] width and height do."""
    (tmp_path / "actions.toml").write_text("[[step]]\nwait = 1\n")
    done = subprocess.run(
        [sys.executable, "-m", "rsmgi", "view", "cornell", "--script", "actions.toml",
         *SESSION, "--width", "200", "--height", "120", "--screenshot", "w.png"],
        cwd=tmp_path, env=display_env, capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert png(tmp_path / "w.png").shape == (120, 200, 3)
    # A scene file's [render] size does the same where no flag is typed, and a flag wins.
    (tmp_path / "room.toml").write_text('base = "cornell"\n\n[render]\nwidth = 96\nheight = 64\n')
    for extra, shape in (([], (64, 96, 3)), (["--width", "80"], (64, 80, 3))):
        done = subprocess.run(
            [sys.executable, "-m", "rsmgi", "view", "room.toml", "--script", "actions.toml",
             *SESSION, *extra, "--screenshot", "f.png"],
            cwd=tmp_path, env=display_env, capture_output=True, text=True, timeout=300,
        )  # fmt: skip
        assert done.returncode == 0, done.stderr
        assert png(tmp_path / "f.png").shape == shape
