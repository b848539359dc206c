"""Command validation of the robot interface: the same on every backend."""

from __future__ import annotations

import math

import pytest

from pgswarm.robot import (
    ARM_JOINTS,
    ARM_LIMITS,
    BASE_LIMITS,
    CameraFrame,
    CommandError,
    Imu,
    JointStates,
    Odometry,
    Robot,
    SensorError,
)


class Recorder(Robot):
    """A backend that records what reaches it."""

    def __init__(self) -> None:
        super().__init__("rec")
        self.sent: list[tuple[str, object]] = []

    def _send_twist(self, linear: float, angular: float) -> None:
        self.sent.append(("twist", (linear, angular)))

    def _send_arm(self, targets: dict[str, float]) -> None:
        self.sent.append(("arm", targets))

    def _send_gripper(self, opening: float) -> None:
        self.sent.append(("gripper", opening))

    def _send_pan_tilt(self, pan: float, tilt: float) -> None:
        self.sent.append(("pan_tilt", (pan, tilt)))

    def camera(self) -> CameraFrame | None:
        return None

    def odometry(self) -> Odometry:
        return Odometry((0.0, 0.0, 0.0), (0.0, 0.0), 0.0)

    def joint_states(self) -> JointStates:
        return JointStates({}, {}, 0.0)

    def time(self) -> float:
        return 0.0


def test_limits_match_the_reference_facts() -> None:
    assert math.degrees(ARM_LIMITS["shoulder"][0]) == pytest.approx(-111)
    assert math.degrees(ARM_LIMITS["elbow"][1]) == pytest.approx(92)
    assert math.degrees(ARM_LIMITS["wrist_angle"][1]) == pytest.approx(123)
    assert (BASE_LIMITS.linear, BASE_LIMITS.angular) == (0.46, 1.9)


def test_nan_commands_are_rejected_and_nothing_is_sent() -> None:
    robot = Recorder()
    for call in (
        lambda: robot.set_base_twist(float("nan"), 0.0),
        lambda: robot.set_arm([0.0, float("inf"), 0.0, 0.0]),
        lambda: robot.set_gripper(float("nan")),
        lambda: robot.set_pan_tilt(0.0, float("nan")),
    ):
        with pytest.raises(CommandError, match="finite"):
            call()
    assert robot.sent == []


def test_out_of_limit_commands_are_clamped_and_reported() -> None:
    robot = Recorder()
    robot.set_base_twist(2.0, -9.0)
    assert robot.sent[-1] == ("twist", (0.46, -1.9))
    assert robot.last_clamped == ["base twist"]
    robot.set_arm({"elbow": 3.0})
    assert robot.sent[-1] == ("arm", {"elbow": ARM_LIMITS["elbow"][1]})
    robot.set_gripper(0.2)
    assert robot.sent[-1] == ("gripper", 0.074)
    robot.set_base_twist(0.1, 0.2)
    assert robot.last_clamped == []


def test_bad_arm_commands_name_the_joints() -> None:
    robot = Recorder()
    with pytest.raises(CommandError, match="'wrist_rotate'"):
        robot.set_arm({"wrist_rotate": 0.0})
    with pytest.raises(CommandError, match="4 values"):
        robot.set_arm([0.0, 0.0])
    robot.set_arm([0.1, 0.2, 0.3, 0.4])
    assert robot.sent[-1] == ("arm", dict(zip(ARM_JOINTS, [0.1, 0.2, 0.3, 0.4], strict=True)))


class WithGyro(Recorder):
    """A backend whose gyro hands on whatever it is given."""

    def __init__(self, reading: Imu | None) -> None:
        super().__init__()
        self.reading = reading

    def _read_imu(self) -> Imu | None:
        return self.reading


def test_imu_defaults_to_none_for_a_robot_without_a_gyro() -> None:
    assert Recorder().imu() is None


def test_imu_readings_pass_validation() -> None:
    reading = Imu(yaw_rate=-0.3, stamp=2.5, yaw=1.0)
    assert WithGyro(reading).imu() == reading
    assert WithGyro(Imu(yaw_rate=0.1, stamp=0.0)).imu() == Imu(0.1, 0.0, None)


@pytest.mark.parametrize(
    ("reading", "field"),
    [
        (Imu(yaw_rate=math.nan, stamp=1.0), "yaw_rate"),
        (Imu(yaw_rate=0.0, stamp=math.inf), "stamp"),
        (Imu(yaw_rate=0.0, stamp=1.0, yaw=math.nan), "yaw"),
    ],
)
def test_nan_imu_readings_are_refused_naming_the_field(reading: Imu, field: str) -> None:
    with pytest.raises(SensorError, match=field):
        WithGyro(reading).imu()
