"""ROS 2 message values as plain dicts (what the CDR encoder takes), and back.

Builders for the shipped types (:mod:`pgswarm.telemetry.schemas`): stamps, headers, planar
poses as quaternions, images from arrays, camera info from a (3, 3) camera matrix. Readers turn
decoded messages (objects with attributes, as mcap_ros2 and rosbags give them) back into arrays.
Times are simulated seconds since the run started [s], stored as ``builtin_interfaces/Time``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from pgswarm.errors import PgswarmError

__all__ = [
    "camera_info",
    "compressed_image",
    "cov36",
    "header",
    "image",
    "image_array",
    "ns_of",
    "odometry",
    "pose_msg",
    "quat_yaw",
    "quaternion",
    "stamp_of",
    "time_msg",
    "to_ns",
    "transform",
    "yaw_of",
]


def to_ns(stamp: float) -> int:
    """Seconds [s] -> integer nanoseconds (rounded), the MCAP log time."""
    return round(stamp * 1e9)


def time_msg(stamp: float) -> dict[str, int]:
    """``builtin_interfaces/Time`` of ``stamp`` [s]."""
    ns = to_ns(stamp)
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def stamp_of(msg: Any) -> float:
    """Seconds [s] of a decoded ``builtin_interfaces/Time`` (attributes sec, nanosec)."""
    return float(msg.sec) + float(msg.nanosec) * 1e-9


def header(stamp: float, frame_id: str) -> dict[str, Any]:
    """``std_msgs/Header``."""
    return {"stamp": time_msg(stamp), "frame_id": frame_id}


def quaternion(yaw: float) -> dict[str, float]:
    """``geometry_msgs/Quaternion`` of a rotation by ``yaw`` [rad] about z."""
    return {"x": 0.0, "y": 0.0, "z": math.sin(yaw / 2), "w": math.cos(yaw / 2)}


def quat_yaw(q: Any) -> float:
    """Yaw [rad] of a decoded quaternion (attributes x, y, z, w)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def yaw_of(rotation: np.ndarray) -> float:
    """Yaw [rad] of a (3, 3) rotation's x axis in the xy plane."""
    return math.atan2(float(rotation[1, 0]), float(rotation[0, 0]))


def matrix_quaternion(r: np.ndarray) -> dict[str, float]:
    """``geometry_msgs/Quaternion`` of a (3, 3) rotation matrix."""
    m = np.asarray(r, float)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        w, x, y, z = (
            0.25 * s,
            (m[2, 1] - m[1, 2]) / s,
            (m[0, 2] - m[2, 0]) / s,
            (m[1, 0] - m[0, 1]) / s,
        )
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2]) * 2
        w, x, y, z = (
            (m[2, 1] - m[1, 2]) / s,
            0.25 * s,
            (m[0, 1] + m[1, 0]) / s,
            (m[0, 2] + m[2, 0]) / s,
        )
    elif m[1, 1] > m[2, 2]:
        s = math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2]) * 2
        w, x, y, z = (
            (m[0, 2] - m[2, 0]) / s,
            (m[0, 1] + m[1, 0]) / s,
            0.25 * s,
            (m[1, 2] + m[2, 1]) / s,
        )
    else:
        s = math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1]) * 2
        w, x, y, z = (
            (m[1, 0] - m[0, 1]) / s,
            (m[0, 2] + m[2, 0]) / s,
            (m[1, 2] + m[2, 1]) / s,
            0.25 * s,
        )
    return {"x": float(x), "y": float(y), "z": float(z), "w": float(w)}


def pose_msg(x: float, y: float, yaw: float, z: float = 0.0) -> dict[str, Any]:
    """``geometry_msgs/Pose`` of a planar pose (x, y [m], yaw [rad]) at height z [m]."""
    return {
        "position": {"x": float(x), "y": float(y), "z": float(z)},
        "orientation": quaternion(float(yaw)),
    }


