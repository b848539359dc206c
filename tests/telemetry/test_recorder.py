"""Recording a run: the topics (named from the topic map), what they say, and that recording
never changes the run."""

from __future__ import annotations

import io
import itertools
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from pgswarm.behaviors.collect import Phase
from pgswarm.errors import ConfigError
from pgswarm.facts import GRIPPER_OPENING
from pgswarm.hardware.fleet import Safety
from pgswarm.hardware.topic_map import load_topic_map
from pgswarm.runner import RunOptions, build, loop, summarise
from pgswarm.telemetry import ros
from pgswarm.telemetry.reader import Scan, read_messages
from pgswarm.telemetry.recorder import GRIPPER_PWM, Recorder, RecordOptions, gripper_command


def _run(opts: RunOptions, path: Path | None, record: RecordOptions | None = None):
    built = build(opts)
    recorder = None
    if path is not None:
        recorder = Recorder(built, path, record)
        built.hooks.append(recorder)
    outcome, ticks = loop(built)
    result = summarise(built, outcome, ticks)
    if recorder is not None:
        recorder.close(outcome, ticks)
    return result


FLAT = RunOptions(
    "brick_layering", world="flat", layout="physical", agents=4, seed=3, max_ticks=1500
)


def test_a_flat_recording_holds_the_swarm_channels_and_changes_nothing(tmp_path: Path) -> None:
    path = tmp_path / "flat.mcap"
    plain = _run(FLAT, None)
    recorded = _run(FLAT, path, RecordOptions(state_rate=5.0))
    assert recorded.to_json() == plain.to_json()
    assert plain.deliveries_total > 0
    scan = Scan()
    by_topic: dict[str, list] = {}
    for rec in read_messages(path, scan_info=scan):
        by_topic.setdefault(rec.topic, []).append(rec)
    assert not scan.truncated
    assert scan.metadata["pgswarm.run_end"]["complete"] == "true"
    deliveries = [r.value for r in by_topic["/swarm/deliveries"]]
    assert len(deliveries) == plain.deliveries_total
    assert [d["total"] for d in deliveries] == list(range(1, len(deliveries) + 1))
    plans = [r.value for r in by_topic["/swarm/plan"]]
    assert plans[0]["plan"].count(" -> ") == 3  # the initial plan: four steps
    assert {p["agent"] for p in plans} == {"a0", "a1", "a2", "a3"}
    assert all(p["epoch"] and not p["epoch"].startswith("epoch=") for p in plans)
    sent = sum(len(r.value["sent"]) for r in by_topic["/swarm/tokens"])
    assert sent == plain.deliveries_total  # one success token per delivery
    agents = by_topic["/swarm/agents"][-1].value["agents"]
    assert set(agents) == {"a0", "a1", "a2", "a3"}
    for agent_id, state in agents.items():  # every token an agent holds was counted in
        learned = sum(r.value["received"].get(agent_id, 0) for r in by_topic["/swarm/tokens"])
        assert learned == state["tokens"]
    assert all(a["done"] for a in agents.values()) == plain.agents_done
    # the running behaviour's phase (Agent.running_behavior through the counting wrapper)
    phases = {s["behavior"] for r in by_topic["/swarm/agents"] for s in r.value["agents"].values()}
    assert {"SEEK", "DELIVER"} <= phases and phases <= {p.name for p in Phase} | {None}
    # state every 5 Hz = every tick of the flat world (0.2 s)
    assert len(by_topic["/truth/poses"]) == plain.ticks + 1
    final = by_topic["/truth/poses"][-1].value["poses"]
    world = plain.world_state
    assert world is not None
    for rid, pose in final.items():
        assert pose == pytest.approx(list(world.pose_of(rid)))
    scene = by_topic["/scene"][0].value
    assert scene.entities[0].id == "arena" and any(e.id == "bricks" for e in scene.entities)
    # flat worlds have no LoCoBot sensors: no per-robot ROS topics
    assert not any(t.startswith("/locobot") for t in by_topic)


