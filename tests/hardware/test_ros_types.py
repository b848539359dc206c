"""Every ROS 2 message class round-trips over loopback DDS between a writer and a reader of two
participants, with the ROS 2 DDS type names; importing pgswarm.hardware does not import
cyclonedds."""

from __future__ import annotations

import subprocess
import sys
import time

import pytest

from pgswarm.errors import ConfigError
from pgswarm.hardware.dds import DdsNode, take
from pgswarm.hardware.ros_types import (
    dds_type_name,
    quaternion_of_yaw,
    ros_type,
    ros_types,
    stamp_seconds,
    time_msg,
    yaw_of,
)
from pgswarm.hardware.topic_map import load_topic_map


def _samples():  # type: ignore[no-untyped-def]
    T = ros_types()
    header = T.Header(stamp=time_msg(12.25), frame_id="locobot1/odom")
    return {
        "builtin_interfaces/msg/Time": T.Time(sec=5, nanosec=7),
        "std_msgs/msg/Header": header,
        "std_msgs/msg/Bool": T.Bool(data=True),
        "std_msgs/msg/UInt8MultiArray": T.UInt8MultiArray(
            layout=T.MultiArrayLayout(dim=[T.MultiArrayDimension("packet", 4, 4)]),
            data=b"\x00\x01\xfe\xff",
        ),
        "rosgraph_msgs/msg/Clock": T.Clock(clock=time_msg(3.5)),
        "geometry_msgs/msg/Twist": T.Twist(T.Vector3(0.2, 0, 0), T.Vector3(0, 0, -0.7)),
        "geometry_msgs/msg/PoseArray": T.PoseArray(
            header=header, poses=[T.Pose(T.Point(1, 2, 3), T.Quaternion(0, 0, 0.6, 0.8))]
        ),
        "nav_msgs/msg/Odometry": T.Odometry(
            header=header,
            child_frame_id="locobot1/base_footprint",
            pose=T.PoseWithCovariance(
                T.Pose(T.Point(0.5, -0.25, 0), T.Quaternion(*quaternion_of_yaw(0.3))),
                [0.01] * 36,
            ),
        ),
        "sensor_msgs/msg/Image": T.Image(
            header=header, height=2, width=3, encoding="rgb8", step=9, data=bytes(range(18))
        ),
        "sensor_msgs/msg/CompressedImage": T.CompressedImage(
            header=header, format="jpeg", data=b"\xff\xd8\xff"
        ),
        "sensor_msgs/msg/CameraInfo": T.CameraInfo(
            header=header,
            height=240,
            width=320,
            distortion_model="plumb_bob",
            d=[0.1, -0.2, 0, 0, 0],
            k=[306.0, 0, 160, 0, 306, 120, 0, 0, 1],
        ),
        "sensor_msgs/msg/JointState": T.JointState(
            header=header, name=["waist", "pan"], position=[0.1, -0.2], velocity=[0.0, 1.5]
        ),
        "sensor_msgs/msg/Imu": T.Imu(header=header, angular_velocity=T.Vector3(0, 0, 0.4)),
        "interbotix_xs_msgs/msg/JointGroupCommand": T.JointGroupCommand(
            "arm", [0.0, -0.5, 1.0, 0.25]
        ),
        "interbotix_xs_msgs/msg/JointSingleCommand": T.JointSingleCommand("gripper", -250.0),
        "pgswarm_msgs/msg/Tick": T.Tick(header=header, robot="locobot2", twists=9, done=True),
    }


def _same(a: object, b: object) -> bool:
    """Field-wise equality; uint8[] fields come back as lists of ints."""
    if hasattr(a, "__dataclass_fields__"):
        return all(_same(getattr(a, f), getattr(b, f)) for f in a.__dataclass_fields__)
    if isinstance(a, (bytes, bytearray)):
        return bytes(a) == bytes(b)  # type: ignore[arg-type]
    if isinstance(a, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))  # type: ignore[arg-type]
    if isinstance(a, float):
        return abs(a - float(b)) < 1e-6  # type: ignore[arg-type]
    return a == b


def test_every_type_round_trips_between_two_participants(domain_id: int):
    pub, sub = DdsNode(domain_id), DdsNode(domain_id)
    samples = _samples()
    pairs = {}
    for i, ros_name in enumerate(samples):
        topic = f"/test{i}/{ros_name.split('/')[-1].lower()}"
        pairs[ros_name] = (pub.writer(topic, ros_name), sub.reader(topic, ros_name))
    got: dict[str, object] = {}
    deadline = time.monotonic() + 10.0
    while len(got) < len(samples) and time.monotonic() < deadline:
        for ros_name, (writer, reader) in pairs.items():
            if ros_name in got:
                continue
            writer.write(samples[ros_name])  # until discovery matched the reader
            received = take(reader)
            if received:
                got[ros_name] = received[0]
        time.sleep(0.02)
    assert set(got) == set(samples)
    for ros_name, msg in got.items():
        assert type(msg).__idl_typename__ == dds_type_name(ros_name)  # type: ignore[attr-defined]
        assert _same(samples[ros_name], msg), ros_name


def test_names_and_helpers():
    topics = load_topic_map()
    for key in topics.topics:
        assert ros_type(topics.type(key)).__idl_typename__ == topics.dds_type(key)
    assert dds_type_name("geometry_msgs/msg/Twist") == "geometry_msgs::msg::dds_::Twist_"
    with pytest.raises(ConfigError, match=r"no DDS type for ROS 2 message 'a/msg/B'.*'nav_msgs"):
        ros_type("a/msg/B")
    assert stamp_seconds(time_msg(1234.000001)) == pytest.approx(1234.000001, abs=1e-9)
    assert yaw_of(ros_types().Quaternion(*quaternion_of_yaw(-2.5))) == pytest.approx(-2.5)


def test_importing_the_hardware_package_does_not_import_cyclonedds():
    code = (
        "import sys\n"
        "import pgswarm.hardware, pgswarm.hardware.ros_types, pgswarm.hardware.dds\n"
        "import pgswarm.hardware.fleet, pgswarm.hardware.ros_robot, pgswarm.hardware.token_link\n"
        "import pgswarm.commands.twin, pgswarm.commands.agent, pgswarm.comms.secure\n"
        "assert 'cyclonedds' not in sys.modules, sorted(m for m in sys.modules if 'cyclone' in m)\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True)
