"""Hand-written CDR encoders for the recorded types written most (the 3D scene, /tf, odometry,
joint states, pose estimates, commands).

mcap-ros2-support's dynamic encoder walks every field in Python (about 2 us a float): a scene
of 256 bricks took ~50 ms to encode. These encoders pack the same dicts with one ``struct``
call per primitive, and give byte-identical output (tests/telemetry/test_fastcdr.py checks them
against mcap-ros2-support on the same messages). CDR here is the ROS 2 default: XCDR1 little
endian, the 4-byte encapsulation header ``00 01 00 00``, primitives aligned to their size from
the end of that header, strings as uint32 length (with the NUL) + bytes + NUL, sequences as a
uint32 count + elements. A message these encoders do not cover returns None (the caller then
uses the dynamic encoder).
"""

from __future__ import annotations

import struct
from collections.abc import Callable, Mapping, Sequence
from typing import Any

__all__ = [
    "FAST_ENCODERS",
    "encode_joint_group_command",
    "encode_joint_state",
    "encode_odometry",
    "encode_pose_with_covariance_stamped",
    "encode_scene_update",
    "encode_tf_message",
    "encode_twist",
]

_U32 = struct.Struct("<I")
_TIME = struct.Struct("<iI")
_DOUBLES: dict[int, struct.Struct] = {}


class _Buf:
    __slots__ = ("b",)

    def __init__(self) -> None:
        self.b = bytearray(b"\x00\x01\x00\x00")

    def align(self, n: int) -> None:
        pad = (-(len(self.b) - 4)) % n
        if pad:
            self.b += b"\x00" * pad

    def u32(self, v: int) -> None:
        self.align(4)
        self.b += _U32.pack(v)

    def u8(self, v: int) -> None:
        self.b.append(v & 0xFF)

    def time(self, t: Mapping[str, int]) -> None:
        self.align(4)
        self.b += _TIME.pack(int(t["sec"]), int(t["nanosec"]))

    def string(self, s: str) -> None:
        data = s.encode()
        self.u32(len(data) + 1)
        self.b += data
        self.b.append(0)

    def floats(self, values: Sequence[float]) -> None:
        self.align(4)
        self.b += struct.pack(f"<{len(values)}f", *values)

    def header(self, h: Mapping[str, Any]) -> None:
        self.time(h["stamp"])
        self.string(h["frame_id"])

    def double_seq(self, values: Sequence[float]) -> None:
        self.u32(len(values))
        if len(values):
            self.doubles([float(v) for v in values])

    def doubles(self, values: Sequence[float]) -> None:
        self.align(8)
        n = len(values)
        packer = _DOUBLES.get(n)
        if packer is None:
            packer = _DOUBLES[n] = struct.Struct(f"<{n}d")
        self.b += packer.pack(*values)


def _pose(p: Mapping[str, Any]) -> list[float]:
    pos, q = p["position"], p["orientation"]
    return [pos["x"], pos["y"], pos["z"], q["x"], q["y"], q["z"], q["w"]]


def _rgba(c: Mapping[str, float]) -> list[float]:
    return [c["r"], c["g"], c["b"], c["a"]]


def _vec(v: Mapping[str, float]) -> list[float]:
    return [v["x"], v["y"], v["z"]]


def _pose_cov(p: Mapping[str, Any]) -> list[float]:
    return [*_pose(p["pose"]), *p["covariance"]]


def _twist(t: Mapping[str, Any]) -> list[float]:
    return [*_vec(t["linear"]), *_vec(t["angular"])]


def encode_odometry(msg: Mapping[str, Any]) -> bytes:
    """CDR of a ``nav_msgs/msg/Odometry`` dict."""
    buf = _Buf()
    buf.header(msg["header"])
    buf.string(msg["child_frame_id"])
    buf.doubles(_pose_cov(msg["pose"]))
    tw = msg["twist"]
    buf.doubles([*_twist(tw["twist"]), *tw["covariance"]])
    return bytes(buf.b)


def encode_pose_with_covariance_stamped(msg: Mapping[str, Any]) -> bytes:
    """CDR of a ``geometry_msgs/msg/PoseWithCovarianceStamped`` dict."""
    buf = _Buf()
    buf.header(msg["header"])
    buf.doubles(_pose_cov(msg["pose"]))
    return bytes(buf.b)


def encode_joint_state(msg: Mapping[str, Any]) -> bytes:
    """CDR of a ``sensor_msgs/msg/JointState`` dict."""
    buf = _Buf()
    buf.header(msg["header"])
    names = msg["name"]
    buf.u32(len(names))
    for name in names:
        buf.string(name)
    for key in ("position", "velocity", "effort"):
        buf.double_seq(msg[key])
    return bytes(buf.b)


