"""TwinRobot's gyro: units and sign against the true yaw, seeded noise statistics, no gyro."""

from __future__ import annotations

import itertools
import math

import mujoco
import numpy as np
import pytest

from pgswarm.core.geometry import wrap
from pgswarm.scenario import load_scenario
from pgswarm.sim.scene import Scene, SceneOptions, build_scene
from pgswarm.sim.twin_robot import KOBUKI_GYRO, GyroModel, TwinRobot, step_robots

DT = 0.02
EXACT = GyroModel(noise_density=0.0, bias_std=0.0, bias_walk=0.0)


@pytest.fixture
def scene() -> Scene:
    layout = load_scenario("brick_layering").layout()
    scene = build_scene(layout, robots=1, bricks={}, seed=0, options=SceneOptions(sleep=False))
    scene.set_free_pose("r0", 0.0, 0.0, 0.0)
    mujoco.mj_forward(scene.model, scene.data)
    return scene


def test_gyro_rate_matches_true_yaw_rate_in_units_and_sign(scene: Scene) -> None:
    robot = TwinRobot(scene, "r0", gyro=EXACT)
    assert robot.imu() is None  # nothing sampled before the first tick
    yaws, rates, stamps = [], [], []
    for _ in range(100):  # turning left (counter-clockwise) for 2 s
        robot.set_base_twist(0.0, 1.0)
        step_robots(scene, [robot], DT)
        imu = robot.imu()
        assert imu is not None
        yaws.append(robot.oracle_pose()[2])
        rates.append(imu.yaw_rate)
        stamps.append(imu.stamp)
    finite_diff = np.array([wrap(b - a) for a, b in itertools.pairwise(yaws)]) / DT
    mid = 0.5 * (np.array(rates[1:]) + np.array(rates[:-1]))
    assert np.mean(mid[50:]) > 0.5  # counter-clockwise is positive, rad/s (not deg/s)
    np.testing.assert_allclose(mid[50:], finite_diff[50:], atol=0.08)
    assert abs(np.mean(mid[50:] - finite_diff[50:])) < 0.01
    np.testing.assert_allclose(np.diff(stamps), DT, atol=1e-9)  # 50 Hz at a 50 Hz control tick


def test_on_board_yaw_integrates_the_rate(scene: Scene) -> None:
    robot = TwinRobot(scene, "r0", gyro=EXACT)
    start = robot.oracle_pose()[2]
    for _ in range(150):
        robot.set_base_twist(0.1, -0.8)
        step_robots(scene, [robot], DT)
    imu = robot.imu()
    assert imu is not None and imu.yaw is not None
    turned = wrap(robot.oracle_pose()[2] - start)
    assert turned < -1.0
    assert abs(wrap(imu.yaw - turned)) < 0.02


def _still_rates(scene: Scene, gyro: GyroModel, rng_seed: int, n: int = 500) -> np.ndarray:
    scene.reset()
    scene.set_free_pose("r0", 0.0, 0.0, 0.0)
    mujoco.mj_forward(scene.model, scene.data)
    robot = TwinRobot(scene, "r0", gyro=gyro, rng=np.random.default_rng(rng_seed))
    out = []
    for _ in range(n):
        step_robots(scene, [robot], DT)
        imu = robot.imu()
        assert imu is not None
        out.append(imu.yaw_rate)
    return np.array(out)


def test_noise_is_seeded_and_has_the_model_statistics(scene: Scene) -> None:
    white = GyroModel(bias_std=0.0, bias_walk=0.0)
    a = _still_rates(scene, white, 7)
    b = _still_rates(scene, white, 7)
    c = _still_rates(scene, white, 8)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    # Standing still: the true rate is ~0, so the readings are the white noise.
    assert abs(np.std(a) / white.sample_std - 1.0) < 0.15
    assert abs(np.mean(a)) < 4 * white.sample_std / math.sqrt(len(a))


def test_bias_is_drawn_per_robot_and_drifts(scene: Scene) -> None:
    biased = GyroModel(noise_density=0.0, bias_std=0.01, bias_walk=0.001)
    a = _still_rates(scene, biased, 1)
    b = _still_rates(scene, biased, 2)
    assert abs(np.mean(a) - np.mean(b)) > 1e-4  # each generator draws its own bias
    assert np.std(np.diff(a)) > 0  # the bias walks
    # The default generator is seeded from the scene seed and the robot name: reproducible.
    r1 = TwinRobot(scene, "r0")
    r2 = TwinRobot(scene, "r0")
    assert r1._gyro_bias == r2._gyro_bias
    assert KOBUKI_GYRO.rate == 50.0


def test_robot_without_gyro_reports_none(scene: Scene) -> None:
    robot = TwinRobot(scene, "r0", gyro=None)
    step_robots(scene, [robot], DT)
    assert robot.imu() is None


def test_gyro_saturates_at_full_scale(scene: Scene) -> None:
    tiny = GyroModel(noise_density=0.0, bias_std=0.0, bias_walk=0.0, full_scale=0.2)
    robot = TwinRobot(scene, "r0", gyro=tiny)
    for _ in range(60):
        robot.set_base_twist(0.0, 1.5)
        step_robots(scene, [robot], DT)
    imu = robot.imu()
    assert imu is not None and imu.yaw_rate == pytest.approx(0.2)
