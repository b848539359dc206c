"""Perception shared by the twin and real robots: it sees images and camera models, never their source."""

from typing import TYPE_CHECKING

from pgswarm._lazy import lazy_exports

if TYPE_CHECKING:
    from pgswarm.perception.apriltag import TagDetection, TagDetector
    from pgswarm.perception.camera import CameraIntrinsics
    from pgswarm.perception.camera_config import CameraPerceptionConfig
    from pgswarm.perception.camera_sources import CameraPerception
    from pgswarm.perception.extrinsics import camera_in_robot, robot_pose_from_camera
    from pgswarm.perception.grasp_estimate import CameraBrickEstimator, CameraEstimateConfig
    from pgswarm.perception.localization import LocalizationConfig, PoseFilter, relative_motion
    from pgswarm.perception.oracle import NoiseModel, OraclePerception
    from pgswarm.perception.pipeline import FrameBrick, PerceptionPipeline, PerceptionTick
    from pgswarm.perception.tag_map import TagMap, tag_corners_world
    from pgswarm.perception.tag_pose import CameraPoseEstimate, estimate_camera_pose

__all__ = [
    "CameraBrickEstimator",
    "CameraEstimateConfig",
    "CameraIntrinsics",
    "CameraPerception",
    "CameraPerceptionConfig",
    "CameraPoseEstimate",
    "FrameBrick",
    "LocalizationConfig",
    "NoiseModel",
    "OraclePerception",
    "PerceptionPipeline",
    "PerceptionTick",
    "PoseFilter",
    "TagDetection",
    "TagDetector",
    "TagMap",
    "camera_in_robot",
    "estimate_camera_pose",
    "relative_motion",
    "robot_pose_from_camera",
    "tag_corners_world",
]

# Public name -> the submodule that defines it, imported on first use (PEP 562), so that
# importing this package (or a light submodule of it) stays cheap.
_EXPORTS: dict[str, str] = {
    "CameraBrickEstimator": "pgswarm.perception.grasp_estimate",
    "CameraEstimateConfig": "pgswarm.perception.grasp_estimate",
    "CameraIntrinsics": "pgswarm.perception.camera",
    "CameraPerception": "pgswarm.perception.camera_sources",
    "CameraPerceptionConfig": "pgswarm.perception.camera_config",
    "FrameBrick": "pgswarm.perception.pipeline",
    "CameraPoseEstimate": "pgswarm.perception.tag_pose",
    "LocalizationConfig": "pgswarm.perception.localization",
    "NoiseModel": "pgswarm.perception.oracle",
    "OraclePerception": "pgswarm.perception.oracle",
    "PerceptionPipeline": "pgswarm.perception.pipeline",
    "PerceptionTick": "pgswarm.perception.pipeline",
    "PoseFilter": "pgswarm.perception.localization",
    "TagDetection": "pgswarm.perception.apriltag",
    "TagDetector": "pgswarm.perception.apriltag",
    "TagMap": "pgswarm.perception.tag_map",
    "camera_in_robot": "pgswarm.perception.extrinsics",
    "estimate_camera_pose": "pgswarm.perception.tag_pose",
    "relative_motion": "pgswarm.perception.localization",
    "robot_pose_from_camera": "pgswarm.perception.extrinsics",
    "tag_corners_world": "pgswarm.perception.tag_map",
}

if not TYPE_CHECKING:
    __getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
