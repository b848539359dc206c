"""Where the twin's MJCF models live, how to load them as specs, and the constants they encode.

The models themselves are data shipped inside the package (:mod:`pgswarm.assets`):
``pgswarm/assets/models/locobot_px100/locobot_px100.xml`` (the LoCoBot PX100, Kobuki base) and
``pgswarm/assets/models/duplo/duplo_2x4.xml`` (a Duplo 2x4 brick); their READMEs give every
number's source. This module hands them out as :class:`mujoco.MjSpec` objects so that a scene can
be composed with ``frame.attach_body(spec.body("base"), prefix="r0/")`` and repeats, in Python,
the physical facts its callers use (wheel geometry for twist -> wheel speeds, brick size, gripper
range), which are defined once in :mod:`pgswarm.facts`; tests/test_facts.py and tests/test_models.py
check them against the compiled models.
"""

from __future__ import annotations

from pathlib import Path

import mujoco

from pgswarm.assets import asset_dir
from pgswarm.errors import ConfigError, choices
from pgswarm.facts import (
    ARM_JOINTS,
    ARM_VELOCITY_LIMIT,
    BRICK_HALF_SIZE,
    BRICK_MASS,
    CAMERA_FOVY,
    CAMERA_RESOLUTION,
    GRIPPER_CLOSED,
    GRIPPER_OPEN,
    WHEEL_RADIUS,
    WHEEL_SEPARATION,
)

__all__ = [
    "ARM_JOINTS",
    "ARM_VELOCITY_LIMIT",
    "BRICK_COLORS",
    "BRICK_HALF_SIZE",
    "BRICK_MASS",
    "BRICK_SCENE_XML",
    "BRICK_XML",
    "CAMERA_FOVY",
    "CAMERA_RESOLUTION",
    "GRIPPER_CLOSED",
    "GRIPPER_OPEN",
    "MODELS_DIR",
    "ROBOT_SCENE_XML",
    "ROBOT_XML",
    "WHEEL_RADIUS",
    "WHEEL_SEPARATION",
    "ModelError",
    "brick_spec",
    "robot_spec",
    "wheel_speeds",
]

MODELS_DIR: Path = asset_dir("models")
"""The package's ``pgswarm/assets/models/`` folder (one sub-folder per asset), found through
importlib.resources, so an installed wheel has it too."""

ROBOT_XML: Path = MODELS_DIR / "locobot_px100" / "locobot_px100.xml"
ROBOT_SCENE_XML: Path = MODELS_DIR / "locobot_px100" / "scene.xml"
BRICK_XML: Path = MODELS_DIR / "duplo" / "duplo_2x4.xml"
BRICK_SCENE_XML: Path = MODELS_DIR / "duplo" / "scene.xml"

BRICK_COLORS: tuple[str, ...] = ("red", "yellow", "green", "white")
"""Materials defined in the brick model; :func:`brick_spec` picks one."""


class ModelError(ConfigError):
    """A model was asked for with a bad option (unknown colour, bad camera resolution)."""


def robot_spec(*, camera_resolution: tuple[int, int] = CAMERA_RESOLUTION) -> mujoco.MjSpec:
    """Load the LoCoBot PX100 as a fresh, uncompiled spec.

    Args:
        camera_resolution: (width, height) of the ``camera`` [px]. The scene that renders it
            must allow an offscreen buffer at least this large (``visual.global.offwidth``).

    Returns:
        A new :class:`mujoco.MjSpec` whose top-level body is ``base`` (freejoint ``base_free``).

    Raises:
        ModelError: if the resolution is not two positive integers.
    """
    width, height = camera_resolution
    if not (isinstance(width, int) and isinstance(height, int) and width > 0 and height > 0):
        raise ModelError(
            f"camera_resolution must be two positive integers (width, height), got "
            f"{camera_resolution!r}",
            ROBOT_XML,
            "camera.resolution",
        )
    spec = mujoco.MjSpec.from_file(str(ROBOT_XML))
    spec.camera("camera").resolution = [width, height]
    return spec


def brick_spec(color: str = "red") -> mujoco.MjSpec:
    """Load one Duplo 2x4 brick as a fresh, uncompiled spec, coloured ``color``.

    Args:
        color: one of :data:`BRICK_COLORS`.

    Returns:
        A new :class:`mujoco.MjSpec` whose body ``brick`` (freejoint ``brick_free``) has every
        geom, collision box and visual studs, in material ``color``.

    Raises:
        ModelError: if ``color`` is not one of :data:`BRICK_COLORS`.
    """
    if color not in BRICK_COLORS:
        raise ModelError(
            f"unknown brick colour {color!r}; colours: {choices(BRICK_COLORS)}",
            BRICK_XML,
            "material",
        )
    spec = mujoco.MjSpec.from_file(str(BRICK_XML))
    for geom in spec.geoms:
        geom.material = color
    return spec


def wheel_speeds(linear: float, angular: float) -> tuple[float, float]:
    """Wheel angular velocities that realise a base twist (differential drive, no slip).

    Args:
        linear: forward speed of the base [m/s].
        angular: yaw rate of the base, counter-clockwise seen from above [rad/s].

    Returns:
        (left, right) wheel speeds [rad/s], the targets of the ``left_wheel`` and
        ``right_wheel`` velocity actuators.
    """
    half = 0.5 * WHEEL_SEPARATION * angular
    return (linear - half) / WHEEL_RADIUS, (linear + half) / WHEEL_RADIUS