def transform(
    stamp: float,
    parent: str,
    child: str,
    xyz: Sequence[float],
    rotation: Mapping[str, float],
) -> dict[str, Any]:
    """``geometry_msgs/TransformStamped``: ``child`` in ``parent`` at ``xyz`` [m]."""
    return {
        "header": header(stamp, parent),
        "child_frame_id": child,
        "transform": {
            "translation": {"x": float(xyz[0]), "y": float(xyz[1]), "z": float(xyz[2])},
            "rotation": dict(rotation),
        },
    }


def cov36(std: Sequence[float] | None) -> list[float]:
    """A 6x6 row-major covariance with (x, y, yaw) variances from std (zeros when None)."""
    cov = [0.0] * 36
    if std is not None:
        cov[0], cov[7], cov[35] = (float(s) ** 2 for s in std)
    return cov


def odometry(
    stamp: float,
    frame: str,
    child: str,
    pose: Sequence[float],
    twist: Sequence[float],
    std: Sequence[float] | None = None,
) -> dict[str, Any]:
    """``nav_msgs/Odometry``: planar pose (x, y [m], yaw [rad]) of ``child`` in ``frame``, body
    twist (v [m/s], w [rad/s]), optional (3,) std of the pose [m, m, rad]."""
    return {
        "header": header(stamp, frame),
        "child_frame_id": child,
        "pose": {"pose": pose_msg(pose[0], pose[1], pose[2]), "covariance": cov36(std)},
        "twist": {
            "twist": {
                "linear": {"x": float(twist[0]), "y": 0.0, "z": 0.0},
                "angular": {"x": 0.0, "y": 0.0, "z": float(twist[1])},
            },
            "covariance": [0.0] * 36,
        },
    }


def imu(stamp: float, frame: str, yaw_rate: float, yaw: float | None) -> dict[str, Any]:
    """``sensor_msgs/Imu`` as a Kobuki publishes it: the yaw rate [rad/s] about z, and the
    on-board integrated yaw [rad] as orientation (``orientation_covariance[0] = -1``, the ROS
    convention for "not provided", when ``yaw`` is None); no linear acceleration (its
    covariance[0] = -1)."""
    unknown = [-1.0] + [0.0] * 8
    return {
        "header": header(stamp, frame),
        "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 0.0} if yaw is None else quaternion(yaw),
        "orientation_covariance": unknown if yaw is None else [0.0] * 9,
        "angular_velocity": {"x": 0.0, "y": 0.0, "z": float(yaw_rate)},
        "angular_velocity_covariance": [0.0] * 9,
        "linear_acceleration": {"x": 0.0, "y": 0.0, "z": 0.0},
        "linear_acceleration_covariance": unknown,
    }


def image(stamp: float, frame: str, array: np.ndarray) -> dict[str, Any]:
    """``sensor_msgs/Image`` of an (H, W, 3) uint8 RGB array (``rgb8``), an (H, W) float32 depth
    [m] (``32FC1``) or an (H, W) uint16 depth [mm] (``16UC1``); little-endian, lossless."""
    a = np.ascontiguousarray(array)
    if a.dtype == np.uint8 and a.ndim == 3 and a.shape[2] == 3:
        encoding = "rgb8"
    elif a.dtype == np.float32 and a.ndim == 2:
        encoding = "32FC1"
    elif a.dtype == np.uint16 and a.ndim == 2:
        encoding = "16UC1"
    else:
        raise PgswarmError(
            f"image arrays must be (H, W, 3) uint8, (H, W) float32 or (H, W) uint16; got "
            f"{a.shape} {a.dtype}"
        )
    a = a.astype(a.dtype.newbyteorder("<"), copy=False)
    h, w = a.shape[:2]
    return {
        "header": header(stamp, frame),
        "height": h,
        "width": w,
        "encoding": encoding,
        "is_bigendian": 0,
        "step": a.strides[0],
        "data": a.tobytes(),
    }


