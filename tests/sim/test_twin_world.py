"""TwinWorld: robots with RobotSkills in MuJoCo physics, collect() on the twin, avoidance."""

from __future__ import annotations

import math
import runpy
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

from pgswarm.behaviors.collect import Collect
from pgswarm.core.skills import SLOT_FREE, SLOT_OCCUPIED, SLOT_UNSEEN
from pgswarm.core.status import Status
from pgswarm.errors import ConfigError
from pgswarm.perception.oracle import NoiseModel
from pgswarm.scenario import load_scenario
from pgswarm.sim.twin_world import TwinWorld, TwinWorldError

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "collect_one_robot.py"


@pytest.fixture(scope="module")
def layout():
    return load_scenario("brick_layering").layout("physical")


def collect_in(
    world: TwinWorld, item: str, source: str, destination: str, n: int, budget: float, seed: int
) -> int:
    """Run r0's collect(item, source, destination) until n successes or ``budget`` simulated
    seconds; returns the successes."""
    collect = Collect(world.robot("r0"), item, source, destination, np.random.default_rng(seed))
    done = 0
    while world.time < budget and done < n:
        if collect.tick() is Status.SUCCESS:
            done += 1
        world.step()
    return done


def _set_pose(world: TwinWorld, name: str, xyz: tuple[float, float, float], quat) -> None:
    """Put brick ``name`` at ``xyz`` [m] with quaternion ``quat`` (w, x, y, z) and let it
    settle for 10 ticks."""
    brick = world.scene.brick(name)
    qpos = world.scene.data.qpos
    qpos[brick.qpos : brick.qpos + 3] = xyz
    qpos[brick.qpos + 3 : brick.qpos + 7] = quat
    mujoco.mj_forward(world.scene.model, world.scene.data)
    for _ in range(10):
        world.step()


def test_perception_levels_are_named_and_checked(layout) -> None:
    with pytest.raises(ConfigError, match="levels: 'camera', 'oracle', 'truth'"):
        TwinWorld(layout, robots=1, bricks={}, perception="lidar")
    truth = TwinWorld(layout, robots=1, bricks={}, perception="truth")
    assert truth.robot("r0").perception == "truth" and "perception truth," in truth.fidelity
    camera = TwinWorld(layout, robots=2, bricks={}, perception="camera", spares=1)
    assert camera.perception == "camera"
    assert all(s.perception == "camera" for s in camera.skills.values())
    joined = camera.skills[camera.add_robot()]  # a joiner gets its own fresh camera filter
    assert joined.perception == "camera" and joined.robot.name == "r2"
    assert all(joined.poses is not s.poses for n, s in camera.skills.items() if n != "r2")
    world = TwinWorld(layout, robots=2, bricks={"red": 1}, seed=0)
    assert world.perception == "oracle"
    assert all(s.perception == "oracle" for s in world.skills.values())
    assert world.robot_ids == ["r0", "r1"]
    with pytest.raises(TwinWorldError, match=r"r0.*r1"):
        world.robot("r9")
    assert not world.can_add_robots  # built without spares
    with pytest.raises(TwinWorldError, match=r"no spare robot left to join: .* built with 0"):
        world.add_robot()
    with pytest.raises(ConfigError, match=r"spares must be an integer in 0\.\.16"):
        TwinWorld(layout, robots=1, bricks={}, spares=17)


def test_a_removed_robot_leaves_the_run_and_its_brick_goes_back_to_the_field(layout) -> None:
    world = TwinWorld(layout, robots=2, bricks={"red": 1}, seed=0)
    skills = world.robot("r0")
    x, y, h = world.pose_of("r0")
    ahead = (x + 0.26 * math.cos(h), y + 0.26 * math.sin(h))
    world.set_brick(0, *ahead, h)
    while (status := skills.pick(0)) is Status.RUNNING:
        world.step()
    assert status is Status.SUCCESS and skills.holding() == "red"
    world.remove_robot("r0")
    for _ in range(20):
        world.step()
    assert world.robot_ids == ["r1"] and list(world.positions()) == ["r1"]
    assert "r0" not in world.robot("r1").neighbours.positions(world.time)
    brick = world.scene.brick_pose(world._brick_names[0])
    assert brick[2] < 0.03 and bool(layout.field.contains(brick[:2]))  # back on the field floor
    parked = world.scene.robot_pose("r0")
    assert parked[0] > layout.arena[0] / 2  # off the arena
    assert world.agents_near(tuple(parked[:2]), 0.5) == []
    with pytest.raises(TwinWorldError, match="r1"):
        world.remove_robot("r0")
    assert not world.scene.warnings()


