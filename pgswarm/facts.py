"""Physical facts of the LoCoBot PX100, its RealSense D435 camera and a Duplo 2x4 brick.

Each number is defined here once; every other module imports it from here (``pgswarm.models``,
``pgswarm.robot`` and ``pgswarm.core.bricks`` re-export the ones their callers use). Sources:
``ref:N`` is line N of ../shared/reference/locobot_px100.md (which names the public file each
fact came from); the model READMEs (pgswarm/assets/models/locobot_px100/README.md and
.../duplo/README.md) give the derivation of the MJCF from them. tests/test_facts.py checks every
fact against the compiled models and against the reference file.

This module is pure Python: it imports nothing but the standard library (tests/test_layers.py).
"""

from __future__ import annotations

import math

__all__ = [
    "ARM_BASE",
    "ARM_JOINTS",
    "ARM_LIMITS",
    "ARM_VELOCITY_LIMIT",
    "BASE_RADIUS",
    "BRICK_HALF_DIAGONAL",
    "BRICK_HALF_SIZE",
    "BRICK_MASS",
    "BRICK_REST_Z",
    "BRICK_SIZE",
    "CAMERA_FOVY",
    "CAMERA_RESOLUTION",
    "GRIPPER_CLOSED",
    "GRIPPER_OPEN",
    "GRIPPER_OPENING",
    "PAN_TILT_LIMITS",
    "WHEEL_RADIUS",
    "WHEEL_SEPARATION",
]

# ------------------------------------------------------------------------------ base

BASE_RADIUS: float = 0.178
"""Radius of the Kobuki base's collision cylinder [m] (diameter 0.356 m): the robot's footprint
and bumper (ref:30, locobot_kobuki.urdf.xacro)."""

WHEEL_RADIUS: float = 0.035
"""Drive wheel radius [m] (Kobuki; ref:31)."""
WHEEL_SEPARATION: float = 0.23
"""Distance between the drive wheels' contact points [m] (Kobuki, wheels at y = +-0.115; ref:31)."""

# ------------------------------------------------------------------------------- arm

ARM_JOINTS: tuple[str, ...] = ("waist", "shoulder", "elbow", "wrist_angle")
"""The PX100 arm's joints, base to tip (ref:14); each has a position actuator of the same name."""
ARM_BASE: tuple[float, float] = (0.111126, 0.0)
"""(x, y) of the arm's waist axis in the robot frame [m] (plate -> arm_base_link; ref:34)."""
ARM_LIMITS: dict[str, tuple[float, float]] = {
    "waist": (-(math.pi - 1e-5), math.pi - 1e-5),
    "shoulder": (math.radians(-111), math.radians(107)),
    "elbow": (math.radians(-121), math.radians(92)),
    "wrist_angle": (math.radians(-100), math.radians(123)),
}
"""Position limits of the arm joints, (lower, upper) [rad] (px100.urdf.xacro; ref:17)."""
ARM_VELOCITY_LIMIT: float = math.pi
"""URDF velocity limit of every arm joint and of pan/tilt [rad/s] (ref:18, ref:36). MuJoCo does
not enforce joint velocity limits: whoever streams position targets rate-limits them to this."""

GRIPPER_OPENING: tuple[float, float] = (0.030, 0.074)
"""(closed, open) distance between the fingers [m] (ref:22)."""
GRIPPER_OPEN: float = 0.037
"""Left finger position when fully open [m]: the ``gripper`` actuator's upper target (ref:22;
opening 74 mm, right finger mirrored)."""
GRIPPER_CLOSED: float = 0.015
"""Left finger position when fully closed [m]: the ``gripper`` actuator's lower target (ref:22;
opening 30 mm)."""

# ----------------------------------------------------------------------- camera head

PAN_TILT_LIMITS: dict[str, tuple[float, float]] = {
    "pan": (-math.pi / 2, math.pi / 2),
    "tilt": (-math.pi / 2, math.radians(75)),
}
"""Position limits of the camera's pan and tilt joints, (lower, upper) [rad] (ref:36)."""
CAMERA_FOVY: float = 42.0
"""Vertical field of view of the ``camera`` [deg] (RealSense D435 colour stream, V42; ref:43)."""
CAMERA_RESOLUTION: tuple[int, int] = (640, 480)
"""Default (width, height) of the ``camera`` [px] (the ROS sim camera's 640x480; ref:46)."""

# ----------------------------------------------------------------------------- brick

BRICK_SIZE: tuple[float, float, float] = (0.0318, 0.0636, 0.0192)
"""Duplo 2x4 collision box: short side, long side, height [m] (31.8 x 63.6 x 19.2 mm; ref:63)."""
BRICK_HALF_SIZE: tuple[float, float, float] = (0.0159, 0.0318, 0.0096)
"""Half-sizes of the brick's collision box along its body x, y, z [m] (the short side is x, the
long side y): exactly half of :data:`BRICK_SIZE` (ref:63, duplo2x4.xml)."""
BRICK_REST_Z: float = BRICK_HALF_SIZE[2]
"""Height of a brick's centre above the floor when it rests flat (studs up) [m] (9.6 mm; ref:63)."""
BRICK_HALF_DIAGONAL: float = 0.0356
"""Half the diagonal of a brick's footprint, hypot(15.9, 31.8) mm = 35.55 mm rounded up [m]
(derived from ref:63): the farthest a brick reaches from its centre in the plane."""
BRICK_MASS: float = 0.0123
"""Mass of one 2x4 brick [kg] (~12.3 g from dm_control's densities; ref:65)."""
