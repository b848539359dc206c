# mypy: disable-error-code="valid-type,type-arg,assignment"
"""ROS 2 message types as Cyclone DDS ``IdlStruct`` classes, with ROS 2's DDS type names.

A ROS 2 node on ``rmw_cyclonedds_cpp`` publishes ``geometry_msgs/msg/Twist`` as DDS type
``geometry_msgs::msg::dds_::Twist_`` on topic ``rt/<name>``, serialised as XCDR1 (plain CDR).
The classes here have those names and field layouts, so a pgswarm process and a ROS 2 node
exchange messages with no ROS installed. ``uint8[]`` fields (image data, byte arrays) are
``sequence<uint8>`` as ROS 2 declares them; cyclonedds reads them as a list of ints (write
``bytes``, read with ``bytes(msg.data)``).

The ``cyclonedds`` package is imported only when :func:`ros_types` is first called: importing
this module (or ``pgswarm.hardware``) does not import it. Messages covered: builtin_interfaces
Time; std_msgs Header, Bool, UInt8MultiArray; rosgraph_msgs Clock; geometry_msgs Vector3, Point,
Quaternion, Pose, PoseArray, Twist (+WithCovariance); nav_msgs Odometry; sensor_msgs Image,
CompressedImage, CameraInfo, JointState, Imu; interbotix_xs_msgs JointGroupCommand, JointSingleCommand; and pgswarm's
own Tick (the twin's lock-step), Oracle (the twin's ground truth) and AreaCounts (the external
sensor's brick counts).
"""

# No `from __future__ import annotations`: cyclonedds resolves the field annotations of the
# classes made inside ros_types(), which it can only do when they are evaluated objects.

import functools
import math
from types import SimpleNamespace
from typing import Any

from pgswarm.errors import ConfigError, choices

__all__ = [
    "dds_type_name",
    "quaternion_of_yaw",
    "ros_type",
    "ros_types",
    "stamp_seconds",
    "time_msg",
    "yaw_of",
]


def dds_type_name(ros_name: str) -> str:
    """``pkg/msg/Name`` -> ``pkg::msg::dds_::Name_`` (ROS 2's DDS mangling)."""
    package, _, message = ros_name.split("/")
    return f"{package}::msg::dds_::{message}_"