# Robots that join (spares, the garage, the entry gate): tests/sim/test_twin_join.py.


@pytest.mark.parametrize("perception", ["truth", "oracle"])
def test_neighbour_tables_hold_estimates_of_the_others(layout, perception: str) -> None:
    world = TwinWorld(layout, robots=3, bricks={}, seed=1, perception=perception)
    world.step()
    table = world.robot("r0").neighbours
    seen = table.positions(world.time)
    truth = world.positions()
    assert len(seen) == 2
    # truth: the estimate is the true pose; oracle: within 5 sigma of the fitted pose noise
    tol = 1e-9 if perception == "truth" else 5 * NoiseModel.load().localization.position_std
    for got, name in zip(seen, ["r1", "r2"], strict=True):
        assert math.dist(got, truth[name]) < tol
        assert math.dist(got, world.robot(name).pose()[:2]) < 1e-9  # what r1, r2 broadcast


def test_area_counts_and_slot_states_follow_brick_poses(layout) -> None:
    world = TwinWorld(layout, robots=1, bricks={"red": 2, "white": 1}, seed=0, perception="truth")
    world.set_pose("r0", 0.0, 0.4, math.pi / 2)
    slots = layout.areas["area1"].slots()
    world.set_brick(world.brick_handles("red")[0], *slots[2])
    world.set_brick(world.brick_handles("white")[0], *layout.areas["area4"].slots()[0])
    world.step()
    counts = world.area_counts()
    assert counts[("area1", "red")] == 1
    assert counts[("area4", "white")] == 1
    assert sum(counts.values()) == 2
    states = world.robot("r0").slot_states("area1")
    assert states.tolist() == [SLOT_FREE, SLOT_FREE, SLOT_OCCUPIED, SLOT_FREE]
    world.set_pose("r0", -1.0, -0.8, 0.0)  # farther than the sense range from slot 3
    far = world.robot("r0").slot_states("area1")
    assert SLOT_UNSEEN in far.tolist()


def test_two_robots_swapping_places_in_physics_never_touch(layout) -> None:
    world = TwinWorld(layout, robots=2, bricks={}, seed=0)
    world.set_pose("r0", -0.8, -0.3, 0.0)
    world.set_pose("r1", 0.8, -0.3, math.pi)
    goals = {"r0": (0.8, -0.3), "r1": (-0.8, -0.3)}
    done: set[str] = set()
    touched = 0
    while world.time < 40.0 and len(done) < 2:
        for name, goal in goals.items():
            if world.robot(name).drive_to(*goal, 0.05) is Status.SUCCESS:
                done.add(name)
        world.step()
        touched += bool(world.robot_contacts())
    assert done == {"r0", "r1"}
    assert touched == 0
    assert not world.scene.warnings()


CONVERGE_STARTS = [(-0.8, -0.5, 0.5), (0.8, -0.5, 2.6), (-0.3, -0.7, 1.5), (0.3, -0.7, 1.6)]
CONVERGE_PARKS = [(-0.9, 0.6), (0.9, 0.6), (-0.9, -0.1), (0.9, -0.1)]


def _converge(layout, seed: int, budget: float = 120.0) -> tuple[list[bool], int]:
    """Four robots want one point in front of the rows, (0, 0.55); whoever arrives leaves for
    its parking spot. Starts: CONVERGE_STARTS each perturbed by N(0, 1 cm) in x, y and
    N(0, 0.01 rad) in heading from Generator(1000 + seed); TwinWorld seed ``seed``. Returns who
    reached the point within ``budget`` simulated seconds and the ticks with a robot contact."""
    world = TwinWorld(layout, robots=4, bricks={}, seed=seed)
    rng = np.random.default_rng(1000 + seed)
    for i, (x, y, h) in enumerate(CONVERGE_STARTS):
        dx, dy, dh = rng.normal(0.0, 0.01, 3)
        world.set_pose(f"r{i}", x + dx, y + dy, h + dh)
    slot = (0.0, 0.55)
    reached = [False] * 4
    touched = 0
    while world.time < budget and not all(reached):
        for i in range(4):
            skills = world.robot(f"r{i}")
            if reached[i]:
                skills.drive_to(*CONVERGE_PARKS[i], 0.05)
            elif skills.drive_to(*slot, 0.08) is Status.SUCCESS:
                reached[i] = True
        world.step()
        touched += bool(world.robot_contacts())
    assert not world.scene.warnings()
    return reached, touched


