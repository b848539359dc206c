"""RosRobot against a fake LoCoBot driver on loopback DDS: sensors in, validated and clamped
commands out, the e-stop within one control period, the watchdog, stale sensors, safe exits."""

from __future__ import annotations

import subprocess
import sys
import textwrap
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from pgswarm.hardware.dds import DdsNode, take
from pgswarm.hardware.fleet import Network, Safety, load_camera_intrinsics
from pgswarm.hardware.ros_robot import RosRobot, StaleSensorError
from pgswarm.hardware.ros_types import quaternion_of_yaw, ros_types, time_msg
from pgswarm.hardware.topic_map import load_topic_map
from pgswarm.robot import CommandError

HARDWARE = Path(__file__).resolve().parents[2] / "hardware"
SAFETY = Safety(
    control_period=0.05,
    watchdog=0.2,
    stale_after=0.3,
    startup_timeout=5.0,
    max_linear=0.3,
    max_angular=1.5,
    gripper_pwm=250.0,
)


class Driver:
    """What the Interbotix driver does for one robot, reduced to publishing and recording."""

    def __init__(self, domain_id: int, ns: str = "locobot1"):
        self.node = DdsNode(domain_id)
        self.T = ros_types()
        topics = load_topic_map()
        self.w = {
            k: self.node.writer(topics.name(k, ns), topics.type(k))
            for k in ("odometry", "joint_states", "color_image", "depth_image", "color_info")
        }
        self.r = {
            k: self.node.reader(topics.name(k, ns), topics.type(k), depth=0)
            for k in ("base_twist", "joint_group_command", "joint_single_command")
        }
        self.estop = self.node.writer("/pgswarm/estop", "std_msgs/msg/Bool")
        self.got: dict[str, list] = {k: [] for k in self.r}  # type: ignore[type-arg]

    def publish(self, t: float = 1.0, x: float = 0.5, yaw: float = 0.25) -> None:
        T = self.T
        odom = T.Odometry(header=T.Header(stamp=time_msg(t)))
        odom.pose.pose = T.Pose(T.Point(x, 0.0, 0.0), T.Quaternion(*quaternion_of_yaw(yaw)))
        odom.twist.twist = T.Twist(T.Vector3(0.1, 0, 0), T.Vector3(0, 0, 0.2))
        self.w["odometry"].write(odom)
        self.w["joint_states"].write(
            T.JointState(
                header=T.Header(stamp=time_msg(t)),
                name=["waist", "pan", "tilt"],
                position=[0.1, 0.2, 0.3],
                velocity=[0.0, 0.0, 0.0],
            )
        )

    def poll(self) -> None:
        for k, reader in self.r.items():
            self.got[k] += take(reader)

    def wait_for(self, key: str, n: int, timeout: float = 3.0) -> list:  # type: ignore[type-arg]
        end = time.monotonic() + timeout
        while len(self.got[key]) < n and time.monotonic() < end:
            self.poll()
            time.sleep(0.002)
        return self.got[key]


def _network(domain_id: int) -> Network:
    return Network(
        domain_id,
        HARDWARE / "dds" / "cyclonedds_loopback.xml",
        "pgswarm/tokens",
        "pgswarm/estop",
        "pgswarm/tick",
        False,
    )


@pytest.fixture
def rig(domain_id: int) -> Iterator[tuple[Driver, RosRobot]]:
    driver = Driver(domain_id)
    camera = load_camera_intrinsics(HARDWARE / "cameras" / "locobot1.yaml")
    robot = RosRobot(
        DdsNode(domain_id),
        "locobot1",
        "locobot1",
        load_topic_map(),
        _network(domain_id),
        SAFETY,
        camera,
    )
    end = time.monotonic() + 5.0
    while time.monotonic() < end:  # discovery: publish until the robot has both sensors
        driver.publish()
        try:
            robot.wait_ready(timeout=0.05)
            break
        except StaleSensorError:
            continue
    yield driver, robot
    robot.close()


