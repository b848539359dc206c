"""Where the LoCoBot's colour camera is on the robot, as a function of the pan and tilt angles.

The chain follows the Interbotix LoCoBot description (Kobuki version; facts and sources in
../shared/reference/locobot_px100.md): base_footprint -> base_link (z 0.0102) -> camera tower
(-0.023997, 0, 0.08823) -> pan joint (0.047228, 0, 0.38425), axis z -> tilt joint
(0.025034, 0, 0.019), axis y -> camera_locobot_link (0.05318, 0.0175, 0). ROS link frames are
x forward, y left, z up; the optical frame that images and OpenCV use is x right, y down,
z forward.

Frames: the robot frame is base_footprint (on the floor, x forward, z up).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "BASE_LINK_Z",
    "CAMERA_FROM_TILT",
    "OPTICAL_FROM_LINK",
    "PAN_FROM_TOWER",
    "TILT_FROM_PAN",
    "TOWER_FROM_BASE_LINK",
    "camera_in_robot",
    "robot_pose_from_camera",
]

BASE_LINK_Z = 0.0102
TOWER_FROM_BASE_LINK = np.array([-0.023997, 0.0, 0.08823])
PAN_FROM_TOWER = np.array([0.047228, 0.0, 0.38425])
TILT_FROM_PAN = np.array([0.025034, 0.0, 0.019])
CAMERA_FROM_TILT = np.array([0.05318, 0.0175, 0.0])
# Columns: the optical frame's x (right), y (down), z (forward) in the ROS link frame.
OPTICAL_FROM_LINK = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


def _rot_z(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _rot_y(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def camera_in_robot(pan: float, tilt: float) -> tuple[np.ndarray, np.ndarray]:
    """Optical camera frame in the robot frame.

    pan, tilt: joint angles [rad] (positive tilt looks down, as the URDF's y axis gives).
    Returns (R (3, 3) robot <- optical camera, p (3,) camera origin in the robot frame [m]).
    """
    p = np.array([0.0, 0.0, BASE_LINK_Z]) + TOWER_FROM_BASE_LINK + PAN_FROM_TOWER
    r = _rot_z(pan)
    p = p + r @ TILT_FROM_PAN
    r = r @ _rot_y(tilt)
    p = p + r @ CAMERA_FROM_TILT
    return r @ OPTICAL_FROM_LINK, p


def robot_pose_from_camera(
    camera_rotation: np.ndarray, camera_position: np.ndarray, pan: float, tilt: float
) -> np.ndarray:
    """Planar robot pose from the camera's world pose and the pan/tilt angles.

    camera_rotation: (3, 3) world <- optical camera; camera_position: (3,) [m].
    Returns (3,) [x [m], y [m], yaw [rad]] of base_footprint in the world.
    """
    r_rc, p_rc = camera_in_robot(pan, tilt)
    r_wr = camera_rotation @ r_rc.T
    p_wr = camera_position - r_wr @ p_rc
    yaw = float(np.arctan2(r_wr[1, 0], r_wr[0, 0]))
    return np.array([p_wr[0], p_wr[1], yaw])
