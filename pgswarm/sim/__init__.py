"""The MuJoCo digital twin: models, scene composition, stepping. The only package that imports
mujoco for the world."""

from pgswarm.sim.models import BRICK_XML, ROBOT_XML, ModelError, brick_spec, robot_spec

__all__ = ["BRICK_XML", "ROBOT_XML", "ModelError", "brick_spec", "robot_spec"]
