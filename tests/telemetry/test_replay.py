"""Replay: a twin recording's estimates reproduced bit for bit; a foreign (rosbags) bag replayed
through the same pipeline."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from pgswarm.errors import InputError
from pgswarm.telemetry import ros
from pgswarm.telemetry.reader import read_messages
from pgswarm.telemetry.replay import replay_bag, replay_twin, twin_recording


def test_replayed_estimates_equal_the_recorded_ones(camera_recording: Path, tmp_path: Path) -> None:
    out = tmp_path / "est.mcap"
    rep = replay_twin(camera_recording, out)
    assert set(rep.robots) == {"locobot1", "locobot2"}
    for r in rep.robots.values():
        assert r.ticks == 100 and r.frames >= 20, r
        assert r.mismatches == 0, r.first_mismatch
    assert rep.identical
    assert sum(r.fixes for r in rep.robots.values()) > 0  # the tags were seen: EKF updates
    assert sum(r.bricks for r in rep.robots.values()) > 0  # the detector found bricks
    recorded = [
        r.value["estimate"]
        for r in read_messages(camera_recording, topics=["/locobot2/pgswarm/perception"])
    ]
    replayed = [
        r.value["estimate"] for r in read_messages(out, topics=["/locobot2/pgswarm/perception"])
    ]
    assert replayed == recorded


class _NoBricks:
    """A detector that finds nothing (a different detector than the run's)."""

    def detect(self, images: np.ndarray) -> list[list]:
        return [[] for _ in images]


def test_a_different_detector_is_caught_as_a_mismatch(camera_recording: Path) -> None:
    rep = replay_twin(camera_recording, detector=_NoBricks())
    assert not rep.identical
    first = [r.first_mismatch for r in rep.robots.values() if r.mismatches]
    assert first and "detections" in (first[0] or "")


def test_a_pipelines_recorded_state_is_restored_exactly() -> None:
    """pipeline_config (what the recording holds) -> the replay's pipeline: the last odometry,
    frame stamp, mean, covariance and pending (rejected) fixes come back, through JSON, and both
    pipelines tick on identically."""
    import json

    from pgswarm.perception.pipeline import PerceptionPipeline
    from pgswarm.perception.tag_map import TagMap
    from pgswarm.robot import Odometry
    from pgswarm.scenario import load_scenario
    from pgswarm.telemetry.perception_tap import pipeline_config, tick_dict
    from pgswarm.telemetry.replay import _pipeline

    tag_map = TagMap.from_layout(load_scenario("brick_layering").layout("physical"))
    original = PerceptionPipeline(tag_map, np.array([0.1, -0.2, 0.3]))
    assert original.last_odometry is None and original.frame_stamp is None
    original.tick(Odometry((0.0, 0.0, 0.0), (0.0, 0.0), 0.0), None)
    original.tick(Odometry((0.05, 0.01, 0.02), (0.0, 0.0), 0.05), None)
    assert not original.filter.update(np.array([3.0, 3.0, 2.0]))  # far away: pending
    assert len(original.filter.pending) == 1
    config = json.loads(json.dumps(pipeline_config(original)))
    assert config["last_odom"] == [0.05, 0.01, 0.02] and config["frame_stamp"] is None
    restored = _pipeline(config, tag_map)
    assert np.array_equal(restored.last_odometry, original.last_odometry)
    assert restored.frame_stamp is None
    assert np.array_equal(restored.filter.mean, original.filter.mean)
    assert np.array_equal(restored.filter.cov, original.filter.cov)
    assert [p.tolist() for p in restored.filter.pending] == config["pending"]
    odom = Odometry((0.12, 0.03, 0.05), (0.0, 0.0), 0.1)
    assert tick_dict(restored.tick(odom, None)) == tick_dict(original.tick(odom, None))
    original.filter.pending[0][0] = 99.0  # a copy: the filter's own is untouched
    assert original.filter.pending[0][0] != 99.0


def test_a_file_without_pipeline_ticks_is_refused(tmp_path: Path) -> None:
    from pgswarm.telemetry.writer import TelemetryWriter

    path = tmp_path / "x.mcap"
    TelemetryWriter(path).finish()
    assert not twin_recording(path)
    with pytest.raises(InputError, match="no pipeline ticks"):
        replay_twin(path)


def _foreign_bag(camera_recording: Path, folder: Path) -> Path:
    """locobot2's camera frames, odometry, gyro and joint states from the twin recording, rewritten
    as a real LoCoBot's bag (namespace /locobot, depth in 16UC1 mm) by the rosbags library."""
    ts = get_typestore(Stores.ROS2_HUMBLE)
    t = ts.types
    frames: dict[int, dict[str, object]] = {}
    ticks = []
    for rec in read_messages(camera_recording):
        if not rec.topic.startswith("/locobot2/"):
            continue
        if rec.topic.endswith("/pgswarm/perception"):
            ticks.append(rec.value)
        else:
            for key, suffix in (
                ("rgb", "/color/image_raw"),
                ("info", "/color/camera_info"),
                ("depth", "/aligned_depth_to_color/image_raw"),
            ):
                if rec.topic.endswith(suffix):
                    frames.setdefault(rec.log_time, {})[key] = rec.value

    def header(stamp: float, frame: str) -> object:
        ns = ros.to_ns(stamp)
        return t["std_msgs/msg/Header"](
            stamp=t["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9),
            frame_id=frame,
        )

    bag = folder / "locobot_bag"
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as w:
        conns = {
            name: w.add_connection(f"/locobot/{name}", kind, typestore=ts)
            for name, kind in (
                ("mobile_base/odom", "nav_msgs/msg/Odometry"),
                ("mobile_base/imu", "sensor_msgs/msg/Imu"),
                ("joint_states", "sensor_msgs/msg/JointState"),
                ("camera/color/camera_info", "sensor_msgs/msg/CameraInfo"),
                ("camera/color/image_raw", "sensor_msgs/msg/Image"),
                ("camera/aligned_depth_to_color/image_raw", "sensor_msgs/msg/Image"),
            )
        }

        def write(name: str, kind: str, msg: object, stamp: float) -> None:
            w.write(conns[name], ros.to_ns(stamp), ts.serialize_cdr(msg, kind))

        for tick in ticks:
            x, y, yaw = tick["odom"]
            v3, q = t["geometry_msgs/msg/Vector3"], t["geometry_msgs/msg/Quaternion"]
            odom = t["nav_msgs/msg/Odometry"](
                header=header(tick["stamp"], "locobot/odom"),
                child_frame_id="locobot/base_footprint",
                pose=t["geometry_msgs/msg/PoseWithCovariance"](
                    pose=t["geometry_msgs/msg/Pose"](
                        position=t["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
                        orientation=q(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2)),
                    ),
                    covariance=np.zeros(36),
                ),
                twist=t["geometry_msgs/msg/TwistWithCovariance"](
                    twist=t["geometry_msgs/msg/Twist"](
                        linear=v3(x=0.0, y=0.0, z=0.0), angular=v3(x=0.0, y=0.0, z=0.0)
                    ),
                    covariance=np.zeros(36),
                ),
            )
            if tick.get("imu") is not None:  # the Kobuki's gyro: yaw rate and on-board yaw
                rate, when, gyro_yaw = tick["imu"]
                unknown = np.array([-1.0, *[0.0] * 8])
                gyro = t["sensor_msgs/msg/Imu"](
                    header=header(when, "locobot/base_link"),
                    orientation=q(x=0.0, y=0.0, z=math.sin(gyro_yaw / 2), w=math.cos(gyro_yaw / 2)),
                    orientation_covariance=np.zeros(9),
                    angular_velocity=v3(x=0.0, y=0.0, z=rate),
                    angular_velocity_covariance=np.zeros(9),
                    linear_acceleration=v3(x=0.0, y=0.0, z=0.0),
                    linear_acceleration_covariance=unknown,
                )
                write("mobile_base/imu", "sensor_msgs/msg/Imu", gyro, when)
            write("mobile_base/odom", "nav_msgs/msg/Odometry", odom, tick["stamp"])
            if tick["frame"] is None:
                continue
            stamp = tick["frame"]
            parts = frames[ros.to_ns(stamp)]
            joints = t["sensor_msgs/msg/JointState"](
                header=header(stamp, ""),
                name=["pan", "tilt"],
                position=np.array([tick["pan"], tick["tilt"]]),
                velocity=np.zeros(2),
                effort=np.zeros(0),
            )
            write("joint_states", "sensor_msgs/msg/JointState", joints, stamp)
            info = parts["info"]
            write(
                "camera/color/camera_info",
                "sensor_msgs/msg/CameraInfo",
                t["sensor_msgs/msg/CameraInfo"](
                    header=header(stamp, "locobot/camera_color_optical_frame"),
                    height=info.height,
                    width=info.width,
                    distortion_model="plumb_bob",
                    d=np.zeros(5),
                    k=np.asarray(info.k, float),
                    r=np.eye(3).reshape(9),
                    p=np.zeros(12),
                    binning_x=0,
                    binning_y=0,
                    roi=t["sensor_msgs/msg/RegionOfInterest"](
                        x_offset=0, y_offset=0, height=0, width=0, do_rectify=False
                    ),
                ),
                stamp,
            )
            optical = "locobot/camera_color_optical_frame"
            rgb = ros.image_array(parts["rgb"])
            write(
                "camera/color/image_raw",
                "sensor_msgs/msg/Image",
                t["sensor_msgs/msg/Image"](
                    header=header(stamp, optical),
                    height=rgb.shape[0],
                    width=rgb.shape[1],
                    encoding="rgb8",
                    is_bigendian=0,
                    step=rgb.shape[1] * 3,
                    data=rgb.reshape(-1),
                ),
                stamp,
            )
            depth = ros.image_array(parts["depth"])  # [m] -> 16UC1 [mm], 0 beyond 10 m
            mm = np.where((depth > 0) & (depth <= 10), np.round(depth * 1000), 0).astype("<u2")
            write(
                "camera/aligned_depth_to_color/image_raw",
                "sensor_msgs/msg/Image",
                t["sensor_msgs/msg/Image"](
                    header=header(stamp, optical),
                    height=mm.shape[0],
                    width=mm.shape[1],
                    encoding="16UC1",
                    is_bigendian=0,
                    step=mm.shape[1] * 2,
                    data=mm.view(np.uint8).reshape(-1),
                ),
                stamp,
            )
    return next(bag.glob("*.mcap"))


def test_a_foreign_bag_replays_through_the_same_pipeline(
    camera_recording: Path, tmp_path: Path
) -> None:
    bag = _foreign_bag(camera_recording, tmp_path)
    out = tmp_path / "bag.estimates.mcap"
    rep = replay_bag(bag, out)
    assert set(rep.robots) == {"locobot"}
    r = rep.robots["locobot"]
    assert r.frames >= 20 and r.ticks > 100
    assert r.fixes > 0  # it localised from the tags without knowing where it started
    truth = [
        rec.value["poses"]["r1"] for rec in read_messages(camera_recording, topics=["/truth/poses"])
    ][-1]
    assert math.hypot(r.final_pose[0] - truth[0], r.final_pose[1] - truth[1]) < 0.1
    poses = [rec.value for rec in read_messages(out, topics=["/locobot/perception/pose"])]
    assert len(poses) == r.ticks
    # the bag's gyro went into the pipeline, as on the robot (heading from the gyro)
    ticks = [rec.value for rec in read_messages(out) if rec.topic.endswith("/pgswarm/perception")]
    assert sum(t["imu"] is not None for t in ticks) > 0.9 * len(ticks)


def test_an_oracle_twin_recording_replays_like_a_bag(tmp_path: Path) -> None:
    """No pipeline ran in the twin; its JPEG colour, 16UC1 depth and odometry go through it."""
    from pgswarm.runner import RunOptions, build, loop, summarise
    from pgswarm.telemetry.recorder import Recorder, RecordOptions

    path = tmp_path / "oracle.mcap"
    built = build(RunOptions("brick_layering", world="twin", agents=2, seed=0, max_ticks=40))
    recorder = Recorder(built, path, RecordOptions(image_rate=5.0))
    built.hooks.append(recorder)
    outcome, ticks = loop(built)
    summarise(built, outcome, ticks)
    recorder.close(outcome, ticks)
    assert not twin_recording(path)
    rep = replay_bag(path)
    assert set(rep.robots) == {"locobot1", "locobot2"}
    jpegs = sum(1 for _ in read_messages(
        path, topics=["/locobot1/camera/color/image_raw/compressed"]))  # fmt: skip
    assert rep.robots["locobot1"].frames == jpegs == 11  # 5 Hz for 2 s, and the end
    assert rep.output == tmp_path / "oracle.estimates.mcap" and rep.output.is_file()
