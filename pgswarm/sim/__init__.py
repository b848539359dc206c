"""The MuJoCo digital twin: models, arena, scene composition, stepping and rendering. The only
package that imports mujoco for the world."""

from pgswarm.sim.arena import ArenaOptions, arena_spec
from pgswarm.sim.models import BRICK_XML, ROBOT_XML, ModelError, brick_spec, robot_spec
from pgswarm.sim.placement import Placement, place
from pgswarm.sim.render import Renderer, camera_matrix, project
from pgswarm.sim.scene import BrickIndex, RobotIndex, Scene, SceneOptions, build_scene
from pgswarm.sim.tags import tag_image, tag_map, write_tag_map
from pgswarm.sim.twin_robot import TwinRobot, step_robots

__all__ = [
    "BRICK_XML",
    "ROBOT_XML",
    "ArenaOptions",
    "BrickIndex",
    "ModelError",
    "Placement",
    "Renderer",
    "RobotIndex",
    "Scene",
    "SceneOptions",
    "TwinRobot",
    "arena_spec",
    "brick_spec",
    "build_scene",
    "camera_matrix",
    "place",
    "project",
    "robot_spec",
    "step_robots",
    "tag_image",
    "tag_map",
    "write_tag_map",
]