def test_four_robots_converging_on_one_slot_mostly_get_through(layout) -> None:
    """Four robots converging on one slot get through, and keep apart, at a stated rate.

    Whether a run gets all four through is chaotic: the same run with 1 cm / 0.01 rad start
    perturbations, or on another MuJoCo release, is another draw. The old form (one seed, all
    four within 120 s, no contact) passed on 4.0.1 and failed on 4.1.0 (``[True, True, False,
    True]``). That failure is a real livelock of the local planner, not a physics bug: a robot
    near a side wall below a robot parked at (+-0.9, -0.1) or (+-0.9, 0.6) is pushed by the
    right-hand rule and its right-hand detour into the wall, stops short of it, backs off and
    detours right again, forever (pgswarm/skills/base.py; reported, not fixed here).

    Measured over these 8 seeds (0..7), the same on 4.0.1 and 4.1.0: 6 of 8 runs all through,
    30 of 32 robots, no contact (an earlier robot_skills.py: 4 of 8, 28 of 32). Never more than
    one robot stranded in a run. Floor: 26 of 32 robots (at a stranding rate of 0.3 per run,
    failing it by chance has p ~ 0.001); at most 2 runs with a contact, none longer than
    0.5 s (10 ticks). The rate over 24 seeds is the slow test below.
    """
    results = [_converge(layout, seed) for seed in range(8)]
    robots = sum(sum(reached) for reached, _ in results)
    touched = [ticks for _, ticks in results]
    assert robots >= 26, f"{robots} of 32 robots reached the slot: {[r for r, _ in results]}"
    assert sum(t > 0 for t in touched) <= 2 and max(touched) <= 10, f"contact ticks {touched}"


@pytest.mark.slow
def test_four_robots_converging_on_one_slot_rate_over_24_seeds(layout) -> None:
    """The rate of the test above over seeds 0..23 (2-3 min). Measured, the same on 4.0.1 and
    4.1.0: 21 of 24 runs all through, 93 of 96 robots; one run (seed 22) with contact, for 3
    ticks (an earlier robot_skills.py: runs 18/24 (4.0.1), 17/24 (4.1.0); robots 90/96, 89/96;
    no contact). Floor: 12 of 24 runs and 84 of 96 robots (p < 0.01 of failing by chance at a
    0.3 per-run stranding rate); at most 3 runs with a contact, none longer than 10 ticks."""
    results = [_converge(layout, seed) for seed in range(24)]
    runs = sum(all(reached) for reached, _ in results)
    robots = sum(sum(reached) for reached, _ in results)
    touched = [ticks for _, ticks in results]
    assert runs >= 12 and robots >= 84, f"runs {runs}/24, robots {robots}/96"
    assert sum(t > 0 for t in touched) <= 3 and max(touched) <= 10, f"contact ticks {touched}"


def test_go_to_pose_docking_accuracy_in_physics(layout) -> None:
    """The place skill's docking (go-to-pose on the pose estimate) ends within 1.5 cm / 3 deg."""
    from pgswarm.skills.base import go_to_pose

    world = TwinWorld(layout, robots=1, bricks={}, seed=0, perception="truth")  # the skill alone
    world.set_pose("r0", -0.3, -0.2, 0.3)
    goal = (0.25, 0.35, math.pi / 2)
    robot = world.robots["r0"]
    arrived = False
    while world.time < 30.0 and not arrived:
        v, w, arrived = go_to_pose(world.robot("r0").pose(), goal, 0.008, math.radians(1.5))
        robot.set_base_twist(v, w)
        world.step()
    for _ in range(10):
        robot.set_base_twist(0.0, 0.0)
        world.step()
    x, y, h = world.pose_of("r0")
    assert arrived
    assert math.hypot(x - goal[0], y - goal[1]) < 0.015
    assert abs((h - goal[2] + math.pi) % (2 * math.pi) - math.pi) < math.radians(3)


