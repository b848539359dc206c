"""The topic map against the reference's LoCoBot ROS 2 interface, and its errors on bad files."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from pgswarm.errors import ConfigError
from pgswarm.hardware.topic_map import load_topic_map

REFERENCE = Path(__file__).resolve().parents[3] / "shared" / "reference" / "locobot_px100.md"


def test_names_and_types_follow_the_reference_table():
    topics = load_topic_map()
    reference = REFERENCE.read_text(encoding="utf-8")
    # Every topic of the reference's table ("ROS 2 interface of the LoCoBot") is in the map,
    # with the type the table gives.
    for key, ros_type in [
        ("joint_group_command", "interbotix_xs_msgs/JointGroupCommand"),
        ("joint_single_command", "interbotix_xs_msgs/JointSingleCommand"),
        ("joint_states", "sensor_msgs/JointState"),
        ("base_twist", "geometry_msgs/Twist"),
        ("odometry", "nav_msgs/Odometry"),
        ("color_image", "sensor_msgs/Image"),
        ("color_info", "CameraInfo"),
        ("depth_image", "sensor_msgs/Image"),
    ]:
        name = topics.name(key)
        # The table abbreviates camera topics as ".../color/camera_info": match the last two
        # parts of the name there, the whole name for the others.
        tail = "/".join(name.split("/")[-2:]) if name.startswith("/locobot/camera/") else name
        assert tail in reference, (key, name)
        assert ros_type in reference
        _package, _, message = topics.type(key).split("/")
        assert ros_type.endswith(message)
    assert topics.name("base_twist") == "/locobot/mobile_base/cmd_vel"
    assert topics.name("odometry", "locobot3") == "/locobot3/mobile_base/odom"
    assert topics.topic("base_twist").role == "command"
    assert topics.topic("color_image").role == "sensor"


def test_dds_names_are_the_ros2_mangling():
    topics = load_topic_map()
    assert topics.dds_name("base_twist", "locobot1") == "rt/locobot1/mobile_base/cmd_vel"
    assert topics.dds_type("base_twist") == "geometry_msgs::msg::dds_::Twist_"


def test_variants_override_only_their_topics():
    base = load_topic_map()
    kobuki = load_topic_map(variants=("kobuki",))
    assert kobuki.name("base_twist") == "/locobot/mobile_base/commands/velocity"
    assert kobuki.name("odometry") == base.name("odometry")
    nested = load_topic_map(variants=("realsense_nested",))
    assert nested.name("color_image") == "/locobot/camera/camera/color/image_raw"


def _write(tmp_path: Path, data: object) -> Path:
    path = tmp_path / "topics.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def test_bad_files_name_the_file_and_key(tmp_path: Path):
    good = yaml.safe_load(
        (Path(__file__).resolve().parents[2] / "pgswarm/hardware/topic_map.yaml").read_text()
    )
    with pytest.raises(ConfigError, match="no variant 'create2'; valid: 'kobuki'"):
        load_topic_map(variants=("create2",))
    with pytest.raises(ConfigError, match=r"no topic 'lidar'.*'base_twist'"):
        load_topic_map().name("lidar")

    bad = dict(good, topics=dict(good["topics"]))
    bad["topics"]["odometry"] = dict(good["topics"]["odometry"], role="input")
    path = _write(tmp_path, bad)
    with pytest.raises(ConfigError, match=r"topics\.yaml: key 'topics\.odometry\.role'.*'command'"):
        load_topic_map(path)

    bad["topics"]["odometry"] = dict(good["topics"]["odometry"], name="/abs/odom")
    with pytest.raises(ConfigError, match=r"topics\.odometry\.name"):
        load_topic_map(_write(tmp_path, bad))

    bad["topics"]["odometry"] = dict(good["topics"]["odometry"], type="nav_msgs/Odometry")
    with pytest.raises(ConfigError, match="pkg/msg/Name"):
        load_topic_map(_write(tmp_path, bad))

    del bad["topics"]["odometry"]["type"]
    with pytest.raises(ConfigError, match=r"topics\.odometry\.type.*missing"):
        load_topic_map(_write(tmp_path, bad))

    with pytest.raises(ConfigError, match="cannot read"):
        load_topic_map(tmp_path / "absent.yaml")
    (tmp_path / "list.yaml").write_text("- a\n- b\n")
    with pytest.raises(ConfigError, match="mapping"):
        load_topic_map(tmp_path / "list.yaml")
