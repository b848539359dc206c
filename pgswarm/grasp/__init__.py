"""Arm skills of the PX100: mink IK on a kinematic arm model, top-down pick, carry, place.

:mod:`pgswarm.grasp.kinematics` (IK/FK) and :mod:`pgswarm.grasp.skills` (Approach, Pick, Place,
Retreat) know only :class:`pgswarm.robot.Robot` and a brick pose estimate in the robot frame, so
they run on any backend. :mod:`pgswarm.grasp.trials` is the grasp benchmark's runner: it wires
the twin to the skills and is not imported here (it imports the world).
"""

from pgswarm.grasp.camera_estimate import CameraBrickEstimator, CameraEstimateConfig
from pgswarm.grasp.kinematics import ARM_BASE, TOOL_SITE, ArmKinematics, IKError, IKResult
from pgswarm.grasp.skills import (
    BRICK_SIZE,
    FAILURES,
    Approach,
    ArmSkill,
    BrickEstimate,
    GraspConfig,
    Pick,
    Place,
    Retreat,
    grasp_skew,
    grasp_width,
)

__all__ = [
    "ARM_BASE",
    "BRICK_SIZE",
    "FAILURES",
    "TOOL_SITE",
    "Approach",
    "ArmKinematics",
    "ArmSkill",
    "BrickEstimate",
    "CameraBrickEstimator",
    "CameraEstimateConfig",
    "GraspConfig",
    "IKError",
    "IKResult",
    "Pick",
    "Place",
    "Retreat",
    "grasp_skew",
    "grasp_width",
]
