"""Arm skills in physics: pick from the floor and place 20 cm away, missed grasps detected and
retried, a lost brick detected as a slip, the base approach squares the grasp."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from pgswarm.core.status import Status
from pgswarm.grasp.kinematics import ARM_BASE, ArmKinematics
from pgswarm.grasp.skills import (
    BRICK_SIZE,
    Approach,
    ArmSkill,
    BrickEstimate,
    GraspConfig,
    Pick,
    Place,
    Retreat,
    grasp_skew,
    grasp_width,
    on_its_end,
    on_its_side,
)
from pgswarm.scenario import load_scenario
from pgswarm.sim.render import project
from pgswarm.sim.scene import Scene, SceneOptions, build_scene
from pgswarm.sim.twin_robot import TwinRobot, step_robots

DT = 0.02


@pytest.fixture(scope="module")
def kin() -> ArmKinematics:
    return ArmKinematics()


def _scene(brick_xy: tuple[float, float], long_axis_yaw: float) -> tuple[Scene, TwinRobot]:
    """One robot at the origin facing +x; brick red_0 on the floor at brick_xy with its long
    axis at long_axis_yaw (robot = world frame here)."""
    layout = load_scenario("brick_layering").layout()
    scene = build_scene(
        layout, robots=1, bricks={"red": 1}, seed=0, options=SceneOptions(sleep=False)
    )
    adr = scene.robot("r0").free_qpos
    scene.data.qpos[adr : adr + 2] = 0.0
    scene.data.qpos[adr + 3 : adr + 7] = (1.0, 0.0, 0.0, 0.0)
    body_yaw = long_axis_yaw - math.pi / 2
    badr = scene.brick("red_0").qpos
    scene.data.qpos[badr : badr + 3] = (*brick_xy, BRICK_SIZE[2] / 2 + 1e-4)
    scene.data.qpos[badr + 3 : badr + 7] = (math.cos(body_yaw / 2), 0, 0, math.sin(body_yaw / 2))
    mujoco.mj_forward(scene.model, scene.data)
    robot = TwinRobot(scene, "r0")
    return scene, robot


def _run(scene: Scene, robot: TwinRobot, skill: ArmSkill, limit: float = 30.0) -> Status:
    end = scene.time + limit
    while skill.tick() is Status.RUNNING and scene.time < end:
        step_robots(scene, [robot], DT)
    return skill.status


def _brick_corners(scene: Scene) -> np.ndarray:
    """(8, 3) world corners of brick red_0's collision box [m]."""
    pose = scene.brick_pose("red_0")
    rot = np.zeros(9)
    mujoco.mju_quat2Mat(rot, pose[3:7])
    half = np.array(BRICK_SIZE)[[0, 1, 2]] / 2
    signs = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    return pose[:3] + (signs * half) @ rot.reshape(3, 3).T


def _truth(robot: TwinRobot) -> BrickEstimate:
    return BrickEstimate.from_array(robot.oracle_brick("red_0"))


def test_grasp_width_and_skew() -> None:
    radial = math.atan2(-0.1, 0.25 - ARM_BASE[0])
    along = BrickEstimate(0.25, -0.1, 0.0096, radial + 0.3)
    across = BrickEstimate(0.25, -0.1, 0.0096, radial + math.pi / 2 - 0.2)
    assert grasp_width(along) == BRICK_SIZE[0]
    assert grasp_width(across) == BRICK_SIZE[1]
    assert grasp_skew(along) == pytest.approx(0.3)
    assert grasp_skew(across) == pytest.approx(0.2)
    assert grasp_skew(BrickEstimate(0.25, -0.1, 0.0096, radial + math.pi)) == pytest.approx(0.0)


def test_on_its_end_tells_standing_from_resting_on_another_brick() -> None:
    """On its end the centre is half the 63.6 mm length up; a flat brick on a flat one is at
    28.8 mm, one on its side on a flat one at 35.1 mm."""
    assert on_its_end(BrickEstimate(0.25, 0.0, BRICK_SIZE[1] / 2, 0.0))
    assert on_its_end(BrickEstimate(0.25, 0.0, BRICK_SIZE[1] / 2 - 0.0015, 0.0))  # tilted
    assert not on_its_end(BrickEstimate(0.25, 0.0, BRICK_SIZE[2] * 1.5, 0.0))
    assert not on_its_end(BrickEstimate(0.25, 0.0, BRICK_SIZE[2] + BRICK_SIZE[0] / 2, 0.0))
    assert not on_its_end(BrickEstimate(0.25, 0.0, BRICK_SIZE[2] / 2, 0.0))