@functools.cache
def ros_types() -> SimpleNamespace:
    """The message classes (built once; imports cyclonedds). Attribute names are the ROS 2
    message names (``Twist``, ``Odometry`` ...); ``by_name`` maps ``pkg/msg/Name`` to a class."""
    from dataclasses import dataclass, field

    from cyclonedds.idl import IdlStruct
    from cyclonedds.idl import types as t

    def name(ros: str) -> str:
        return dds_type_name(ros)

    @dataclass
    class Time(IdlStruct, typename=name("builtin_interfaces/msg/Time")):
        sec: t.int32 = 0
        nanosec: t.uint32 = 0

    @dataclass
    class Header(IdlStruct, typename=name("std_msgs/msg/Header")):
        stamp: Time = field(default_factory=Time)
        frame_id: str = ""

    @dataclass
    class Bool(IdlStruct, typename=name("std_msgs/msg/Bool")):
        data: bool = False

    @dataclass
    class MultiArrayDimension(IdlStruct, typename=name("std_msgs/msg/MultiArrayDimension")):
        label: str = ""
        size: t.uint32 = 0
        stride: t.uint32 = 0

    @dataclass
    class MultiArrayLayout(IdlStruct, typename=name("std_msgs/msg/MultiArrayLayout")):
        dim: t.sequence[MultiArrayDimension] = field(default_factory=list)
        data_offset: t.uint32 = 0

    @dataclass
    class UInt8MultiArray(IdlStruct, typename=name("std_msgs/msg/UInt8MultiArray")):
        layout: MultiArrayLayout = field(default_factory=MultiArrayLayout)
        data: t.sequence[t.uint8] = field(default_factory=list)

    @dataclass
    class Clock(IdlStruct, typename=name("rosgraph_msgs/msg/Clock")):
        clock: Time = field(default_factory=Time)

    @dataclass
    class Vector3(IdlStruct, typename=name("geometry_msgs/msg/Vector3")):
        x: t.float64 = 0.0
        y: t.float64 = 0.0
        z: t.float64 = 0.0

    @dataclass
    class Point(IdlStruct, typename=name("geometry_msgs/msg/Point")):
        x: t.float64 = 0.0
        y: t.float64 = 0.0
        z: t.float64 = 0.0

    @dataclass
    class Quaternion(IdlStruct, typename=name("geometry_msgs/msg/Quaternion")):
        x: t.float64 = 0.0
        y: t.float64 = 0.0
        z: t.float64 = 0.0
        w: t.float64 = 1.0

    @dataclass
    class Pose(IdlStruct, typename=name("geometry_msgs/msg/Pose")):
        position: Point = field(default_factory=Point)
        orientation: Quaternion = field(default_factory=Quaternion)

    @dataclass
    class PoseArray(IdlStruct, typename=name("geometry_msgs/msg/PoseArray")):
        header: Header = field(default_factory=Header)
        poses: t.sequence[Pose] = field(default_factory=list)

    @dataclass
    class PoseWithCovariance(IdlStruct, typename=name("geometry_msgs/msg/PoseWithCovariance")):
        pose: Pose = field(default_factory=Pose)
        covariance: t.array[t.float64, 36] = field(default_factory=lambda: [0.0] * 36)

    @dataclass
    class Twist(IdlStruct, typename=name("geometry_msgs/msg/Twist")):
        linear: Vector3 = field(default_factory=Vector3)
        angular: Vector3 = field(default_factory=Vector3)

    @dataclass
    class TwistWithCovariance(IdlStruct, typename=name("geometry_msgs/msg/TwistWithCovariance")):
        twist: Twist = field(default_factory=Twist)
        covariance: t.array[t.float64, 36] = field(default_factory=lambda: [0.0] * 36)

    @dataclass
    class Odometry(IdlStruct, typename=name("nav_msgs/msg/Odometry")):
        header: Header = field(default_factory=Header)
        child_frame_id: str = ""
        pose: PoseWithCovariance = field(default_factory=PoseWithCovariance)
        twist: TwistWithCovariance = field(default_factory=TwistWithCovariance)

    @dataclass
    class Image(IdlStruct, typename=name("sensor_msgs/msg/Image")):
        header: Header = field(default_factory=Header)
        height: t.uint32 = 0
        width: t.uint32 = 0
        encoding: str = ""
        is_bigendian: t.uint8 = 0
        step: t.uint32 = 0
        data: t.sequence[t.uint8] = field(default_factory=list)

    @dataclass
    class CompressedImage(IdlStruct, typename=name("sensor_msgs/msg/CompressedImage")):
        header: Header = field(default_factory=Header)
        format: str = ""
        data: t.sequence[t.uint8] = field(default_factory=list)

    @dataclass
    class RegionOfInterest(IdlStruct, typename=name("sensor_msgs/msg/RegionOfInterest")):
        x_offset: t.uint32 = 0
        y_offset: t.uint32 = 0
        height: t.uint32 = 0
        width: t.uint32 = 0
        do_rectify: bool = False

    @dataclass
    class CameraInfo(IdlStruct, typename=name("sensor_msgs/msg/CameraInfo")):
        header: Header = field(default_factory=Header)
        height: t.uint32 = 0
        width: t.uint32 = 0
        distortion_model: str = ""
        d: t.sequence[t.float64] = field(default_factory=list)
        k: t.array[t.float64, 9] = field(default_factory=lambda: [0.0] * 9)
        r: t.array[t.float64, 9] = field(default_factory=lambda: [0.0] * 9)
        p: t.array[t.float64, 12] = field(default_factory=lambda: [0.0] * 12)
        binning_x: t.uint32 = 0
        binning_y: t.uint32 = 0
        roi: RegionOfInterest = field(default_factory=RegionOfInterest)

    @dataclass
    class JointState(IdlStruct, typename=name("sensor_msgs/msg/JointState")):
        header: Header = field(default_factory=Header)
        name: t.sequence[str] = field(default_factory=list)
        position: t.sequence[t.float64] = field(default_factory=list)
        velocity: t.sequence[t.float64] = field(default_factory=list)
        effort: t.sequence[t.float64] = field(default_factory=list)

    @dataclass
    class Imu(IdlStruct, typename=name("sensor_msgs/msg/Imu")):
        header: Header = field(default_factory=Header)
        orientation: Quaternion = field(default_factory=Quaternion)
        orientation_covariance: t.array[t.float64, 9] = field(default_factory=lambda: [0.0] * 9)
        angular_velocity: Vector3 = field(default_factory=Vector3)
        angular_velocity_covariance: t.array[t.float64, 9] = field(
            default_factory=lambda: [0.0] * 9
        )
        linear_acceleration: Vector3 = field(default_factory=Vector3)
        linear_acceleration_covariance: t.array[t.float64, 9] = field(
            default_factory=lambda: [0.0] * 9
        )

    @dataclass
    class JointGroupCommand(IdlStruct, typename=name("interbotix_xs_msgs/msg/JointGroupCommand")):
        name: str = ""
        cmd: t.sequence[t.float32] = field(default_factory=list)

    @dataclass
    class JointSingleCommand(IdlStruct, typename=name("interbotix_xs_msgs/msg/JointSingleCommand")):
        name: str = ""
        cmd: t.float32 = 0.0

    # pgswarm's own messages (not ROS 2 standard types; ROS 2 nodes need not read them).
    @dataclass
    class Tick(IdlStruct, typename=name("pgswarm_msgs/msg/Tick")):
        """An agent's report that it handled the /clock time ``header.stamp``: ``robot`` (its
        namespace), how many messages it has published so far on each command topic, and
        whether its executive is done."""

        header: Header = field(default_factory=Header)
        robot: str = ""
        twists: t.uint64 = 0
        arms: t.uint64 = 0
        grippers: t.uint64 = 0
        pan_tilts: t.uint64 = 0
        done: bool = False

    @dataclass
    class Oracle(IdlStruct, typename=name("pgswarm_msgs/msg/Oracle")):
        """The twin's ground truth (served by ``pgswarm twin serve`` only; no real robot has
        it): robot namespaces and their base poses, brick names, colours and poses, in the
        world frame (origin at the arena centre on the floor) [m]."""

        header: Header = field(default_factory=Header)
        robots: t.sequence[str] = field(default_factory=list)
        robot_poses: t.sequence[Pose] = field(default_factory=list)
        bricks: t.sequence[str] = field(default_factory=list)
        colours: t.sequence[str] = field(default_factory=list)
        brick_poses: t.sequence[Pose] = field(default_factory=list)

    @dataclass
    class AreaCounts(IdlStruct, typename=name("pgswarm_msgs/msg/AreaCounts")):
        """The external sensor's reading (``pgswarm twin serve`` publishes the twin's; a lab
        may publish its own): bricks resting in each area by colour, parallel lists
        ``areas[i]``, ``colours[i]``, ``counts[i]`` (zero counts may be left out)."""

        header: Header = field(default_factory=Header)
        areas: t.sequence[str] = field(default_factory=list)
        colours: t.sequence[str] = field(default_factory=list)
        counts: t.sequence[t.int32] = field(default_factory=list)

    classes = {
        "pgswarm_msgs/msg/Tick": Tick,
        "pgswarm_msgs/msg/AreaCounts": AreaCounts,
        "pgswarm_msgs/msg/Oracle": Oracle,
        "builtin_interfaces/msg/Time": Time,
        "std_msgs/msg/Header": Header,
        "std_msgs/msg/Bool": Bool,
        "std_msgs/msg/MultiArrayDimension": MultiArrayDimension,
        "std_msgs/msg/MultiArrayLayout": MultiArrayLayout,
        "std_msgs/msg/UInt8MultiArray": UInt8MultiArray,
        "rosgraph_msgs/msg/Clock": Clock,
        "geometry_msgs/msg/Vector3": Vector3,
        "geometry_msgs/msg/Point": Point,
        "geometry_msgs/msg/Quaternion": Quaternion,
        "geometry_msgs/msg/Pose": Pose,
        "geometry_msgs/msg/PoseArray": PoseArray,
        "geometry_msgs/msg/PoseWithCovariance": PoseWithCovariance,
        "geometry_msgs/msg/Twist": Twist,
        "geometry_msgs/msg/TwistWithCovariance": TwistWithCovariance,
        "nav_msgs/msg/Odometry": Odometry,
        "sensor_msgs/msg/Image": Image,
        "sensor_msgs/msg/CompressedImage": CompressedImage,
        "sensor_msgs/msg/RegionOfInterest": RegionOfInterest,
        "sensor_msgs/msg/CameraInfo": CameraInfo,
        "sensor_msgs/msg/JointState": JointState,
        "sensor_msgs/msg/Imu": Imu,
        "interbotix_xs_msgs/msg/JointGroupCommand": JointGroupCommand,
        "interbotix_xs_msgs/msg/JointSingleCommand": JointSingleCommand,
    }
    ns = SimpleNamespace(**{k.rsplit("/", 1)[1]: v for k, v in classes.items()})
    ns.by_name = classes
    return ns


def ros_type(ros_name: str) -> Any:
    """The class of ROS 2 message ``pkg/msg/Name``; a :class:`ConfigError` lists those known."""
    classes = ros_types().by_name
    if ros_name not in classes:
        raise ConfigError(
            f"no DDS type for ROS 2 message {ros_name!r}; known: {choices(classes)}",
            key="type",
        )
    return classes[ros_name]


def time_msg(seconds: float) -> Any:
    """A ``builtin_interfaces/Time`` for ``seconds`` (>= 0) [s]."""
    sec = math.floor(seconds)
    nanosec = min(round((seconds - sec) * 1e9), 999_999_999)
    return ros_types().Time(sec=sec, nanosec=nanosec)


def stamp_seconds(stamp: Any) -> float:
    """Seconds of a ``builtin_interfaces/Time``."""
    return float(stamp.sec) + float(stamp.nanosec) * 1e-9


def yaw_of(q: Any) -> float:
    """Yaw (rotation about z) [rad] of a ``geometry_msgs/Quaternion``."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def quaternion_of_yaw(yaw: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation by ``yaw`` [rad] about z."""
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))
