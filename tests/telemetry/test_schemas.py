"""The shipped ROS 2 message definitions: complete, decodable, and equal to ROS 2's own."""

from __future__ import annotations

import pytest
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from pgswarm.errors import ConfigError
from pgswarm.telemetry.schemas import (
    JSON_SCHEMAS,
    json_schema_bytes,
    message_types,
    ros2_definition,
    ros2_fields,
    split_type,
)

STANDARD = [t for t in message_types() if not t.startswith(("interbotix", "foxglove"))]


def test_the_types_the_recorder_and_topic_map_need_are_shipped() -> None:
    from pgswarm.hardware.topic_map import load_topic_map

    topics = load_topic_map()
    needed = {topics.type(k) for k in topics.topics} | {
        "tf2_msgs/msg/TFMessage",
        "foxglove_msgs/msg/SceneUpdate",
        "geometry_msgs/msg/PoseWithCovarianceStamped",
    }
    assert needed <= set(message_types())


@pytest.mark.parametrize("type_name", message_types())
def test_every_definition_is_self_contained(type_name: str) -> None:
    """rosbags parses the concatenated text alone: every type it uses has its MSG: section."""
    text = ros2_definition(type_name)
    types = get_types_from_msg(text, type_name)
    assert type_name in types
    for _name, (_kind, ref) in types[type_name][1]:
        if isinstance(ref, str):  # a nested message type
            assert ref in types, f"{type_name} uses {ref} without its definition"


@pytest.mark.parametrize("type_name", STANDARD)
def test_standard_definitions_equal_ros2_humble(type_name: str) -> None:
    """Field names, types and array sizes are the ROS 2 Humble interfaces (rosbags' store)."""
    ours = get_types_from_msg(ros2_definition(type_name), type_name)
    store = get_typestore(Stores.ROS2_HUMBLE)
    for name, (_consts, fields) in ours.items():
        assert fields == store.fielddefs[name][1], name


def test_sections_come_once_each_after_the_main_text() -> None:
    text = ros2_definition("nav_msgs/msg/Odometry")
    sections = [line for line in text.splitlines() if line.startswith("MSG: ")]
    assert len(sections) == len(set(sections))
    assert "MSG: std_msgs/Header" in sections and "MSG: builtin_interfaces/Time" in sections
    assert text.splitlines()[0] == "std_msgs/Header header"


def test_constants_are_not_fields() -> None:
    names = [f[2] for f in ros2_fields("foxglove_msgs/msg/LinePrimitive")]
    assert "LINE_STRIP" not in names and names[0] == "type"


def test_unknown_types_and_schemas_are_named_errors() -> None:
    with pytest.raises(ConfigError, match="no message definition"):
        ros2_definition("sensor_msgs/msg/NoSuch")
    with pytest.raises(ConfigError, match="not a ROS 2 message type"):
        split_type("Image")
    with pytest.raises(ConfigError, match=r"pgswarm\.Tokens"):
        json_schema_bytes("pgswarm.Nope")
    assert all(json_schema_bytes(k) for k in JSON_SCHEMAS)