def test_on_its_side_tells_the_resting_heights_apart() -> None:
    """Flat, the centre is half the 19.2 mm height up; on its side, half the 31.8 mm width."""
    assert not on_its_side(BrickEstimate(0.25, 0.0, BRICK_SIZE[2] / 2, 0.0))
    assert on_its_side(BrickEstimate(0.25, 0.0, BRICK_SIZE[0] / 2, 0.0))
    assert not on_its_side(BrickEstimate(0.25, 0.0, BRICK_SIZE[2] / 2 + 0.002, 0.0))  # noise


def test_pick_and_place_20_cm_in_physics(kin: ArmKinematics) -> None:
    start, goal = (0.26, -0.1), (0.26, 0.1)
    radial = math.atan2(start[1] - ARM_BASE[1], start[0] - ARM_BASE[0])
    scene, robot = _scene(start, radial)  # long axis radial: taken across its 31.8 mm side
    robot.set_pan_tilt(0.0, 0.8)
    pick = Pick(robot, kin, lambda: _truth(robot), dt=DT)
    assert _run(scene, robot, pick) is Status.SUCCESS, pick.detail
    assert pick.width == BRICK_SIZE[0]
    assert pick.attempts_used == 1
    # Held in the carry pose, off the floor, for 2 s.
    for _ in range(100):
        step_robots(scene, [robot], DT)
        assert pick.holding()
    assert scene.brick_pose("red_0")[2] > 0.1
    # The carry pose holds the brick beside the camera's view (pan 0, tilt 0..0.8 rad).
    assert robot.joint_states().position["tilt"] == pytest.approx(0.8, abs=0.02)
    for tilt in (0.8, 0.0, 0.5):
        robot.set_pan_tilt(0.0, tilt)
        for _ in range(30):
            step_robots(scene, [robot], DT)
        uv = project(
            scene.model, scene.data, scene.robot("r0").camera, _brick_corners(scene), 640, 480
        )
        outside = np.all(uv[:, 0] < 0) or np.all(uv[:, 0] > 640) or np.all(uv[:, 1] > 480)
        assert outside, (tilt, uv)
    place = Place(robot, kin, goal, pick, dt=DT)
    assert _run(scene, robot, place) is Status.SUCCESS, place.detail
    assert _run(scene, robot, Retreat(robot, kin, dt=DT)) is Status.SUCCESS
    for _ in range(20):
        step_robots(scene, [robot], DT)
    final = robot.oracle_brick("red_0")
    assert math.hypot(final[0] - goal[0], final[1] - goal[1]) < 0.01
    assert final[2] == pytest.approx(BRICK_SIZE[2] / 2, abs=0.002)
    moved = math.hypot(final[0] - start[0], final[1] - start[1])
    assert moved == pytest.approx(0.2, abs=0.01)
    assert not scene.warnings()


def test_closing_on_nothing_is_detected_and_retried(kin: ArmKinematics) -> None:
    scene, robot = _scene((0.26, 0.0), 0.0)
    calls: list[int] = []

    def estimate() -> BrickEstimate:
        calls.append(1)
        truth = _truth(robot)
        if len(calls) == 1:  # a first, wrong estimate: 6 cm beside the brick
            return BrickEstimate(truth.x, truth.y + 0.06, truth.z, truth.yaw)
        return truth

    pick = Pick(robot, kin, estimate, dt=DT)
    assert _run(scene, robot, pick) is Status.SUCCESS, pick.detail
    assert pick.attempts_used == 2
    assert len(calls) == 2
    assert scene.brick_pose("red_0")[2] > 0.1


def test_missed_every_time_fails_as_missed(kin: ArmKinematics) -> None:
    scene, robot = _scene((0.26, 0.0), 0.0)
    config = GraspConfig(attempts=2)
    empty = BrickEstimate(0.25, 0.09, BRICK_SIZE[2] / 2, 0.0)
    pick = Pick(robot, kin, lambda: empty, config, dt=DT)
    assert _run(scene, robot, pick) is Status.FAILURE
    assert pick.failure == "missed"
    assert pick.attempts_used == 2
    assert "no brick" in pick.detail
    gap = robot.joint_states().position
    assert gap["left_finger"] - gap["right_finger"] > config.empty_gap  # reopened