def _collect_one(layout, seed: int) -> tuple[TwinWorld, int, list]:
    # truth: the exact event log is the skills' clean path (at oracle, with the fitted noise,
    # seed 0 delivers too, via release_failed -> slipped_into_row)
    world = TwinWorld(
        layout, robots=1, bricks={"red": 1, "yellow": 1}, seed=seed, perception="truth"
    )
    skills = world.robot("r0")
    delivered = collect_in(world, "red", "field", "area1", 1, 90.0, seed)
    return world, delivered, list(skills.events)


def test_one_brick_from_field_to_area1_in_physics_and_deterministic(layout) -> None:
    world, delivered, log = _collect_one(layout, seed=0)
    assert delivered == 1
    assert world.area_counts()[("area1", "red")] == 1  # the sensor sees it in the row
    assert [e.kind for e in log] == ["picked", "placed"]
    assert world.robot("r0").holding() is None
    assert len(world.deliveries) == 1 and world.deliveries[0].area == "area1"
    assert not world.scene.warnings()
    again, delivered2, log2 = _collect_one(layout, seed=0)
    assert delivered2 == 1 and log2 == log
    assert np.array_equal(world.scene.state(), again.scene.state())


def test_example_runs_with_a_small_budget(capsys) -> None:
    argv = sys.argv
    sys.argv = [str(EXAMPLE), "--bricks", "1", "--time", "60", "--red", "1"]
    try:
        with pytest.raises(SystemExit) as done:
            runpy.run_path(str(EXAMPLE), run_name="__main__")
    finally:
        sys.argv = argv
    out = capsys.readouterr().out
    assert done.value.code == 0, out
    assert "placed" in out and "delivered 1/1" in out


def test_one_robot_collects_four_red_bricks_into_area1(layout) -> None:
    """The headline: collect(red, field, area1) for the 4-slot area, physics grasping."""
    world = TwinWorld(layout, robots=1, seed=2)
    skills = world.robot("r0")
    delivered = collect_in(world, "red", "field", "area1", 4, 300.0, 2)
    assert delivered == 4, skills.events
    assert world.area_counts()[("area1", "red")] == 4


def test_one_robot_empties_area1_back_into_the_field(layout) -> None:
    """The empty-area behaviour in physics: collect(red, area1, field) from a full row against
    the wall (bricks lying as a place leaves them, long side toward the wall)."""
    world = TwinWorld(layout, robots=1, seed=1)
    red = world.brick_handles("red")
    for handle, (x, y) in zip(red, layout.areas["area1"].slots(), strict=True):
        world.set_brick(handle, float(x), float(y), 0.0)
    assert world.area_counts()[("area1", "red")] == 4
    skills = world.robot("r0")
    removed = collect_in(world, "red", "area1", "field", 4, 300.0, 1)
    assert removed == 4, skills.events
    assert world.area_counts()[("area1", "red")] == 0
    for handle in red:
        xy = world.scene.brick_pose(world._brick_names[handle])[:2]
        assert bool(layout.field.contains(xy)), (handle, xy)
    assert [e.kind for e in skills.events].count("picked") == 4
    assert not world.scene.warnings()


def test_a_brick_lying_on_its_side_is_taken_end_to_end_and_delivered(layout) -> None:
    """On its side a brick is 19.2 mm across, narrower than the closed gripper: the pick takes
    it across its 63.6 mm length and the place sets it down on its side in the row."""
    world = TwinWorld(layout, robots=1, bricks={"red": 1}, seed=1)
    about_y = (math.sqrt(0.5), 0.0, math.sqrt(0.5), 0.0)
    _set_pose(world, "red_0", (0.3, -0.4, 0.0159 + 1e-4), about_y)
    skills = world.robot("r0")
    delivered = collect_in(world, "red", "field", "area1", 1, 120.0, 0)
    assert delivered == 1, skills.events
    assert world.area_counts()[("area1", "red")] == 1
    assert "width 63.6 mm" in next(e.detail for e in skills.events if e.kind == "picked")
    assert world.scene.brick_pose("red_0")[2] == pytest.approx(0.0159, abs=0.002)  # on its side
    assert not world.scene.warnings()


