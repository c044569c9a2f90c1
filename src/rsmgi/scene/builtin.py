"""The built-in scenes (`rsmgi scenes` lists them). Units are metres, W/sr and W/m²."""

from __future__ import annotations

from collections.abc import Callable

from ..errors import InputError
from .camera import Camera
from .lights import SpotLight
from .material import Material
from .mesh import box, quad, rotate_y, translate, uv_sphere
from .scene import Scene

WHITE = (0.8, 0.8, 0.8)
RED = (0.8, 0.1, 0.1)
BLUE = (0.1, 0.2, 0.8)
# The Cornell box reflectances as usually quoted for RGB renderers.
CB_WHITE = (0.725, 0.71, 0.68)
CB_RED = (0.63, 0.065, 0.05)
CB_GREEN = (0.14, 0.45, 0.091)


def spheres() -> Scene:
    floor = quad((-3, 0, 3), (6, 0, 0), (0, 0, -6), Material(RED, name="red"), "floor")
    white = uv_sphere(0.5, Material(WHITE, name="white"), name="white_sphere")
    white.transform = translate((-0.55, 0.5, 0.0))
    blue = uv_sphere(0.4, Material(BLUE, name="blue"), name="blue_sphere")
    blue.transform = translate((0.65, 0.4, 0.35))
    return Scene(
        [floor, white, blue],
        Camera(eye=(0.0, 1.1, 3.8), target=(0.0, 0.45, 0.0), fov_y=45.0),
        SpotLight(
            position=(0, 3, 0),
            direction=(0, -1, 0),
            intensity=(30, 30, 30),
            beam_width=30,
            cutoff=40,
        ),
        name="spheres",
        description="a white and a blue sphere on a red plane, the spot light straight above",
    )


def cornell() -> Scene:
    white, red, green = (
        Material(c, name=n) for c, n in ((CB_WHITE, "white"), (CB_RED, "red"), (CB_GREEN, "green"))
    )
    walls = [
        quad((-1, 0, 1), (2, 0, 0), (0, 0, -2), white, "floor"),
        quad((-1, 2, -1), (2, 0, 0), (0, 0, 2), white, "ceiling"),
        quad((-1, 0, -1), (2, 0, 0), (0, 2, 0), white, "back"),
        quad((-1, 0, 1), (0, 0, -2), (0, 2, 0), red, "left"),
        quad((1, 0, -1), (0, 0, 2), (0, 2, 0), green, "right"),
    ]
    short = box((0.6, 0.6, 0.6), white, "short_box")
    short.transform = translate((0.35, 0.3, 0.3)) @ rotate_y(-17)
    tall = box((0.6, 1.2, 0.6), white, "tall_box")
    tall.transform = translate((-0.35, 0.6, -0.3)) @ rotate_y(17)
    return Scene(
        [*walls, short, tall],
        Camera(eye=(0.0, 1.0, 3.4), target=(0.0, 1.0, 0.0), fov_y=40.0),
        SpotLight(
            position=(0, 1.95, 0),
            direction=(0, -1, 0),
            intensity=(10, 10, 10),
            beam_width=55,
            cutoff=70,
        ),
        name="cornell",
        description="the Cornell box with two white boxes, a spot light under the ceiling",
    )


def wall() -> Scene:
    white = Material(WHITE, name="white")
    floor = quad((-3, 0, 2), (6, 0, 0), (0, 0, -7), white, "floor")
    # The wall runs the floor's whole depth, so it splits it completely.
    divider = box((0.06, 4.0, 7.0), white, "wall")
    divider.transform = translate((0.0, 2.0, -1.5))
    left = uv_sphere(0.4, white, name="left_sphere")
    left.transform = translate((-1.2, 0.4, -0.8))
    right = uv_sphere(0.4, white, name="right_sphere")
    right.transform = translate((1.2, 0.4, -0.8))
    return Scene(
        [floor, divider, left, right],
        Camera(eye=(0.0, 1.4, 4.5), target=(0.0, 1.0, -3.0), fov_y=50.0),
        SpotLight(
            position=(-1.3, 2.2, -1.5),
            direction=(0, -1, 0),
            intensity=(20, 20, 20),
            beam_width=35,
            cutoff=45,
        ),
        name="wall",
        description="a floor split by a tall thin wall; only the left side is lit (light leaks)",
    )


SCENES: dict[str, Callable[[], Scene]] = {"spheres": spheres, "cornell": cornell, "wall": wall}


def load(name: str) -> Scene:
    try:
        return SCENES[name]()
    except KeyError:
        choices = ", ".join(SCENES)
        raise InputError(
            f"--scene: unknown scene '{name}'; choose one of {choices} (see `rsmgi scenes`)"
        ) from None
