"""Perception shared by the twin and real robots: it sees images and camera models, never their source."""

from pgswarm.perception.apriltag import TagDetection, TagDetector
from pgswarm.perception.camera import CameraIntrinsics
from pgswarm.perception.extrinsics import camera_in_robot, robot_pose_from_camera
from pgswarm.perception.localization import LocalizationConfig, PoseFilter, relative_motion
from pgswarm.perception.oracle import NoiseModel, OraclePerception
from pgswarm.perception.pipeline import PerceptionPipeline, PerceptionTick
from pgswarm.perception.tag_map import TagMap, tag_corners_world
from pgswarm.perception.tag_pose import CameraPoseEstimate, estimate_camera_pose

__all__ = [
    "CameraIntrinsics",
    "CameraPoseEstimate",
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
