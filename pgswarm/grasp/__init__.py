"""Arm skills of the PX100: mink IK on a kinematic arm model, top-down pick, carry, place.

:mod:`pgswarm.grasp.kinematics` (IK/FK) and :mod:`pgswarm.grasp.skills` (Approach, Pick, Place,
Retreat) know only :class:`pgswarm.robot.Robot` and a brick pose estimate in the robot frame, so
they run on any backend. :class:`~pgswarm.grasp.camera_estimate.CameraBrickEstimator` makes that
estimate from the robot's own camera and odometry. The grasp benchmark's runner, which wires the
twin to these skills, is :mod:`pgswarm.sim.grasp_trials`.
"""

from pgswarm.grasp.camera_estimate import CameraBrickEstimator, CameraEstimateConfig
from pgswarm.grasp.kinematics import ARM_BASE, TOOL_SITE, ArmKinematics, IKError, IKResult
from pgswarm.grasp.skills import (
    BRICK_SIZE,
    FAILURES,
    Approach,
    ArmSkill,
    BrickEstimate,
    Carry,
    GraspConfig,
    Pick,
    Place,
    Ready,
    Retreat,
    grasp_skew,
    grasp_width,
    on_its_side,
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
    "Carry",
    "GraspConfig",
    "IKError",
    "IKResult",
    "Pick",
    "Place",
    "Ready",
    "Retreat",
    "grasp_skew",
    "grasp_width",
    "on_its_side",
]
