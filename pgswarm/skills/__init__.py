"""Skills over the one robot interface: base motion with local avoidance, and RobotSkills
(:class:`pgswarm.core.skills.Skills` for one robot of any backend). The perception types it
takes (PoseSource, BrickSource, BrickObservation) live in :mod:`pgswarm.core.bricks`."""

from pgswarm.skills.base import Box, DriveConfig, LocalPlanner, Wanderer, go_to_pose, wrap
from pgswarm.skills.neighbours import NeighbourTable
from pgswarm.skills.robot_skills import (
    PERCEPTION_LEVELS,
    BrickObservation,
    BrickSource,
    PoseSource,
    RobotSkills,
    SkillsConfig,
)

__all__ = [
    "PERCEPTION_LEVELS",
    "Box",
    "BrickObservation",
    "BrickSource",
    "DriveConfig",
    "LocalPlanner",
    "NeighbourTable",
    "PoseSource",
    "RobotSkills",
    "SkillsConfig",
    "Wanderer",
    "go_to_pose",
    "wrap",
]
