"""TwinRobot: commands validated before physics, ramps and rate limits, odometry from the
encoders, joint states, lazily rendered camera frames, the oracle accessors."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from pgswarm.models import ARM_VELOCITY_LIMIT, WHEEL_RADIUS, WHEEL_SEPARATION
from pgswarm.robot import ARM_JOINTS, BASE_LIMITS, CommandError
from pgswarm.scenario import load_scenario
from pgswarm.sim.scene import Scene, SceneOptions, build_scene
from pgswarm.sim.twin_robot import JOINT_NAMES, TwinRobot, step_robots

DT = 0.02


@pytest.fixture
def scene() -> Scene:
    layout = load_scenario("brick_layering").layout()
    scene = build_scene(
        layout, robots=1, bricks={"red": 1}, seed=0, options=SceneOptions(sleep=False)
    )
    # Robot at the arena centre facing +x, the brick 25 cm ahead of it.
    adr = scene.robot("r0").free_qpos
    scene.data.qpos[adr : adr + 2] = 0.0
    scene.data.qpos[adr + 3 : adr + 7] = (1.0, 0.0, 0.0, 0.0)
    badr = scene.brick("red_0").qpos
    scene.data.qpos[badr : badr + 3] = (0.25, 0.05, 0.0097)
    scene.data.qpos[badr + 3 : badr + 7] = (math.cos(0.2), 0.0, 0.0, math.sin(0.2))
    mujoco.mj_forward(scene.model, scene.data)
    return scene


def test_nan_commands_rejected_before_physics(scene: Scene) -> None:
    robot = TwinRobot(scene, "r0")
    ctrl = scene.data.ctrl.copy()
    with pytest.raises(CommandError):
        robot.set_base_twist(math.nan, 0.0)
    with pytest.raises(CommandError):
        robot.set_arm([0.0, math.inf, 0.0, 0.0])
    with pytest.raises(CommandError):
        robot.set_gripper(math.nan)
    with pytest.raises(CommandError):
        robot.set_pan_tilt(0.0, math.nan)
    with pytest.raises(CommandError):
        robot.set_arm({"wrist_rotate": 0.1})
    step_robots(scene, [robot], DT)
    np.testing.assert_array_equal(scene.data.ctrl, ctrl)
    assert np.all(np.isfinite(scene.data.qpos))


def test_arm_targets_rate_limited_to_pi_per_second(scene: Scene) -> None:
    robot = TwinRobot(scene, "r0")
    before = robot.arm_targets
    robot.set_arm({"waist": 1.5, "shoulder": 0.0})
    step_robots(scene, [robot], DT)
    after = robot.arm_targets
    assert after["waist"] - before["waist"] == pytest.approx(ARM_VELOCITY_LIMIT * DT)
    waist = scene.robot("r0").actuators["waist"]
    assert scene.data.ctrl[waist] == pytest.approx(after["waist"])
    for _ in range(60):
        step_robots(scene, [robot], DT)
    assert robot.arm_targets["waist"] == pytest.approx(1.5)
    assert robot.joint_states().position["waist"] == pytest.approx(1.5, abs=0.03)


def test_twist_ramps_within_acceleration_limits(scene: Scene) -> None:
    robot = TwinRobot(scene, "r0")
    robot.set_base_twist(0.4, 0.0)
    step_robots(scene, [robot], DT)
    index = scene.robot("r0")
    left = scene.data.ctrl[index.actuators["left_wheel"]]
    assert left * WHEEL_RADIUS == pytest.approx(BASE_LIMITS.linear_accel * DT)
    robot.set_base_twist(5.0, 0.0)  # clamped to the speed limit
    assert robot.last_clamped == ["base twist"]
    for _ in range(60):
        step_robots(scene, [robot], DT)
    left = scene.data.ctrl[index.actuators["left_wheel"]]
    assert left * WHEEL_RADIUS == pytest.approx(BASE_LIMITS.linear)


def test_gripper_opening_maps_to_finger_position(scene: Scene) -> None:
    robot = TwinRobot(scene, "r0")
    robot.set_gripper(0.05)
    for _ in range(25):
        step_robots(scene, [robot], DT)
    gripper = scene.robot("r0").actuators["gripper"]
    assert scene.data.ctrl[gripper] == pytest.approx(0.025)
    joints = robot.joint_states().position
    assert joints["left_finger"] - joints["right_finger"] == pytest.approx(0.05, abs=1e-3)


def test_odometry_tracks_truth_on_a_short_drive(scene: Scene) -> None:
    robot = TwinRobot(scene, "r0")
    start = robot.oracle_pose()
    robot.set_arm({"waist": 0.0})
    for k in range(150):  # 3 s: forward, then an arc
        robot.set_base_twist(0.25, 0.0 if k < 75 else 0.8)
        step_robots(scene, [robot], DT)
    truth = robot.oracle_pose() - start
    odom = np.array(robot.odometry().pose)
    travelled = float(np.hypot(*truth[:2]))
    assert travelled > 0.4
    # Odometry integrates the encoders, so it drifts, but only a little on a short drive.
    assert np.hypot(*(odom[:2] - truth[:2])) < 0.02 * travelled + 0.005
    assert abs(odom[2] - truth[2]) < math.radians(3)
    # ... and it is not the ground truth.
    assert not np.allclose(odom, truth, atol=1e-6)


def test_odometry_integrates_encoder_arcs() -> None:
    """The midpoint rule on one encoder interval: equal wheel arcs -> straight, opposite -> turn."""
    layout = load_scenario("brick_layering").layout()
    scene = build_scene(layout, robots=1, bricks={}, seed=0, options=SceneOptions(sleep=False))
    robot = TwinRobot(scene, "r0")
    sensor = scene.model.sensor("r0/left_wheel_encoder").id
    adr_l = int(scene.model.sensor_adr[sensor])
    adr_r = int(scene.model.sensor_adr[scene.model.sensor("r0/right_wheel_encoder").id])
    scene.data.sensordata[adr_l] += 1.0
    scene.data.sensordata[adr_r] += 1.0
    robot.sense()
    assert robot.odometry().pose == pytest.approx((WHEEL_RADIUS, 0.0, 0.0))
    scene.data.sensordata[adr_l] -= 1.0
    scene.data.sensordata[adr_r] += 1.0
    robot.sense()
    yaw = 2 * WHEEL_RADIUS / WHEEL_SEPARATION
    assert robot.odometry().pose == pytest.approx((WHEEL_RADIUS, 0.0, yaw))


def test_joint_states_and_time(scene: Scene) -> None:
    robot = TwinRobot(scene, "r0")
    states = robot.joint_states()
    assert tuple(states.position) == JOINT_NAMES
    index = scene.robot("r0")
    for joint in ARM_JOINTS:
        assert states.position[joint] == pytest.approx(scene.data.qpos[index.joints[joint]])
    step_robots(scene, [robot], DT)
    assert robot.time() == pytest.approx(DT)


def test_oracle_brick_in_robot_frame(scene: Scene) -> None:
    robot = TwinRobot(scene, "r0")
    x, y, z, yaw = robot.oracle_brick("red_0")
    assert (x, y, z) == pytest.approx((0.25, 0.05, 0.0097), abs=1e-6)
    # Long (y) axis of a brick turned by 0.4 rad about z points at 0.4 + pi/2.
    assert math.cos(yaw - (0.4 + math.pi / 2)) == pytest.approx(1.0, abs=1e-9)


def test_camera_renders_lazily_at_its_rate(scene: Scene) -> None:
    robot = TwinRobot(scene, "r0", camera_resolution=(160, 120), camera_rate=10.0)
    try:
        frame = robot.camera()
        assert frame is not None
        assert frame.rgb.shape == (120, 160, 3) and frame.rgb.dtype == np.uint8
        assert frame.depth is not None and frame.depth.shape == (120, 160)
        assert frame.intrinsics[0, 2] == pytest.approx(80.0)
        assert float(frame.rgb.std()) > 1.0  # not a blank image
        step_robots(scene, [robot], DT)
        assert robot.camera() is frame  # cached: younger than 1 / rate
        for _ in range(5):
            step_robots(scene, [robot], DT)
        newer = robot.camera()
        assert newer is not frame and newer is not None
        assert newer.stamp == pytest.approx(6 * DT)
    finally:
        robot.close()


def test_bad_camera_rate_rejected(scene: Scene) -> None:
    with pytest.raises(Exception, match="camera_rate"):
        TwinRobot(scene, "r0", camera_rate=0.0)


def test_bumper_reports_a_brick_ahead_and_on_the_left(scene: Scene) -> None:
    """Driving into the brick 25 cm ahead (5 cm left of centre) presses the centre switch; a
    brick beside the base's front-left presses the left one; nothing when clear."""
    robot = TwinRobot(scene, "r0")
    assert robot.bumper() == (False, False, False)
    pressed = (False, False, False)
    for _ in range(100):  # 2 s at 0.1 m/s reaches the brick (its near face ~6 cm ahead)
        robot.set_base_twist(0.1, 0.0)
        step_robots(scene, [robot], DT)
        if any(pressed := robot.bumper()):
            break
    assert pressed == (False, True, False)
    badr = scene.brick("red_0").qpos
    x, y, _ = robot.oracle_pose()
    side = 0.178 + 0.016 - 0.004  # 4 mm into the bumper (radius + half the short side)
    scene.data.qpos[badr : badr + 3] = (x + side * math.cos(1.0), y + side * math.sin(1.0), 0.0097)
    scene.data.qpos[badr + 3 : badr + 7] = (math.cos(0.5), 0.0, 0.0, math.sin(0.5))
    mujoco.mj_forward(scene.model, scene.data)
    assert robot.bumper() == (True, False, False)
