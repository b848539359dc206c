"""Perception shared by the twin and real robots: it sees images and camera models, never their source."""

from pgswarm.perception.apriltag import TagDetection, TagDetector
from pgswarm.perception.camera import CameraIntrinsics
from pgswarm.perception.tag_map import TagMap, tag_corners_world
from pgswarm.perception.tag_pose import CameraPoseEstimate, estimate_camera_pose

__all__ = [
    "CameraIntrinsics",
    "CameraPoseEstimate",
    "TagDetection",
    "TagDetector",
    "TagMap",
    "estimate_camera_pose",
    "tag_corners_world",
]
