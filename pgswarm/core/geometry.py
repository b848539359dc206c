"""Planar geometry shared by every layer: angle wrapping and robot <-> world frame transforms.

A pose is (x [m], y [m], yaw [rad]) of a frame in its parent (the world, the arena, the
odometry frame); a point's "local" coordinates are in the robot frame (x ahead, y to the left).
Pure Python (``math`` only); the expressions are the ones the layers used before they were
gathered here, so results are unchanged bit for bit. :func:`wrap` also takes numpy scalars and
arrays (numpy's ``%`` has the same semantics as Python's).
"""

from __future__ import annotations

import math
from typing import TypeVar

__all__ = ["compose", "half_wrap", "to_local", "to_world", "wrap"]

_A = TypeVar("_A")


def wrap(angle: _A) -> _A:
    """Angle wrapped to [-pi, pi) [rad] (a float, a numpy scalar or an array of them)."""
    return (angle + math.pi) % (2 * math.pi) - math.pi  # type: ignore[operator, return-value]


def half_wrap(angle: float) -> float:
    """Angle modulo pi into (-pi/2, pi/2] [rad] (a brick's long axis has no direction)."""
    a = (angle + math.pi / 2) % math.pi - math.pi / 2
    return math.pi / 2 if a == -math.pi / 2 else a


def to_world(pose: tuple[float, float, float], local: tuple[float, float]) -> tuple[float, float]:
    """Point ``local`` (x, y) [m] in the frame at ``pose`` -> the pose's parent frame [m]."""
    x, y, h = pose
    c, s = math.cos(h), math.sin(h)
    return (x + c * local[0] - s * local[1], y + s * local[0] + c * local[1])


def to_local(pose: tuple[float, float, float], point: tuple[float, float]) -> tuple[float, float]:
    """Point (x, y) [m] in the pose's parent frame -> the frame at ``pose`` [m]."""
    x, y, h = pose
    c, s = math.cos(h), math.sin(h)
    dx, dy = point[0] - x, point[1] - y
    return (c * dx + s * dy, -s * dx + c * dy)


def compose(
    pose: tuple[float, float, float], rel: tuple[float, float, float]
) -> tuple[float, float, float]:
    """``pose`` composed with a pose ``rel`` (x, y [m], yaw [rad]) expressed in pose's frame."""
    x, y = to_world(pose, (rel[0], rel[1]))
    return (x, y, wrap(pose[2] + rel[2]))
