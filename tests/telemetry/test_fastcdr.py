"""The hand-written encoders give exactly mcap-ros2-support's bytes."""

from __future__ import annotations

import numpy as np
import pytest
from mcap_ros2._dynamic import serialize_dynamic

from pgswarm.scenario import load_scenario
from pgswarm.telemetry import ros
from pgswarm.telemetry.fastcdr import FAST_ENCODERS, encode_scene_update, encode_tf_message
from pgswarm.telemetry.recorder import BRICK_RGBA
from pgswarm.telemetry.scene3d import dynamic_entities, static_entities
from pgswarm.telemetry.schemas import ros2_definition


def _reference(type_name: str, msg: dict) -> bytes:
    return bytes(serialize_dynamic(type_name, ros2_definition(type_name))[type_name](msg))


def test_tf_message_bytes_equal_the_dynamic_encoder() -> None:
    rng = np.random.default_rng(0)
    transforms = [
        ros.transform(
            float(rng.uniform(0, 100)),
            "map",
            f"locobot{i}/odóm" * (i % 3),
            rng.normal(size=3),
            ros.quaternion(float(rng.uniform(-3, 3))),
        )
        for i in range(7)
    ]
    for msg in ({"transforms": transforms}, {"transforms": []}):
        assert encode_tf_message(msg) == _reference("tf2_msgs/msg/TFMessage", msg)


def test_scene_update_bytes_equal_the_dynamic_encoder() -> None:
    layout = load_scenario("brick_layering").layout("physical")
    rng = np.random.default_rng(1)
    bricks = [
        {"color": c, "position": list(rng.normal(size=3)), "quat": list(rng.normal(size=4))}
        for c in ("red", "yellow", "green", "white", "purple")
    ]
    robots = {"r0": (0.1, -0.2, 1.0), "r12": (1.5, 0.3, -2.0)}
    entities = static_entities(3.25, layout) + dynamic_entities(3.25, robots, bricks, BRICK_RGBA)
    msg = {"deletions": [], "entities": entities}
    fast = encode_scene_update(msg)
    assert fast is not None
    assert fast == _reference("foxglove_msgs/msg/SceneUpdate", msg)


def test_scene_updates_it_does_not_cover_are_left_to_the_dynamic_encoder() -> None:
    layout = load_scenario("brick_layering").layout("physical")
    entity = static_entities(0.0, layout)[0]
    entity["lines"] = [{"type": 0}]
    assert encode_scene_update({"deletions": [], "entities": [entity]}) is None
    assert encode_scene_update({"deletions": [{"id": "x"}], "entities": []}) is None


def _samples() -> dict[str, list[dict]]:
    rng = np.random.default_rng(2)
    cov = [float(v) for v in rng.normal(size=36)]
    odom = ros.odometry(12.5, "locobot1/odom", "locobot1/base_footprint", rng.normal(size=3),
                        rng.normal(size=2), std=(0.1, 0.2, 0.3))  # fmt: skip
    return {
        "nav_msgs/msg/Odometry": [odom],
        "geometry_msgs/msg/PoseWithCovarianceStamped": [
            {
                "header": ros.header(1.0, "map"),
                "pose": {"pose": ros.pose_msg(1, 2, 3), "covariance": cov},
            }
        ],
        "sensor_msgs/msg/JointState": [
            {
                "header": ros.header(0.3, "b"),
                "name": ["pan", "tilt", "w"],
                "position": [0.1, 0.2, 0.3],
                "velocity": [1.0, 2.0, 3.0],
                "effort": [],
            },
            {
                "header": ros.header(0.0, ""),
                "name": [],
                "position": [],
                "velocity": [],
                "effort": [],
            },
        ],
        "geometry_msgs/msg/Twist": [
            {"linear": {"x": 0.3, "y": 0.0, "z": 0.0}, "angular": {"x": 0.0, "y": 0.0, "z": -1.2}}
        ],
        "interbotix_xs_msgs/msg/JointGroupCommand": [
            {"name": "arm", "cmd": [0.1, -0.5, 1.25, 0.0]},
            {"name": "camera", "cmd": []},
        ],
    }


@pytest.mark.parametrize("name", sorted(FAST_ENCODERS))
def test_every_fast_type_matches_the_dynamic_encoder(name: str) -> None:
    samples = _samples().get(name)
    if samples is None:  # the scene and /tf have their own tests above
        assert name in ("foxglove_msgs/msg/SceneUpdate", "tf2_msgs/msg/TFMessage")
        return
    for msg in samples:
        assert FAST_ENCODERS[name](msg) == _reference(name, msg)
