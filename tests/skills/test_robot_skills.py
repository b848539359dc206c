"""RobotSkills pieces: the grasp-side choice, the place point, and the grasp-session calls
to the brick source (the last on the twin)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pgswarm.errors import ConfigError
from pgswarm.grasp import ARM_BASE, BRICK_SIZE, ArmKinematics, BrickEstimate, grasp_width
from pgswarm.skills.robot_skills import SideApproach


class _NoRobot:
    """Approach.goal is pure geometry: it never touches the robot."""


def _approach(side: str) -> SideApproach:
    return SideApproach(_NoRobot(), ArmKinematics(), lambda: None, side=side)  # type: ignore[arg-type]


def _after(goal: tuple[float, float, float], est: BrickEstimate) -> BrickEstimate:
    """The brick estimate seen from the goal pose (robot frame at the goal)."""
    gx, gy, gh = goal
    dx, dy = est.x - gx, est.y - gy
    c, s = math.cos(gh), math.sin(gh)
    return BrickEstimate(c * dx + s * dy, -s * dx + c * dy, est.z, est.yaw - gh)


@pytest.mark.parametrize("side,width", [("short", BRICK_SIZE[0]), ("long", BRICK_SIZE[1])])
def test_side_approach_puts_the_chosen_side_between_the_fingers(side: str, width: float) -> None:
    far = BrickEstimate(0.9, 0.4, 0.0096, 0.7)  # far enough to drive to any side
    goal = _approach(side).goal(far)
    assert goal is not None
    seen = _after(goal, far)
    assert grasp_width(seen) == width
    r = math.hypot(seen.x - ARM_BASE[0], seen.y - ARM_BASE[1])
    assert 0.12 <= r <= 0.19 and abs(seen.y) < 1e-6  # dead ahead of the waist, in reach


def test_side_approach_leaves_a_square_brick_of_the_right_side_alone() -> None:
    ahead = BrickEstimate(ARM_BASE[0] + 0.15, 0.0, 0.0096, 0.0)  # long axis radial: short grasp
    assert _approach("short").goal(ahead) is None
    assert _approach("long").goal(ahead) is not None


def test_side_approach_rejects_an_unknown_side() -> None:
    with pytest.raises(ConfigError, match="short, long"):
        _approach("diagonal")


def test_a_waypoint_first_when_the_brick_is_too_near_to_drive_round() -> None:
    near = BrickEstimate(0.25, 0.0, 0.0096, math.pi / 2)  # long axis across: wrong for 'short'
    goal = _approach("short").goal(near)
    assert goal is not None
    # The robot does not drive its footprint through the brick on the way.
    gx, gy, _ = goal
    t = np.clip((near.x * gx + near.y * gy) / (gx * gx + gy * gy), 0.0, 1.0)
    assert math.hypot(near.x - t * gx, near.y - t * gy) >= 0.178 + 0.0356


def test_side_approach_turns_off_square_when_bricks_block_every_square_pose() -> None:
    """Bricks beside both square approach poses: a heading 10-20 deg off square is chosen
    (grasps that skewed still hold), not a waypoint that leaves the brick out of reach."""
    target = BrickEstimate(0.5, 0.0, 0.0096, 0.0)  # long axis along x: approach along x
    blockers = [(0.41, -0.10), (0.60, 0.10), (0.85, 0.0)]
    goal = _approach("short").goal(target, blockers)
    assert goal is not None
    seen = _after(goal, target)
    off = abs(math.degrees(goal[2])) % 180
    assert 5 <= min(off, 180 - off) <= 25
    r = math.hypot(seen.x - ARM_BASE[0], seen.y - ARM_BASE[1])
    assert 0.12 <= r <= 0.19


def test_a_brick_in_reach_with_a_blocked_square_pose_is_grasped_where_it_lies() -> None:
    skewed = BrickEstimate(ARM_BASE[0] + 0.15, 0.0, 0.0096, math.radians(15))
    blockers = [(0.05, -0.2), (0.05, 0.2)]  # touching the footprint on both sides
    assert _approach("short").goal(skewed, blockers) is None


class _RecordingBricks:
    """A brick source that records the skills' calls (and answers from the twin's oracle)."""

    def __init__(self, inner) -> None:
        self.inner = inner
        self.perception = inner.perception
        self.calls: list[tuple[object, ...]] = []

    def observe(self):
        return self.inner.observe()

    def estimate(self, handle: int):
        self.calls.append(("estimate", handle))
        return self.inner.estimate(handle)

    def begin_grasp(self, handle: int) -> None:
        self.calls.append(("begin", handle))
        self.inner.begin_grasp(handle)

    def end_grasp(self) -> None:
        self.calls.append(("end",))
        self.inner.end_grasp()


def test_a_pick_opens_and_closes_one_grasp_session_even_when_cancelled() -> None:
    """begin_grasp before the pick program's estimates; end_grasp when it finishes and when it
    is cancelled mid-way (the program is closed, its finally runs)."""
    from pgswarm.core.status import Status
    from pgswarm.scenario import load_scenario
    from pgswarm.sim.twin_world import TwinWorld

    layout = load_scenario("brick_layering").layout("physical")
    world = TwinWorld(layout, robots=1, bricks={"red": 1}, seed=0)
    skills = world.robot("r0")
    x, y, h = world.pose_of("r0")
    world.set_brick(0, x + 0.26 * math.cos(h), y + 0.26 * math.sin(h), h)
    bricks = _RecordingBricks(skills.bricks)
    skills.bricks = bricks
    for _ in range(5):
        assert skills.pick(0) is Status.RUNNING
        world.step()
    assert bricks.calls[1] == ("begin", 0)  # after the feasibility check's estimate
    assert ("end",) not in bricks.calls
    skills.halt()  # cancelled
    assert bricks.calls[-1] == ("end",)
    bricks.calls.clear()
    while (status := skills.pick(0)) is Status.RUNNING:
        world.step()
    assert status is Status.SUCCESS
    begins = [i for i, c in enumerate(bricks.calls) if c[0] == "begin"]
    estimates = [i for i, c in enumerate(bricks.calls) if c[0] == "estimate"]
    assert len(begins) == 1 and bricks.calls.count(("end",)) == 1
    assert estimates[0] < begins[0] < estimates[1]  # the check, then the program's
    assert bricks.calls[-1] == ("end",)
    skills.halt()  # nothing in progress: no second end
    assert bricks.calls.count(("end",)) == 1


class _SeenBricks:
    """A brick source that reports the bricks the test sets (world poses), nothing else."""

    def __init__(self, inner: object):
        self.inner = inner
        self.seen: list[tuple[str, float, float]] = []

    def __getattr__(self, name: str) -> object:
        return getattr(self.inner, name)

    def observe(self) -> list[object]:
        from pgswarm.core.bricks import BrickObservation

        return [
            BrickObservation(i, c, x, y, 0.0096, BrickEstimate(0.0, 0.0, 0.0096, 0.0))
            for i, (c, x, y) in enumerate(self.seen)
        ]


def test_the_held_brick_is_neither_seen_nor_occupying_a_slot() -> None:
    """While holding a brick, a brick seen at the tool point (from the arm's joint angles and
    the pose estimate) is the held one: not reported and not occupying the slot it is lowered
    over; a brick in the next slot still occupies it, and without a held brick so does the
    first. The tool point is checked against the model's own ee_gripper site (truth
    perception: the pose estimate is exact)."""
    import mujoco

    from pgswarm.core.skills import SLOT_FREE, SLOT_OCCUPIED
    from pgswarm.scenario import load_scenario
    from pgswarm.sim.twin_world import TwinWorld

    layout = load_scenario("brick_layering").layout("physical")
    world = TwinWorld(layout, robots=1, bricks={"white": 1}, seed=0, perception="truth")
    skills = world.robot("r0")
    model, data = world.scene.model, world.scene.data
    site = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "r0/ee_gripper")
    assert skills._held_at() is None  # holding nothing
    skills._held = "white"
    held = skills._held_at()
    assert held == pytest.approx(tuple(data.site_xpos[site][:2]), abs=1e-6)
    # Believe the robot is where its tool point lies over slot 1 of area4.
    slots = layout.areas["area4"].slots()
    x, y, h = skills.pose()
    dx, dy = float(slots[1][0]) - held[0], float(slots[1][1]) - held[1]
    skills.pose = lambda: (x + dx, y + dy, h)  # type: ignore[method-assign]
    source = _SeenBricks(skills.bricks)
    skills.bricks = source  # type: ignore[assignment]
    source.seen = [("white", float(sx), float(sy)) for sx, sy in slots[1:3]]
    states = skills.slot_states("area4")
    assert states[1] == SLOT_FREE and states[2] == SLOT_OCCUPIED
    assert 0 not in {b.handle for b in skills.visible_bricks()}
    skills._held = None
    assert skills.slot_states("area4")[1] == SLOT_OCCUPIED


def test_a_row_is_counted_only_when_it_is_seen_whole() -> None:
    """row_view counts the bricks lying in a row by colour (one a little off the row's end
    counts, one the robot let fall there too; one beyond the row's apron or in the row behind
    does not) from a pose 0.55 m in front of it facing it; it gives None when a slot leaves
    the field of view, when the row is out of occupancy range, and when a neighbour stands in
    the line of sight."""
    from pgswarm.scenario import load_scenario
    from pgswarm.sim.twin_world import TwinWorld

    layout = load_scenario("brick_layering").layout("physical")
    world = TwinWorld(layout, robots=1, bricks={"white": 1}, seed=0, perception="truth")
    skills = world.robot("r0")
    area3, area2 = layout.areas["area3"], layout.areas["area2"]
    slots = area3.slots()
    cx, cy = (float(v) for v in area3.center)
    pose = [cx, cy - 0.55, math.pi / 2]
    skills.pose = lambda: tuple(pose)  # type: ignore[method-assign,assignment,return-value]
    source = _SeenBricks(skills.bricks)
    skills.bricks = source  # type: ignore[assignment]
    source.seen = [("green", float(x), float(y)) for x, y in slots[:2]]
    source.seen += [("green", float(area3.high[0]) + 0.02, cy)]  # a little off the row's end
    source.seen += [("green", float(area3.high[0]) + 0.08, cy)]  # on the floor beside it
    source.seen += [("yellow", float(slots[3][0]), float(area2.center[1]))]  # the row behind
    skills._uncounted.add(0)  # one the robot let fall off a row lies there all the same
    assert skills.row_view("area3") == {"green": 3}
    assert skills.row_view("area2") == {"yellow": 1}
    pose[2] = math.pi / 2 + math.radians(30)  # the row's far end leaves the view
    assert skills.row_view("area3") is None
    pose[1], pose[2] = cy - 1.2, math.pi / 2  # too far to count
    assert skills.row_view("area3") is None
    pose[1] = cy - 0.55
    skills.neighbours.update("r9", cx + 0.05, cy - 0.3, skills.robot.time())
    assert skills.row_view("area3") is None
    skills.neighbours.update("r9", cx + 0.8, cy - 0.3, skills.robot.time())  # beside, clear
    assert skills.row_view("area3") == {"green": 3}