def encode_twist(msg: Mapping[str, Any]) -> bytes:
    """CDR of a ``geometry_msgs/msg/Twist`` dict."""
    buf = _Buf()
    buf.doubles(_twist(msg))
    return bytes(buf.b)


def encode_joint_group_command(msg: Mapping[str, Any]) -> bytes:
    """CDR of an ``interbotix_xs_msgs/msg/JointGroupCommand`` dict."""
    buf = _Buf()
    buf.string(msg["name"])
    cmd = msg["cmd"]
    buf.u32(len(cmd))
    if len(cmd):
        buf.floats(cmd)
    return bytes(buf.b)


def encode_tf_message(msg: Mapping[str, Any]) -> bytes:
    """CDR of a ``tf2_msgs/msg/TFMessage`` dict."""
    buf = _Buf()
    transforms = msg["transforms"]
    buf.u32(len(transforms))
    for t in transforms:
        h = t["header"]
        buf.time(h["stamp"])
        buf.string(h["frame_id"])
        buf.string(t["child_frame_id"])
        tr = t["transform"]
        r = tr["rotation"]
        buf.doubles([*_vec(tr["translation"]), r["x"], r["y"], r["z"], r["w"]])
    return bytes(buf.b)


def _empty_or_none(entity: Mapping[str, Any], keys: tuple[str, ...]) -> bool:
    return all(not entity.get(k) for k in keys)


def encode_scene_update(msg: Mapping[str, Any]) -> bytes | None:
    """CDR of a ``foxglove_msgs/msg/SceneUpdate`` dict whose entities use arrows, cubes,
    spheres, cylinders and texts only, with no deletions and no metadata (None otherwise)."""
    if msg.get("deletions"):
        return None
    entities = msg["entities"]
    for e in entities:
        if not _empty_or_none(e, ("metadata", "lines", "triangles", "models")):
            return None
    buf = _Buf()
    buf.u32(0)  # deletions
    buf.u32(len(entities))
    for e in entities:
        buf.time(e["timestamp"])
        buf.string(e["frame_id"])
        buf.string(e["id"])
        buf.time(e["lifetime"])
        buf.u8(1 if e["frame_locked"] else 0)
        buf.u32(0)  # metadata
        arrows = e.get("arrows") or []
        buf.u32(len(arrows))
        for a in arrows:
            buf.doubles(
                [
                    *_pose(a["pose"]),
                    a["shaft_length"],
                    a["shaft_diameter"],
                    a["head_length"],
                    a["head_diameter"],
                    *_rgba(a["color"]),
                ]
            )
        for key in ("cubes", "spheres"):
            items = e.get(key) or []
            buf.u32(len(items))
            for c in items:
                buf.doubles([*_pose(c["pose"]), *_vec(c["size"]), *_rgba(c["color"])])
        cylinders = e.get("cylinders") or []
        buf.u32(len(cylinders))
        for c in cylinders:
            buf.doubles(
                [
                    *_pose(c["pose"]),
                    *_vec(c["size"]),
                    c["bottom_scale"],
                    c["top_scale"],
                    *_rgba(c["color"]),
                ]
            )
        buf.u32(0)  # lines
        buf.u32(0)  # triangles
        texts = e.get("texts") or []
        buf.u32(len(texts))
        for t in texts:
            buf.doubles(_pose(t["pose"]))
            buf.u8(1 if t["billboard"] else 0)
            buf.doubles([t["font_size"]])
            buf.u8(1 if t["scale_invariant"] else 0)
            buf.doubles(_rgba(t["color"]))
            buf.string(t["text"])
        buf.u32(0)  # models
    return bytes(buf.b)


FAST_ENCODERS: dict[str, Callable[[Mapping[str, Any]], bytes | None]] = {
    "nav_msgs/msg/Odometry": encode_odometry,
    "geometry_msgs/msg/PoseWithCovarianceStamped": encode_pose_with_covariance_stamped,
    "sensor_msgs/msg/JointState": encode_joint_state,
    "geometry_msgs/msg/Twist": encode_twist,
    "interbotix_xs_msgs/msg/JointGroupCommand": encode_joint_group_command,
    "tf2_msgs/msg/TFMessage": encode_tf_message,
    "foxglove_msgs/msg/SceneUpdate": encode_scene_update,
}
"""Type name -> fast encoder (returns None for a message it does not cover)."""