def test_a_twin_recording_uses_the_topic_map_and_changes_nothing(tmp_path: Path) -> None:
    opts = RunOptions("brick_layering", world="twin", agents=2, seed=1, max_ticks=40)
    path = tmp_path / "twin.mcap"
    plain = _run(opts, None)
    recorded = _run(opts, path, RecordOptions(image_rate=5.0))
    assert recorded.to_json() == plain.to_json()
    topics = load_topic_map()
    by_topic: dict[str, list] = {}
    for rec in read_messages(path):
        by_topic.setdefault(rec.topic, []).append(rec)
    for ns in ("locobot1", "locobot2"):
        for key in (
            "odometry",
            "imu",
            "joint_states",
            "color_compressed",
            "color_info",
            "depth_image",
            "depth_info",
            "base_twist",
        ):
            name = topics.name(key, ns)
            assert name in by_topic, name
            assert by_topic[name][0].schema == topics.type(key)
    odom = by_topic[topics.name("odometry", "locobot1")]
    assert len(odom) == 21  # 10 Hz of 2 s, and the end
    # the gyro as the Kobuki publishes it: yaw rate about z, the on-board yaw, no acceleration
    gyro = [r.value for r in by_topic[topics.name("imu", "locobot1")]]
    assert len(gyro) == len(odom) - 1  # none before the first sample (50 Hz)
    assert gyro[0].header.frame_id == "locobot1/base_link"
    assert gyro[0].linear_acceleration_covariance[0] == -1.0
    assert all(g.orientation_covariance[0] == 0.0 for g in gyro)
    robot = plain.world_state.robots["r0"]  # type: ignore[union-attr]
    last = robot.imu()
    assert gyro[-1].angular_velocity.z == pytest.approx(last.yaw_rate, abs=1e-12)
    assert ros.quat_yaw(gyro[-1].orientation) == pytest.approx(last.yaw, abs=1e-9)
    jpeg = by_topic[topics.name("color_compressed", "locobot1")][0].value
    assert jpeg.format == "jpeg"
    img = Image.open(io.BytesIO(bytes(jpeg.data)))
    info = by_topic[topics.name("color_info", "locobot1")][0].value
    assert img.size == (info.width, info.height) == (320, 240)
    depth = by_topic[topics.name("depth_image", "locobot1")][0].value
    assert depth.encoding == "16UC1" and depth.step == 2 * depth.width
    mm = np.frombuffer(bytes(depth.data), "<u2")
    assert 100 < np.median(mm[mm > 0]) < 10_000  # millimetres to the arena
    joints = by_topic[topics.name("joint_states", "locobot1")][0].value
    assert {"pan", "tilt", "waist", "left_finger"} <= set(joints.name)
    frames = {t.child_frame_id for r in by_topic["/tf"] for t in r.value.transforms}
    assert {
        "locobot1/odom",
        "locobot1/base_footprint",
        "locobot1/camera_color_optical_frame",
    } <= frames
    truth = {t.child_frame_id for r in by_topic["/truth/tf"] for t in r.value.transforms}
    assert truth == {"truth/locobot1/base_footprint", "truth/locobot2/base_footprint"}
    assert not frames & truth  # ground truth never mixed into the estimates' frames
    final = by_topic["/truth/poses"][-1].value["poses"]
    world = plain.world_state
    assert world is not None
    assert final["r0"] == pytest.approx(list(world.pose_of("r0")))
    # the gripper as the Interbotix driver takes it: PWM, + open / - close, only on a change
    grips = by_topic[topics.name("joint_single_command", "locobot1")]
    assert grips and all(g.value.name == "gripper" for g in grips)
    cmds = [g.value.cmd for g in grips]
    assert set(cmds) <= {GRIPPER_PWM, -GRIPPER_PWM}
    assert all(a != b for a, b in itertools.pairwise(cmds))
    static = by_topic["/tf_static"][0].value.transforms
    assert {t.child_frame_id for t in static} == {f"tag_{t.id}" for t in world.layout.tags}


def test_the_adaptability_events_and_the_sensor_report_are_recorded(tmp_path: Path) -> None:
    opts = RunOptions("brick_layering", world="flat", layout="physical", agents=4, seed=3,
                      max_ticks=4000, events=("remove-red@step2+10",))  # fmt: skip
    path = tmp_path / "ev.mcap"
    result = _run(opts, path)
    by_topic: dict[str, list] = {}
    for rec in read_messages(path):
        by_topic.setdefault(rec.topic, []).append(rec.value)
    assert [r["event"] for r in by_topic["/swarm/run_events"]] == result.events
    notify = next(e for e in result.events if e["kind"] == "notify")
    (report,) = by_topic["/swarm/sensor"]  # one report (sensor_window 1), when it notified
    assert report["tick"] == notify["tick"] and len(report["agents"]) == notify["agents"]
    assert report["counts"]["area1"]["red"] == 0  # the reds were taken out of area1
    assert len(by_topic["/swarm/run"]) == 1  # once: every robot joined at tick 0


def test_the_gripper_command_is_the_hardware_backends_pwm() -> None:
    """The recorded gripper command is what RosRobot sends a real robot for the same opening
    (its _send_gripper called with a stand-in writer: no DDS needed)."""
    from types import SimpleNamespace

    from pgswarm.hardware.ros_robot import RosRobot

    assert GRIPPER_PWM == Safety().gripper_pwm == 250.0
    closed, opened = GRIPPER_OPENING
    for opening in (closed, 0.04, 0.5 * (closed + opened), 0.06, opened):
        sent: list[tuple[str, float]] = []
        fake = SimpleNamespace(
            estopped=False,
            safety=Safety(),
            _single_w=SimpleNamespace(write=sent.append),
            _T=SimpleNamespace(JointSingleCommand=lambda name, cmd: (name, cmd)),
            sent={"grippers": 0},
        )
        RosRobot._send_gripper(fake, opening)  # type: ignore[arg-type]
        assert sent == [("gripper", gripper_command(opening))]
    assert gripper_command(opened) == 250.0 and gripper_command(closed) == -250.0
    assert gripper_command(closed, pwm=885.0) == -885.0


def test_bad_record_options_name_the_option() -> None:
    with pytest.raises(ConfigError, match="--record-images"):
        RecordOptions(image_format="png").check()  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="--image-rate"):
        RecordOptions(image_rate=float("nan")).check()


@pytest.mark.slow
def test_recording_a_camera_run_changes_nothing(tmp_path: Path) -> None:
    """At perception camera the recorder taps the pipeline: the run, its ground truth and its
    estimates stay exactly the same."""
    opts = RunOptions("brick_layering", world="twin", agents=2, seed=0, max_ticks=80,
                      perception="camera")  # fmt: skip
    plain = _run(opts, None)
    recorded = _run(opts, tmp_path / "cam.mcap")
    assert recorded.to_json() == plain.to_json()
    a, b = plain.world_state, recorded.world_state
    assert a is not None and b is not None
    for rid in a.robot_ids:
        assert a.pose_of(rid) == b.pose_of(rid)
        assert a.robot(rid).pose() == b.robot(rid).pose()
