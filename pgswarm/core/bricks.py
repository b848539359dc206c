"""What brick and pose perception report to the skills, whatever produced it.

:class:`BrickEstimate` is a brick's pose in the robot frame (what the arm skills aim at);
:class:`BrickObservation` one brick as a :class:`BrickSource` reports it; :class:`PoseSource`
and :class:`BrickSource` are what :class:`pgswarm.skills.RobotSkills` takes, at one of the
named :data:`PERCEPTION_LEVELS`. Camera perception (pgswarm.perception) and the twin's oracle
sources implement them; a real robot's camera perception is the same code as the twin's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, NamedTuple, Protocol, get_args

import numpy as np

from pgswarm.facts import BRICK_SIZE  # re-exported: short side, long side, height [m]

LYING_Z_MAX = 0.025
"""Highest centre [m] of a brick lying on the floor itself: flat (9.6 mm up) or on its side
(15.9 mm), a little tilted at most. A brick seen higher (but not held) rests on another brick
or stands on its end: it fills no slot, and once picked it is set down as a flat one."""

__all__ = [
    "BRICK_SIZE",
    "LYING_Z_MAX",
    "PERCEPTION_LEVELS",
    "BrickEstimate",
    "BrickObservation",
    "BrickSource",
    "PerceptionLevel",
    "PoseSource",
]

PerceptionLevel = Literal["oracle", "camera", "truth"]
"""Named perception options: ground truth through the twin's oracle accessors plus the noise model
fitted from the camera pipeline (``oracle``), the camera (``camera``), or noise-free ground truth
for debugging (``truth``)."""
PERCEPTION_LEVELS: tuple[PerceptionLevel, ...] = get_args(PerceptionLevel)


@dataclass(frozen=True)
class BrickEstimate:
    """A brick's pose in the robot frame: centre x, y, z [m] and the yaw of its long axis [rad]."""

    x: float
    y: float
    z: float
    yaw: float

    @classmethod
    def from_array(cls, pose: np.ndarray | tuple[float, ...]) -> BrickEstimate:
        """From (4,) x, y, z [m], yaw [rad]."""
        x, y, z, yaw = (float(v) for v in pose)
        return cls(x, y, z, yaw)


class BrickObservation(NamedTuple):
    """One brick as a brick source reports it.

    handle: stable id; colour: one of BRICK_COLORS; x, y, z: centre in the world [m];
    local: pose in the robot frame (for the arm skills).
    """

    handle: int
    colour: str
    x: float
    y: float
    z: float
    local: BrickEstimate


class PoseSource(Protocol):
    """Where the robot believes it is."""

    perception: PerceptionLevel

    def pose(self) -> tuple[float, float, float]:
        """Pose estimate (x [m], y [m], heading [rad]) in the arena frame."""
        ...


class BrickSource(Protocol):
    """What the robot's brick perception reports.

    Grasp sessions: the skills call :meth:`begin_grasp` before a pick's first
    :meth:`estimate` call and :meth:`end_grasp` when the pick program finishes, whether it
    succeeded, failed or was cancelled (another skill asked for, or the behaviour halted). A
    camera source holds its camera on the brick in between (the estimates are then fresh
    fits); oracle sources implement both as no-ops.
    """

    perception: PerceptionLevel

    def observe(self) -> list[BrickObservation]:
        """Bricks the perception reports now (RobotSkills applies range and field of view)."""
        ...

    def estimate(self, handle: int) -> BrickEstimate | None:
        """Fresh robot-frame pose of brick ``handle``, or None when it is not seen. (Outside a
        grasp session on ``handle`` a camera source answers from its tracks.)"""
        ...

    def begin_grasp(self, handle: int) -> None:
        """A pick of brick ``handle`` starts: its estimate() calls follow, until
        :meth:`end_grasp`. A second begin ends a session on another brick."""
        ...

    def end_grasp(self) -> None:
        """The pick program finished (success or not); no-op without a session."""
        ...