def test_lost_brick_is_detected_as_slip(kin: ArmKinematics) -> None:
    scene, robot = _scene((0.26, 0.0), 0.0)
    pick = Pick(robot, kin, lambda: _truth(robot), dt=DT)
    assert _run(scene, robot, pick) is Status.SUCCESS, pick.detail
    assert pick.holding()
    # Take the brick out of the fingers (as if it slipped out).
    badr = scene.brick("red_0").qpos
    scene.data.qpos[badr : badr + 3] = (0.6, 0.3, BRICK_SIZE[2] / 2)
    for _ in range(10):
        step_robots(scene, [robot], DT)
    assert not pick.holding()
    place = Place(robot, kin, (0.26, 0.1), pick, dt=DT)
    assert _run(scene, robot, place) is Status.FAILURE
    assert place.failure == "slipped"


def test_unreachable_place_fails_as_ik_failed(kin: ArmKinematics) -> None:
    scene, robot = _scene((0.26, 0.0), 0.0)
    place = Place(robot, kin, (0.7, 0.0), dt=DT)
    assert _run(scene, robot, place) is Status.FAILURE
    assert place.failure == "ik_failed"


def test_approach_drives_to_a_square_grasp(kin: ArmKinematics) -> None:
    radial = math.atan2(0.05, 0.26 - ARM_BASE[0])
    scene, robot = _scene((0.26, 0.05), radial + math.radians(40))  # a 40 deg skew
    assert grasp_skew(_truth(robot)) == pytest.approx(math.radians(40), abs=1e-6)
    approach = Approach(robot, kin, lambda: _truth(robot), dt=DT)
    assert _run(scene, robot, approach) is Status.SUCCESS, approach.detail
    assert approach.moved
    after = _truth(robot)
    assert grasp_skew(after) < math.radians(8)  # odometry drift while turning leaves a few deg
    reach = math.hypot(after.x - ARM_BASE[0], after.y - ARM_BASE[1])
    assert approach.reach_range[0] <= reach <= approach.reach_range[1]
    pick = Pick(robot, kin, lambda: _truth(robot), dt=DT)
    assert _run(scene, robot, pick) is Status.SUCCESS, pick.detail


def test_approach_skips_a_square_brick(kin: ArmKinematics) -> None:
    radial = math.atan2(0.0, 0.26 - ARM_BASE[0])
    scene, robot = _scene((0.26, 0.0), radial)
    approach = Approach(robot, kin, lambda: _truth(robot), dt=DT)
    assert _run(scene, robot, approach) is Status.SUCCESS
    assert not approach.moved
    assert np.allclose(robot.odometry().pose, 0.0)


def test_brick_turned_by_closing_is_released_and_grasped_again(kin: ArmKinematics) -> None:
    # 40 deg off square, long axis nearer the finger axis: the pick expects the 63.6 mm width,
    # but closing turns the brick to its 31.8 mm side, off-centre: it lets go and grasps again.
    radial = math.atan2(0.0, 0.25 - ARM_BASE[0])
    scene, robot = _scene((0.25, 0.0), radial + math.radians(130))
    first = _truth(robot)
    assert grasp_width(first) == BRICK_SIZE[1]
    pick = Pick(robot, kin, lambda: _truth(robot), dt=DT)
    assert _run(scene, robot, pick) is Status.SUCCESS, pick.detail
    assert pick.regrasps >= 1 and pick.attempts_used == pick.regrasps + 1
    assert pick.holding()
    # Held square now: the gap matches the width the last estimate predicted.
    gap = robot.joint_states().position
    assert pick.width is not None
    assert abs(gap["left_finger"] - gap["right_finger"] - pick.width) < 0.008


def test_brick_dropped_while_lifting_is_grasped_again(kin: ArmKinematics) -> None:
    scene, robot = _scene((0.26, 0.0), 0.0)
    pick = Pick(robot, kin, lambda: _truth(robot), dt=DT)
    moved = False
    end = scene.time + 30.0
    while pick.tick() is Status.RUNNING and scene.time < end:
        if pick.held_gap is not None and not moved:
            # Just closed on it: take it out of the fingers, as if it slipped out, 3 cm away.
            badr = scene.brick("red_0").qpos
            scene.data.qpos[badr : badr + 3] = (0.27, 0.03, BRICK_SIZE[2] / 2 + 1e-4)
            scene.data.qvel[scene.brick("red_0").dof : scene.brick("red_0").dof + 6] = 0.0
            moved = True
        step_robots(scene, [robot], DT)
    assert moved
    assert pick.status is Status.SUCCESS, pick.detail
    assert pick.slips == 1 and pick.attempts_used == 2
    assert pick.holding() and scene.brick_pose("red_0")[2] > 0.1
