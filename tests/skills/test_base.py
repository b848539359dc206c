"""Base skills on a kinematic unicycle: go-to-pose accuracy, avoidance, deadlock, wander."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pgswarm.scenario import Region
from pgswarm.skills.base import DriveConfig, LocalPlanner, Wanderer, go_to_pose, wrap

DT = 0.05
ARENA = (2.4, 2.0)
R = DriveConfig().radius


def _move(pose: np.ndarray, v: float, w: float, dt: float = DT) -> np.ndarray:
    """Exact unicycle step."""
    x, y, h = pose
    return np.array([x + v * math.cos(h) * dt, y + v * math.sin(h) * dt, wrap(h + w * dt)])


class _Ramp:
    """Acceleration-limited twist, like the Kobuki's (and TwinRobot's) ramps."""

    def __init__(self) -> None:
        self.v = 0.0
        self.w = 0.0

    def __call__(self, v: float, w: float) -> tuple[float, float]:
        self.v += max(-0.9 * DT, min(0.9 * DT, v - self.v))
        self.w += max(-7.7 * DT, min(7.7 * DT, w - self.w))
        return self.v, self.w


@pytest.mark.parametrize(
    "start,goal",
    [
        ((0.0, 0.0, 0.0), (0.5, 0.3, math.pi / 2)),
        ((0.2, -0.4, 2.5), (-0.3, 0.1, -1.0)),
        ((0.0, 0.0, 0.0), (-0.1, 0.0, 0.0)),  # just behind: reverses
    ],
)
def test_go_to_pose_reaches_the_pose_within_tolerance(start, goal) -> None:
    pose = np.array(start, float)
    ramp = _Ramp()
    for _ in range(int(30 / DT)):
        v, w, arrived = go_to_pose(tuple(pose), goal, 0.008, math.radians(1.5))
        if arrived:
            break
        pose = _move(pose, *ramp(v, w))
    assert arrived
    assert math.hypot(pose[0] - goal[0], pose[1] - goal[1]) < 0.015
    assert abs(wrap(pose[2] - goal[2])) < math.radians(3)


def _run(
    starts: list[tuple[float, float, float]],
    goals: list[tuple[float, float]],
    seconds: float,
    seed: int = 0,
    tolerance: float = 0.05,
    boxes: tuple = (),
) -> tuple[np.ndarray, list[bool], float, list[np.ndarray]]:
    """Robots with LocalPlanners on unicycles; returns final poses, who arrived, the least
    centre distance seen and the trajectories."""
    n = len(starts)
    poses = [np.array(s, float) for s in starts]
    planners = [LocalPlanner(ARENA, np.random.default_rng([seed, i])) for i in range(n)]
    ramps = [_Ramp() for _ in range(n)]
    arrived = [False] * n
    least = math.inf
    traj: list[np.ndarray] = []
    for _ in range(int(seconds / DT)):
        cmds = []
        for i in range(n):
            if math.hypot(*(poses[i][:2] - goals[i])) < tolerance:
                arrived[i] = True
            if arrived[i]:
                cmds.append((0.0, 0.0))
                continue
            others = [tuple(poses[j][:2]) for j in range(n) if j != i]
            cmds.append(planners[i].command(tuple(poses[i]), goals[i], others, boxes, DT))
        poses = [_move(p, *ramps[i](*c)) for i, (p, c) in enumerate(zip(poses, cmds, strict=True))]
        traj.append(np.array([p[:2] for p in poses]))
        for i in range(n):
            for j in range(i + 1, n):
                least = min(least, float(math.hypot(*(poses[i][:2] - poses[j][:2]))))
        if all(arrived):
            break
    return np.array(poses), arrived, least, traj


def test_two_robots_swapping_places_pass_without_contact() -> None:
    starts = [(-0.8, 0.0, 0.0), (0.8, 0.0, math.pi)]
    goals = [(0.8, 0.0), (-0.8, 0.0)]
    _, arrived, least, _ = _run(starts, goals, 40.0)
    assert all(arrived)
    assert least > 2 * R  # footprints never touched


def test_swap_is_deterministic_by_seed() -> None:
    starts = [(-0.8, 0.02, 0.0), (0.8, 0.0, math.pi)]
    goals = [(0.8, 0.0), (-0.8, 0.0)]
    a = _run(starts, goals, 10.0, seed=3)[3]
    b = _run(starts, goals, 10.0, seed=3)[3]
    assert np.array_equal(np.array(a), np.array(b))


def test_four_robots_converging_on_one_slot_take_turns_without_deadlock() -> None:
    """Each robot wants the same point; whoever gets there leaves for its own parking spot.
    All four must have reached the point within the budget, with no footprint overlap."""
    slot = np.array([0.0, 0.55])
    starts = [(-0.8, -0.5, 0.5), (0.8, -0.5, 2.6), (-0.3, -0.7, 1.5), (0.3, -0.7, 1.6)]
    parks = [np.array(p) for p in [(-0.9, 0.6), (0.9, 0.6), (-0.9, -0.1), (0.9, -0.1)]]
    poses = [np.array(s, float) for s in starts]
    planners = [LocalPlanner(ARENA, np.random.default_rng([7, i])) for i in range(4)]
    ramps = [_Ramp() for _ in range(4)]
    reached = [False] * 4
    least = math.inf
    t = 0.0
    while t < 120.0 and not all(reached):
        cmds = []
        for i in range(4):
            goal = parks[i] if reached[i] else slot
            if not reached[i] and math.hypot(*(poses[i][:2] - slot)) < 0.08:
                reached[i] = True
            others = [tuple(poses[j][:2]) for j in range(4) if j != i]
            cmds.append(planners[i].command(tuple(poses[i]), tuple(goal), others, (), DT))
        poses = [_move(p, *ramps[i](*c)) for i, (p, c) in enumerate(zip(poses, cmds, strict=True))]
        for i in range(4):
            for j in range(i + 1, 4):
                least = min(least, float(math.hypot(*(poses[i][:2] - poses[j][:2]))))
        t += DT
    assert all(reached), f"reached {reached} after {t:.0f} s"
    assert least > 2 * R - 0.01  # the unicycles have no contact physics: near-touch only


def test_robot_never_enters_a_forbidden_box() -> None:
    """A goal beyond a filled row: the robot stops short instead of driving over it."""
    box = (-0.2, 0.8, 0.2, 0.86)
    pose = np.array([0.0, 0.0, math.pi / 2])
    planner = LocalPlanner(ARENA, np.random.default_rng(0))
    ramp = _Ramp()
    for _ in range(int(20 / DT)):
        v, w = planner.command(tuple(pose), (0.0, 0.95), [], [box], DT)
        pose = _move(pose, *ramp(v, w))
        nearest = np.clip(pose[:2], box[:2], box[2:])
        assert math.hypot(*(pose[:2] - nearest)) > R + 0.02
    assert pose[1] > 0.5  # it got close, it did not just stop


def test_walls_keep_the_robot_inside() -> None:
    pose = np.array([0.5, 0.0, 0.0])
    planner = LocalPlanner(ARENA, np.random.default_rng(0))
    ramp = _Ramp()
    for _ in range(int(15 / DT)):
        v, w = planner.command(tuple(pose), (2.0, 0.0), [], [], DT)
        pose = _move(pose, *ramp(v, w))
        assert pose[0] + R < ARENA[0] / 2
    assert pose[0] > 0.85


def test_wander_stays_in_its_region_and_moves_about() -> None:
    field = Region(center=(0.0, -0.35), size=(2.0, 1.0))
    rng = np.random.default_rng(5)
    wanderer = Wanderer(ARENA, R, rng)
    planner = LocalPlanner(ARENA, rng)
    ramp = _Ramp()
    box = wanderer.bounds(field, 0.0)
    pose = np.array([0.0, -0.35, 0.0])
    waypoints = set()
    xs = []
    for _ in range(int(90 / DT)):
        wp = wanderer.waypoint_for(tuple(pose), box, [], DT)
        waypoints.add(wp)
        assert box[0] <= wp[0] <= box[2] and box[1] <= wp[1] <= box[3]
        pose = _move(pose, *ramp(*planner.command(tuple(pose), wp, [], [], DT)))
        xs.append(pose[:2].copy())
        assert box[0] - 0.1 <= pose[0] <= box[2] + 0.1
        assert box[1] - 0.1 <= pose[1] <= box[3] + 0.1
    xs_arr = np.array(xs)
    assert len(waypoints) >= 5
    assert np.ptp(xs_arr[:, 0]) > 0.8  # it covers the region, not a corner


def test_a_goal_in_a_row_seen_from_beside_it_becomes_the_point_in_front() -> None:
    """A robot beside a filled row against the north wall, sent to a slot in it, ends in front
    of the slot (within arm's reach), not beside the row nor behind it at the wall."""
    box = (-0.2, 0.89, 0.2, 1.02)  # area1 grown by the row margin, touching the wall at y = 1
    slot = (0.05, 0.955)
    pose = np.array([0.45, 0.6, math.pi / 2])
    planner = LocalPlanner(ARENA, np.random.default_rng(0))
    ramp = _Ramp()
    for _ in range(int(30 / DT)):
        v, w = planner.command(tuple(pose), slot, [], [box], DT)
        pose = _move(pose, *ramp(v, w))
    assert math.hypot(pose[0] - slot[0], pose[1] - slot[1]) < 0.33, pose
    assert pose[1] < box[1] - R


def test_wall_margin_keeps_a_carried_load_off_the_walls() -> None:
    """With wall_margin m the footprint's centre stays radius + m from the walls (a carried
    brick sticks out above the floor), while a box still only needs the radius."""
    planner = LocalPlanner(ARENA, np.random.default_rng(0))
    planner.wall_margin = 0.07
    pose = np.array([0.5, 0.0, 0.0])
    ramp = _Ramp()
    for _ in range(int(15 / DT)):
        v, w = planner.command(tuple(pose), (2.0, 0.0), [], [], DT)
        pose = _move(pose, *ramp(v, w))
        assert pose[0] + R + 0.07 < ARENA[0] / 2
    assert pose[0] > 0.8
