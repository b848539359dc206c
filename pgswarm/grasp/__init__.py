"""Arm skills of the PX100: mink IK on a kinematic arm model, top-down pick, carry, place.

:mod:`pgswarm.grasp.kinematics` (IK/FK) and :mod:`pgswarm.grasp.skills` (Approach, Pick, Place,
Retreat) know only :class:`pgswarm.robot.Robot` and a brick pose estimate in the robot frame, so
they run on any backend. :class:`~pgswarm.perception.grasp_estimate.CameraBrickEstimator` (a
perception module) makes that estimate from the robot's own camera and odometry. The grasp
benchmark's runner, which wires the twin to these skills, is :mod:`pgswarm.sim.grasp_trials`.
"""

from typing import TYPE_CHECKING

from pgswarm._lazy import lazy_exports

if TYPE_CHECKING:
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
        TipOver,
        grasp_skew,
        grasp_width,
        on_its_end,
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
    "Carry",
    "GraspConfig",
    "IKError",
    "IKResult",
    "Pick",
    "Place",
    "Ready",
    "Retreat",
    "TipOver",
    "grasp_skew",
    "grasp_width",
    "on_its_end",
    "on_its_side",
]

# Public name -> the submodule that defines it, imported on first use (PEP 562), so that
# importing this package (or a light submodule of it) stays cheap.
_EXPORTS: dict[str, str] = {
    "ARM_BASE": "pgswarm.grasp.kinematics",
    "BRICK_SIZE": "pgswarm.grasp.skills",
    "FAILURES": "pgswarm.grasp.skills",
    "TOOL_SITE": "pgswarm.grasp.kinematics",
    "Approach": "pgswarm.grasp.skills",
    "ArmKinematics": "pgswarm.grasp.kinematics",
    "ArmSkill": "pgswarm.grasp.skills",
    "BrickEstimate": "pgswarm.grasp.skills",
    "Carry": "pgswarm.grasp.skills",
    "GraspConfig": "pgswarm.grasp.skills",
    "IKError": "pgswarm.grasp.kinematics",
    "IKResult": "pgswarm.grasp.kinematics",
    "Pick": "pgswarm.grasp.skills",
    "Place": "pgswarm.grasp.skills",
    "Ready": "pgswarm.grasp.skills",
    "Retreat": "pgswarm.grasp.skills",
    "TipOver": "pgswarm.grasp.skills",
    "grasp_skew": "pgswarm.grasp.skills",
    "grasp_width": "pgswarm.grasp.skills",
    "on_its_end": "pgswarm.grasp.skills",
    "on_its_side": "pgswarm.grasp.skills",
}

if not TYPE_CHECKING:
    __getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