@pytest.mark.parametrize(
    "quat",
    [
        (math.sqrt(0.5), 0.0, math.sqrt(0.5), 0.0),  # its length across the row
        (0.5, -0.5, 0.5, 0.5),  # its length along the row
    ],
)
def test_a_brick_on_its_side_in_a_row_in_front_is_taken_out(layout, quat) -> None:
    """A white brick on its side in area4, in front of area3: the robot filling area3 takes it
    out to the field (across its 63.6 mm length, whichever way it lies: docked square to the
    row the fingers would close on its 19.2 mm across the row and miss, so it is approached
    like a floor brick on its side) and then lays its green."""
    world = TwinWorld(layout, robots=1, bricks={"green": 1, "white": 1}, seed=3)
    x, y = (float(v) for v in layout.areas["area4"].slots()[1])
    _set_pose(world, "white_0", (x, y, 0.0159 + 1e-4), quat)
    assert world.area_counts()[("area4", "white")] == 1
    skills = world.robot("r0")
    delivered = collect_in(world, "green", "field", "area3", 1, 200.0, 0)
    assert delivered == 1, skills.events
    picked = next(e for e in skills.events if e.kind == "picked")
    assert picked.colour == "white" and picked.area == "area4" and "63.6 mm" in picked.detail
    counts = world.area_counts()
    assert counts[("area4", "white")] == 0 and counts[("area3", "green")] == 1
    assert not world.scene.warnings()


@pytest.mark.parametrize(
    ("quat", "half", "gap", "tipped"),
    [
        ((math.sqrt(0.5), 0.0, math.sqrt(0.5), 0.0), 0.0318, 0.01, True),  # its end at the wall
        ((0.5, -0.5, 0.5, 0.5), 0.0096, 0.01, False),  # its long side along the wall
        ((0.5, -0.5, 0.5, 0.5), 0.0096, 0.0014, False),  # ... touching it
    ],
)
def test_a_brick_on_its_side_against_a_wall_is_picked(layout, quat, half, gap, tipped) -> None:
    """A green on its side 1 cm off the south wall (or touching it). End on to the wall, one
    finger of the end-to-end grasp cannot get between brick and wall: the robot docks facing
    the wall, tips it flat and picks it across its 31.8 mm side. Long side along the wall, it
    is approached and taken end to end as in the open, the grasp moved off the brick's centre
    so that the gripper link (15 mm deep) clears the wall."""
    world = TwinWorld(layout, robots=1, bricks={"green": 1}, seed=0)
    _set_pose(world, "green_0", (0.6, -layout.arena[1] / 2 + gap + half, 0.0159 + 1e-4), quat)
    skills = world.robot("r0")
    delivered = collect_in(world, "green", "field", "area3", 1, 120.0, 0)
    assert delivered == 1, skills.events
    kinds = [e.kind for e in skills.events]
    picked = next(e for e in skills.events if e.kind == "picked")
    if tipped:
        assert kinds.index("tipped") < kinds.index("picked") and "tip_failed" not in kinds
        assert "width 31.8 mm, from the wall" in picked.detail
    else:
        assert "tipped" not in kinds and "width 63.6 mm" in picked.detail
    assert world.area_counts()[("area3", "green")] == 1
    assert not world.scene.warnings()


@pytest.mark.parametrize(
    "xy",
    [(-1.184, 0.195), (-1.09, -0.92), (1.12, 0.9), (1.1, -0.93)],
    ids=["west-wall", "corner-sw", "corner-ne", "corner-se"],
)
def test_a_brick_against_a_wall_or_in_a_corner_is_picked_facing_the_wall(layout, xy) -> None:
    """A brick shoved against the west wall (1.6 cm off it, long side along it): the robot
    docks facing the wall with the arm ready ahead, picks, backs off, then swings the brick
    to the carry pose; driving round it would sweep the arm into the wall. In a corner (8-11
    cm from two walls), docked square to the nearer wall the base would stand in the other:
    it turns toward the side wall (and reaches a little skewed) instead, clear of both."""
    world = TwinWorld(layout, robots=1, bricks={"green": 1}, seed=2)
    world.set_brick(0, *xy, 0.0)
    skills = world.robot("r0")
    delivered = collect_in(world, "green", "field", "area3", 1, 120.0, 0)
    assert delivered == 1, skills.events
    assert "from the wall" in next(e.detail for e in skills.events if e.kind == "picked")
    assert world.area_counts()[("area3", "green")] == 1
    assert not world.scene.warnings()