_ENCODINGS: dict[str, tuple[str, int]] = {
    "rgb8": ("u1", 3),
    "bgr8": ("u1", 3),
    "rgba8": ("u1", 4),
    "bgra8": ("u1", 4),
    "mono8": ("u1", 1),
    "32FC1": ("f4", 1),
    "16UC1": ("u2", 1),
    "mono16": ("u2", 1),
}


def image_array(msg: Any) -> np.ndarray:
    """The array of a decoded ``sensor_msgs/Image``: (H, W, 3) uint8 RGB for colour encodings
    (bgr/rgba converted), (H, W) float32 [m] for depth (``16UC1`` millimetres converted).

    Raises:
        PgswarmError: an encoding not in rgb8, bgr8, rgba8, bgra8, mono8, 32FC1, 16UC1, mono16.
    """
    enc = str(msg.encoding)
    if enc not in _ENCODINGS:
        raise PgswarmError(f"unsupported image encoding {enc!r}; supported: {sorted(_ENCODINGS)}")
    kind, channels = _ENCODINGS[enc]
    dtype = np.dtype(kind).newbyteorder(">" if msg.is_bigendian else "<")
    h, w, step = int(msg.height), int(msg.width), int(msg.step)
    raw = np.frombuffer(bytes(msg.data), dtype=np.uint8)[: h * step].reshape(h, step)
    row = w * channels * dtype.itemsize
    arr = (
        raw[:, :row].copy().view(dtype).reshape(h, w, channels)
        if channels > 1
        else (raw[:, :row].copy().view(dtype).reshape(h, w))
    )
    arr = arr.astype(dtype.newbyteorder("="), copy=False)
    if enc.startswith("bgr"):
        arr = arr[..., [2, 1, 0]]
    elif enc == "rgba8":
        arr = arr[..., :3]
    if enc in ("16UC1", "mono16"):
        return (arr.astype(np.float32) / 1000.0).astype(np.float32)
    if enc == "mono8":
        return np.repeat(arr[..., None], 3, axis=2)
    return np.ascontiguousarray(arr)


def compressed_image(
    stamp: float, frame: str, rgb: np.ndarray, quality: int = 85
) -> dict[str, Any]:
    """``sensor_msgs/CompressedImage`` (``jpeg``) of an (H, W, 3) uint8 RGB array."""
    import io

    from PIL import Image as PILImage

    buf = io.BytesIO()
    PILImage.fromarray(np.ascontiguousarray(rgb)).save(buf, format="JPEG", quality=quality)
    return {"header": header(stamp, frame), "format": "jpeg", "data": buf.getvalue()}


def camera_info(stamp: float, frame: str, k: np.ndarray, width: int, height: int) -> dict[str, Any]:
    """``sensor_msgs/CameraInfo`` of a pinhole camera without distortion: K (3, 3) [px]."""
    kk = [float(v) for v in np.asarray(k, float).reshape(9)]
    return {
        "header": header(stamp, frame),
        "height": int(height),
        "width": int(width),
        "distortion_model": "plumb_bob",
        "d": [0.0] * 5,
        "k": kk,
        "r": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        "p": [kk[0], kk[1], kk[2], 0.0, kk[3], kk[4], kk[5], 0.0, kk[6], kk[7], kk[8], 0.0],
        "binning_x": 0,
        "binning_y": 0,
        "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0, "do_rectify": False},
    }


def ns_of(robot_id: str) -> str:
    """The ROS 2 namespace of a robot: ``r0`` -> ``locobot1``, ``r3`` -> ``locobot4`` (robot
    ``r<i>`` is ``locobot<i+1>``, as a fleet numbers its LoCoBots from 1); an id that is not
    ``r<digits>`` is its own namespace."""
    if robot_id[:1] == "r" and robot_id[1:].isdigit():
        return f"locobot{int(robot_id[1:]) + 1}"
    return robot_id