def test_sensors_arrive_as_the_robot_types(rig):  # type: ignore[no-untyped-def]
    driver, robot = rig
    driver.publish(t=2.5, x=0.75, yaw=-0.5)
    time.sleep(0.05)
    odom = robot.odometry()
    assert odom.pose == pytest.approx((0.75, 0.0, -0.5)) and odom.twist == pytest.approx((0.1, 0.2))
    assert odom.stamp == pytest.approx(2.5)
    joints = robot.joint_states()
    assert joints.position == pytest.approx({"waist": 0.1, "pan": 0.2, "tilt": 0.3})
    assert robot.camera() is None  # no image yet
    T = driver.T
    rgb = np.arange(240 * 320 * 3, dtype=np.uint32).astype(np.uint8).reshape(240, 320, 3)
    depth = np.full((240, 320), 1234, np.uint16)
    hdr = T.Header(stamp=time_msg(2.5))
    driver.w["color_image"].write(
        T.Image(header=hdr, height=240, width=320, encoding="bgr8", step=960, data=rgb.tobytes())
    )
    driver.w["depth_image"].write(
        T.Image(header=hdr, height=240, width=320, encoding="16UC1", step=640, data=depth.tobytes())
    )
    end = time.monotonic() + 3.0
    frame = None
    while time.monotonic() < end and (frame is None or frame.depth is None):
        time.sleep(0.02)
        frame = robot.camera()
    assert frame is not None and frame.depth is not None
    assert np.array_equal(frame.rgb, rgb[:, :, ::-1])  # bgr8 arrives as RGB
    assert np.allclose(frame.depth, 1.234)
    assert np.allclose(frame.intrinsics, [[306, 0, 160], [0, 306, 120], [0, 0, 1]])  # the file's
    assert (frame.pan, frame.tilt) == pytest.approx((0.2, 0.3))


def test_commands_are_validated_clamped_and_sent(rig):  # type: ignore[no-untyped-def]
    driver, robot = rig
    robot.set_base_twist(1.0, -3.0)
    assert robot.last_clamped == ["base twist"]
    twist = driver.wait_for("base_twist", 1)[-1]
    assert (twist.linear.x, twist.angular.z) == pytest.approx((0.3, -1.5))  # the fleet's clamps
    with pytest.raises(CommandError):
        robot.set_base_twist(float("nan"), 0.0)
    robot.set_arm({"shoulder": -0.5})
    robot.set_pan_tilt(0.1, 5.0)
    assert robot.last_clamped == ["pan/tilt"]
    groups = driver.wait_for("joint_group_command", 2)
    assert groups[0].name == "arm" and len(groups[0].cmd) == 4
    assert groups[0].cmd[1] == pytest.approx(-0.5) and groups[0].cmd[0] == pytest.approx(0.1)
    assert groups[1].name == "camera" and groups[1].cmd[1] == pytest.approx(
        np.radians(75), abs=1e-3
    )
    robot.close_gripper()
    robot.open_gripper()
    grip = driver.wait_for("joint_single_command", 2)
    assert [(g.name, g.cmd) for g in grip] == [("gripper", -250.0), ("gripper", 250.0)]


def test_estop_halts_within_one_control_period_and_latches(rig):  # type: ignore[no-untyped-def]
    driver, robot = rig
    robot.set_base_twist(0.2, 0.0)
    driver.wait_for("base_twist", 1)
    before = len(driver.got["base_twist"])
    sent = time.monotonic()
    driver.estop.write(driver.T.Bool(data=True))
    halted = None
    while time.monotonic() - sent < 1.0:
        robot.beat()
        driver.poll()
        if any(t.linear.x == 0.0 for t in driver.got["base_twist"][before:]):
            halted = time.monotonic() - sent
            break
        time.sleep(0.001)
    assert halted is not None and halted < SAFETY.control_period
    assert robot.estopped
    robot.set_base_twist(0.2, 0.5)  # refused while engaged: zero goes out instead
    assert driver.wait_for("base_twist", before + 2)[-1].linear.x == 0.0
    driver.estop.write(driver.T.Bool(data=False))
    end = time.monotonic() + 1.0
    while robot.estopped and time.monotonic() < end:
        robot.beat()
        time.sleep(0.005)
    robot.set_base_twist(0.2, 0.0)
    n = len(driver.got["base_twist"])
    assert driver.wait_for("base_twist", n + 1)[-1].linear.x == pytest.approx(0.2)


def test_watchdog_stops_a_stalled_agent_and_stale_sensors_raise(rig):  # type: ignore[no-untyped-def]
    driver, robot = rig
    robot.set_base_twist(0.2, 0.0)
    n = len(driver.wait_for("base_twist", 1))
    time.sleep(SAFETY.watchdog + 3 * SAFETY.control_period)  # the agent "stalls"
    twists = driver.wait_for("base_twist", n + 1)
    assert twists[-1].linear.x == 0.0 and robot.watchdog_stops >= 1
    time.sleep(SAFETY.stale_after)
    with pytest.raises(StaleSensorError, match=r"/locobot1/mobile_base/odom is stale.*0\.3 s"):
        robot.odometry()
    robot.close()
    assert driver.wait_for("base_twist", len(twists) + 3)[-1].linear.x == 0.0