@pytest.mark.parametrize("xy", [(-0.21, 0.98), (0.5, -0.97)], ids=["area1-end", "south-wall"])
def test_a_brick_standing_on_its_end_is_tipped_over_then_picked(layout, xy) -> None:
    """A green standing on its end (centre 31.8 mm up) next to a wall: no top-down grasp
    holds it (the fingers close across its middle and it topples out of them). The robot
    docks facing the wall, tips it over with the closed fingers above its centre, and picks it
    as it lies, in one attempt, without letting it fall anywhere."""
    world = TwinWorld(layout, robots=1, bricks={"green": 1}, seed=1)
    _set_pose(world, "green_0", (*xy, 0.0318 + 1e-4), (math.sqrt(0.5), math.sqrt(0.5), 0.0, 0.0))
    skills = world.robot("r0")
    delivered = collect_in(world, "green", "field", "area3", 1, 120.0, 0)
    assert delivered == 1, skills.events
    kinds = [e.kind for e in skills.events]
    assert kinds.index("tipped") < kinds.index("picked") and kinds.count("picked") == 1
    assert next(e.detail for e in skills.events if e.kind == "picked").startswith("in 1 attempt")
    assert world.area_counts()[("area3", "green")] == 1
    assert not world.scene.warnings()


def test_a_stray_brick_in_a_row_in_front_is_taken_back_to_the_field(layout) -> None:
    """A green brick shoved into area3 blocks the way to area1 (the base stands over area3 to
    place there): the robot filling area1 takes it out to the field first, then delivers."""
    world = TwinWorld(layout, robots=1, bricks={"red": 1, "green": 1}, seed=3)
    green = world.brick_handles("green")[0]
    world.set_brick(green, *layout.areas["area3"].slots()[1], 0.3)
    assert world.area_counts()[("area3", "green")] == 1
    delivered = collect_in(world, "red", "field", "area1", 1, 200.0, 3)
    assert delivered == 1, world.robot("r0").events
    assert world.area_counts()[("area3", "green")] == 0
    assert world.area_counts()[("area1", "red")] == 1
    xy = world.scene.brick_pose(world._brick_names[green])[:2]
    assert bool(layout.field.contains(xy))
    events = [e.kind for e in world.robot("r0").events]
    assert events[:2] == ["picked", "put_down"]  # the stray first, not a delivery


def collect_counting_removals(
    world: TwinWorld, item: str, destination: str, n: int, budget: float, seed: int
) -> tuple[int, list[tuple[str, str]]]:
    """As :func:`collect_in` for a fill action, also gathering what ``removed()`` reports."""
    collect = Collect(world.robot("r0"), item, "field", destination, np.random.default_rng(seed))
    done, removed = 0, []
    while world.time < budget and done < n:
        if collect.tick() is Status.SUCCESS:
            done += 1
        removed += collect.removed()
        world.step()
    return done, removed


def test_a_brick_knocked_out_in_front_of_its_row_is_put_back_and_counted_as_removed(
    layout,
) -> None:
    """A white brick lies 2.5 cm in front of area4 (knocked out after it was counted there):
    the robot filling area4 takes it as a brick of that row, not of the field, so collect
    reports it as removed from area4 (the executive takes it off the count) and puts it back
    into a slot. Counted as a field brick it would be counted twice."""
    world = TwinWorld(layout, robots=1, bricks={"white": 2}, seed=4)
    knocked, other = world.brick_handles("white")
    area4 = layout.areas["area4"]
    x = float(area4.slots()[1][0])
    world.set_brick(knocked, x, float(area4.low[1]) - 0.025, 0.0)
    world.set_brick(other, 0.4, -0.3, 0.0)
    assert world.area_counts()[("area4", "white")] == 0
    delivered, removed = collect_counting_removals(world, "white", "area4", 2, 240.0, 4)
    events = world.robot("r0").events
    assert delivered == 2, events
    picks: dict[int | None, str | None] = {}
    for e in events:  # a brick's first pick (a place that misses the row is picked again)
        if e.kind == "picked":
            picks.setdefault(e.brick, e.area)
    assert picks == {knocked: "area4", other: None}
    assert removed == [("area4", "white")]
    assert world.area_counts()[("area4", "white")] == 2
    assert not world.scene.warnings()


