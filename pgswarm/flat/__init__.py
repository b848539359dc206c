"""The fast 2D flat world (MASON-style continuous space) for the paper's large sweeps."""

from pgswarm.flat.world import LOCOBOT_RADIUS, FlatConfig, FlatRobot, FlatWorld, WorldError

__all__ = ["LOCOBOT_RADIUS", "FlatConfig", "FlatRobot", "FlatWorld", "WorldError"]