def test_silent_topics_are_named_at_startup(domain_id: int):
    robot = RosRobot(
        DdsNode(domain_id), "locobot2", "locobot2", load_topic_map(), _network(domain_id), SAFETY
    )
    try:
        with pytest.raises(
            StaleSensorError, match=r"nothing received on /locobot2/mobile_base/odom"
        ):
            robot.odometry()
        with pytest.raises(
            StaleSensorError, match=r"/locobot2/mobile_base/odom, /locobot2/joint_states"
        ):
            robot.wait_ready(timeout=0.2)
        with pytest.raises(StaleSensorError, match="no ground truth on hardware"):
            robot.oracle_pose()
    finally:
        robot.close()


@pytest.mark.parametrize("how", ["exception", "sigint"])
def test_an_agent_that_dies_stops_its_robot(domain_id: int, how: str):
    driver = Driver(domain_id)
    script = textwrap.dedent(f"""
        import os, signal, sys, time
        from pathlib import Path
        from pgswarm.hardware.dds import DdsNode
        from pgswarm.hardware.fleet import Network, Safety
        from pgswarm.hardware.ros_robot import RosRobot
        from pgswarm.hardware.topic_map import load_topic_map
        net = Network({domain_id}, Path({str(HARDWARE / "dds" / "cyclonedds_loopback.xml")!r}),
                      "pgswarm/tokens", "pgswarm/estop", "pgswarm/tick", False)
        with RosRobot(DdsNode({domain_id}), "locobot1", "locobot1", load_topic_map(), net,
                      Safety(watchdog=5.0)) as robot:
            end = time.monotonic() + 10
            while time.monotonic() < end:
                robot.set_base_twist(0.2, 0.0)
                time.sleep(0.02)
                if {how!r} == "exception" and os.path.exists(sys.argv[1]):
                    raise RuntimeError("the agent crashed")
                if {how!r} == "sigint" and os.path.exists(sys.argv[1]):
                    os.kill(os.getpid(), signal.SIGINT)
        """)
    flag = Path(f"/tmp/pgswarm-test-flag-{domain_id}-{how}")
    flag.unlink(missing_ok=True)
    proc = subprocess.Popen([sys.executable, "-c", script, str(flag)], stderr=subprocess.PIPE)
    try:
        moving = driver.wait_for("base_twist", 5, timeout=20.0)
        assert moving and moving[-1].linear.x == pytest.approx(0.2)
        flag.touch()
        proc.wait(timeout=20)
        time.sleep(0.2)
        driver.poll()
        assert driver.got["base_twist"][-1].linear.x == 0.0  # the last word is a stop
    finally:
        flag.unlink(missing_ok=True)
        proc.kill()


def test_with_sim_time_the_watchdog_counts_ros_time(domain_id: int):
    """Waiting in the twin's lock-step (the clock stands still) is not a stall; a clock that
    runs on while the agent does not tick is."""
    driver = Driver(domain_id)
    clock = driver.node.writer("/clock", "rosgraph_msgs/msg/Clock", depth=1)
    net = Network(
        domain_id,
        HARDWARE / "dds" / "cyclonedds_loopback.xml",
        "pgswarm/tokens",
        "pgswarm/estop",
        "pgswarm/tick",
        True,
    )
    robot = RosRobot(DdsNode(domain_id), "locobot1", "locobot1", load_topic_map(), net, SAFETY)
    try:
        end = time.monotonic() + 5.0
        while robot.time() < 1.0 and time.monotonic() < end:
            clock.write(driver.T.Clock(clock=time_msg(1.0)))
            time.sleep(0.01)
        robot.set_base_twist(0.2, 0.0)
        n = len(driver.wait_for("base_twist", 1))
        time.sleep(2 * SAFETY.watchdog)  # wall time passes, ROS time does not
        driver.poll()
        assert len(driver.got["base_twist"]) == n and robot.watchdog_stops == 0
        for k in range(1, 20):  # the clock runs 0.5 s on without a tick from the agent
            clock.write(driver.T.Clock(clock=time_msg(1.0 + 0.025 * k)))
            time.sleep(0.01)
        twists = driver.wait_for("base_twist", n + 1)
        assert twists[-1].linear.x == 0.0 and robot.watchdog_stops >= 1
    finally:
        robot.close()
