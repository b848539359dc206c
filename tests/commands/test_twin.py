"""`pgswarm twin serve`: the twin as ROS 2 LoCoBots. A plain DDS client (RosRobot, as anyone's
ROS 2 code would) sees /clock, odometry, joint states, RGB-D with camera_info and the oracle, and
drives the served robot with cmd_vel; the command-to-effect latency is measured."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from pgswarm.cli import main
from pgswarm.hardware.dds import DdsNode
from pgswarm.hardware.fleet import Network, Safety
from pgswarm.hardware.ros_robot import RosRobot
from pgswarm.hardware.ros_types import ros_types
from pgswarm.hardware.topic_map import load_topic_map

HARDWARE = Path(__file__).resolve().parents[2] / "hardware"
ENV = {**os.environ, "MUJOCO_GL": "egl", "OMP_NUM_THREADS": "1", "OMP_WAIT_POLICY": "PASSIVE"}


def test_a_ros2_client_sees_and_drives_a_served_robot(tmp_path: Path):
    domain = 100 + (os.getpid() * 11 + 5) % 130
    result = tmp_path / "serve.json"
    server = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "pgswarm.cli",
            "twin",
            "serve",
            "--agents",
            "1",
            "--rate",
            "1",
            "--duration",
            "6",
            "--camera-rate",
            "2",
            "--domain",
            str(domain),
            "--result",
            str(result),
            "--quiet",
        ],
        env=ENV,
    )
    net = Network(
        domain,
        HARDWARE / "dds" / "cyclonedds_loopback.xml",
        "pgswarm/tokens",
        "pgswarm/estop",
        "pgswarm/tick",
        True,
    )
    robot = RosRobot(
        DdsNode(domain),
        "locobot1",
        "locobot1",
        load_topic_map(),
        net,
        Safety(stale_after=2.0, startup_timeout=60.0),
        oracle=True,
    )
    latencies = []
    try:
        robot.wait_ready(camera=True)
        start = robot.odometry().pose
        truth0 = robot.oracle_pose()
        frame = robot.camera()
        assert frame is not None and frame.rgb.shape == (240, 320, 3) and frame.depth is not None
        assert frame.intrinsics[0, 0] > 100 and frame.intrinsics[0, 2] == pytest.approx(160, abs=1)
        assert 0.05 < float(np.median(frame.depth[frame.depth > 0])) < 5.0  # metres
        t0 = robot.time()
        # Alternate go / stop; latency = command written -> the first odometry that shows the
        # base's speed changing the commanded way (speeding up by 1 cm/s; slowing down by 1
        # cm/s from its peak), so the base's own acceleration ramp does not count.
        peak = 0.0
        for k in range(8):
            v = 0.2 if k % 2 == 0 else 0.0
            sent = time.perf_counter()
            seen = None
            base = robot.odometry().twist[0]
            while time.perf_counter() - sent < 0.5:
                robot.set_base_twist(v, 0.0)
                speed = robot.odometry().twist[0]
                peak = max(peak, speed)
                changed = speed > base + 0.01 if v > 0 else speed < peak - 0.01
                if seen is None and changed:
                    seen = time.perf_counter() - sent
                time.sleep(0.002)
            if v == 0.0:
                peak = 0.0
            if seen is not None:
                latencies.append(seen)
        # Bad messages from someone else's node are refused and counted, and the robot lives on.
        T = ros_types()
        raw = DdsNode(domain)
        topics = load_topic_map()
        bad_arm = raw.writer(
            topics.name("joint_group_command", "locobot1"), topics.type("joint_group_command")
        )
        end = time.monotonic() + 5.0
        while not bad_arm.get_matched_subscriptions() and time.monotonic() < end:
            time.sleep(0.01)  # discovery: the server's reader
        bad_arm.write(T.JointGroupCommand("arm", [float("nan"), 0.0, 0.0, 0.0]))
        bad_arm.write(T.JointGroupCommand("arm", [0.0, 0.0]))
        assert robot.time() > t0 + 2.0  # /clock ran (real time)
        end = robot.odometry().pose
        assert end[0] - start[0] > 0.05 or abs(end[1] - start[1]) > 0.05  # it drove
        assert np.linalg.norm(robot.oracle_pose()[:2] - truth0[:2]) > 0.05
    finally:
        robot.close()
        server.wait(timeout=60)
    served = json.loads(result.read_text())
    assert served["stopped"] == "duration" and served["pacing"] == "x1"
    assert served["commands_received"]["locobot1"]["twists"] > 50
    assert served["commands_rejected"]["locobot1"] == 2
    assert len(latencies) >= 6
    median = float(np.median(latencies))
    print(
        f"command -> effect over DDS at 20 Hz control: median {1e3 * median:.1f} ms, "
        f"p99 {1e3 * float(np.percentile(latencies, 99)):.1f} ms over {len(latencies)}"
    )
    assert median < 0.25  # a few 50 ms control periods on a loaded machine


def test_bad_options_are_refused():
    assert main(["twin", "serve", "--rate", "fast"]) == 1
    assert main(["twin", "serve", "--agents", "0"]) == 1
    assert main(["twin", "serve", "--camera-size", "big"]) == 1
