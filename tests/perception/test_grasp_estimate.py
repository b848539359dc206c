"""The camera brick estimator on rendered twin setups (the oracle only checks the answers)."""

from __future__ import annotations

import math
import os
from dataclasses import replace

import numpy as np
import pytest

os.environ.setdefault("MUJOCO_GL", "egl")

from pgswarm.errors import ConfigError
from pgswarm.grasp.skills import Retreat
from pgswarm.perception.grasp_estimate import (
    CameraBrickEstimator,
    colour_mask,
    fit_brick_top,
)
from pgswarm.sim.grasp_trials import TrialRunner, run_batch
from pgswarm.sim.twin_robot import step_robots

DT = 0.02


@pytest.fixture(scope="module")
def runner() -> TrialRunner:
    return TrialRunner(0, "camera")


def _setup(runner: TrialRunner, index: int) -> tuple[str, np.ndarray]:
    rng = np.random.default_rng([0, index])
    target, _, _ = runner._setup(rng)
    truth = runner.robot.oracle_brick(target)
    # Arm to the carry pose on the side away from the brick, out of the camera's view.
    cx, cy, cz = runner.config.carry
    look = replace(runner.config, carry=(cx, -math.copysign(abs(cy), truth[1]), cz))
    skill = Retreat(runner.robot, runner.kin, look, DT)
    while skill.tick().name == "RUNNING":
        step_robots(runner.scene, [runner.robot], DT)
    return target, runner.robot.oracle_brick(target)


def _look(est: CameraBrickEstimator, runner: TrialRunner, fixes: int = 2) -> None:
    for _ in range(150):
        est.update()
        if est.fixes >= fixes:
            return
        step_robots(runner.scene, [runner.robot], DT)


def _yaw_error(a: float, b: float) -> float:
    return abs((a - b + math.pi / 2) % math.pi - math.pi / 2)


def test_fit_brick_top_recovers_a_rectangle() -> None:
    rng = np.random.default_rng(1)
    yaw = 0.7
    local = rng.uniform([-0.0318, -0.0159], [0.0318, 0.0159], size=(2000, 2))
    c, s = math.cos(yaw), math.sin(yaw)
    xy = local @ np.array([[c, s], [-s, c]]) + np.array([0.25, -0.05])
    centre, fit_yaw, (long, short) = fit_brick_top(xy)
    assert np.hypot(*(centre - [0.25, -0.05])) < 1e-3
    assert _yaw_error(fit_yaw, yaw) < math.radians(1)
    assert abs(long - 0.0636) < 2e-3 and abs(short - 0.0318) < 2e-3


def test_colour_mask_separates_colours() -> None:
    rgb = np.array([[[200, 20, 20], [230, 200, 20], [30, 160, 40], [235, 235, 235]]], np.uint8)
    for i, colour in enumerate(("red", "yellow", "green", "white")):
        mask = colour_mask(rgb, colour)[0]
        assert mask[i] and mask.sum() == 1, colour
    with pytest.raises(ConfigError, match="colours"):
        colour_mask(rgb, "blue")


def test_estimate_within_bounds_on_rendered_setups(runner: TrialRunner) -> None:
    errors = [runner.estimator_errors(index) for index in (0, 2, 6, 9)]
    assert all(e is not None for e in errors), errors
    pos = max(e[0] for e in errors if e is not None)
    yaw = max(e[1] for e in errors if e is not None)
    assert pos < 0.015 and yaw < math.radians(10), errors


def test_follows_odometry_when_view_blocked_and_rejects_other_colours(
    runner: TrialRunner,
) -> None:
    assert runner.detector is not None
    target, truth = _setup(runner, 0)  # green brick, no neighbours
    colour = target.split("_")[0]
    other = next(c for c in ("red", "yellow", "white") if c != colour)
    wrong = CameraBrickEstimator(runner.robot, runner.detector, other, (truth[0], truth[1]))
    est = CameraBrickEstimator(runner.robot, runner.detector, colour, (truth[0], truth[1]))
    _look(est, runner)
    for _ in range(10):
        wrong.update(aim=False)
        step_robots(runner.scene, [runner.robot], DT)
    assert est.estimate() is not None
    assert wrong.estimate() is None  # only green near the robot; others parked > max_range
    # Turn away from the brick on the spot without the camera (blocked view): odometry only.
    fixes = est.fixes
    robot = runner.robot
    robot.set_pan_tilt(math.pi / 2, 0.0)
    for _ in range(40):
        step_robots(runner.scene, [robot], DT)
    robot.set_base_twist(0.0, 0.6)
    for _ in range(50):
        step_robots(runner.scene, [robot], DT)
        est.update(aim=False)
    robot.set_base_twist(0.0, 0.0)
    for _ in range(20):
        step_robots(runner.scene, [robot], DT)
    assert est.fixes == fixes, "the brick should be out of view"
    truth2 = robot.oracle_brick(target)
    got = est.estimate()
    assert got is not None
    assert math.hypot(got.x - truth2[0], got.y - truth2[1]) < 0.02
    assert _yaw_error(got.yaw, truth2[3]) < math.radians(10)
    # The brick moved in the robot frame (it turned ~0.5 rad): the estimate moved with it.
    assert math.hypot(got.x - truth[0], got.y - truth[1]) > 0.05


def test_small_camera_batch_runs_and_reports() -> None:
    result = run_batch(2, seed=5, perception="camera")
    assert result.perception == "camera" and result.as_dict()["perception"] == "camera"
    assert result.trials == 2 == result.successes + sum(result.failures.values())
    assert result.successes >= 1