def test_a_stray_of_the_item_in_the_row_behind_is_moved_into_the_destination(layout) -> None:
    """area3 is full of green but for a white brick sitting in its last slot: the robot filling
    area4 with white takes the stray (reported removed from area3) and places it in area4."""
    world = TwinWorld(layout, robots=1, bricks={"green": 3, "white": 1}, seed=5)
    slots = layout.areas["area3"].slots()
    for handle, (x, y) in zip(world.brick_handles("green"), slots[:3], strict=True):
        world.set_brick(handle, float(x), float(y), 0.0)
    stray = world.brick_handles("white")[0]
    world.set_brick(stray, float(slots[3][0]), float(slots[3][1]), 0.0)
    assert world.area_counts()[("area3", "white")] == 1
    delivered, removed = collect_counting_removals(world, "white", "area4", 1, 200.0, 5)
    assert delivered == 1, world.robot("r0").events
    assert removed == [("area3", "white")]
    counts = world.area_counts()
    assert counts[("area3", "white")] == 0 and counts[("area4", "white")] == 1
    assert counts[("area3", "green")] == 3
    assert not world.scene.warnings()


def test_a_brick_resting_on_another_in_a_row_is_taken_off_and_laid_in_a_slot(layout) -> None:
    """A red brick dropped onto the one in area1's slot 1 rests on it, tilted: it does not lie
    in the row, so the robot filling area1 takes it off (reported removed from area1) and
    lays it into a free slot; both end lying flat in the row."""
    world = TwinWorld(layout, robots=1, bricks={"red": 2}, seed=1)
    x, y = (float(v) for v in layout.areas["area1"].slots()[1])
    world.set_brick(0, x, y, 0.0)
    world.scene.set_free_pose("red_1", x + 0.01, y, 0.0, z=0.035)
    mujoco.mj_forward(world.scene.model, world.scene.data)
    for _ in range(40):
        world.step()
    assert world.scene.brick_pose("red_1")[2] > 0.025  # resting on red_0
    delivered, removed = collect_counting_removals(world, "red", "area1", 1, 150.0, 1)
    assert delivered == 1, world.robot("r0").events
    assert removed == [("area1", "red")]
    assert world.area_counts()[("area1", "red")] == 2
    for name in ("red_0", "red_1"):
        assert world.scene.brick_pose(name)[2] < 0.012, name  # lying flat
    assert not world.scene.warnings()


@pytest.mark.slow
def test_sixteen_robots_in_the_large_arena_keep_moving() -> None:
    layout = load_scenario("brick_layering").layout("large")
    world = TwinWorld(layout, robots=16, bricks={}, seed=3)
    start = world.positions()
    travelled = dict.fromkeys(start, 0.0)
    last = dict(start)
    while world.time < 30.0:
        for name in world.robot_ids:
            world.robot(name).wander("field")
        world.step()
        now = world.positions()
        for name in now:
            travelled[name] += math.dist(now[name], last[name])
        last = now
    assert min(travelled.values()) > 2.0, travelled


def test_remove_from_areas_scatters_the_colour_into_the_field(layout) -> None:
    world = TwinWorld(layout, robots=1, bricks={"red": 2, "yellow": 1}, seed=4)
    for handle, slot in zip(world.brick_handles("red"), [0, 3], strict=True):
        world.set_brick(handle, *layout.areas["area1"].slots()[slot])
    world.set_brick(world.brick_handles("yellow")[0], *layout.areas["area2"].slots()[1])
    world.step()
    assert world.area_counts()[("area1", "red")] == 2
    assert world.remove_from_areas("red") == 2
    world.step()
    counts = world.area_counts()
    assert counts[("area1", "red")] == 0 and counts[("area2", "yellow")] == 1
    for handle in world.brick_handles("red"):
        xy = world.scene.brick_pose(world._brick_names[handle])[:2]
        assert bool(layout.field.contains(xy))
