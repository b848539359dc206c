"""The MuJoCo digital twin: models, arena, scene composition, stepping and rendering. The only
package that imports mujoco for the world."""

from typing import TYPE_CHECKING

from pgswarm._lazy import lazy_exports

if TYPE_CHECKING:
    from pgswarm.models import BRICK_XML, ROBOT_XML, ModelError, brick_spec, robot_spec
    from pgswarm.sim.arena import ArenaOptions, arena_spec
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

# Public name -> the submodule that defines it, imported on first use (PEP 562), so that
# importing this package (or a light submodule of it) stays cheap.
_EXPORTS: dict[str, str] = {
    "BRICK_XML": "pgswarm.models",
    "ROBOT_XML": "pgswarm.models",
    "ArenaOptions": "pgswarm.sim.arena",
    "BrickIndex": "pgswarm.sim.scene",
    "ModelError": "pgswarm.models",
    "Placement": "pgswarm.sim.placement",
    "Renderer": "pgswarm.sim.render",
    "RobotIndex": "pgswarm.sim.scene",
    "Scene": "pgswarm.sim.scene",
    "SceneOptions": "pgswarm.sim.scene",
    "TwinRobot": "pgswarm.sim.twin_robot",
    "arena_spec": "pgswarm.sim.arena",
    "brick_spec": "pgswarm.models",
    "build_scene": "pgswarm.sim.scene",
    "camera_matrix": "pgswarm.sim.render",
    "place": "pgswarm.sim.placement",
    "project": "pgswarm.sim.render",
    "robot_spec": "pgswarm.models",
    "step_robots": "pgswarm.sim.twin_robot",
    "tag_image": "pgswarm.sim.tags",
    "tag_map": "pgswarm.sim.tags",
    "write_tag_map": "pgswarm.sim.tags",
}

if not TYPE_CHECKING:
    __getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
