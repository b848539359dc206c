"""Robots that join a running twin: the garage, the entry gate, driving in, going back, churn."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from pgswarm.core.skills import Status
from pgswarm.errors import ConfigError
from pgswarm.runner import RunOptions, build, loop, summarise
from pgswarm.scenario import load_scenario
from pgswarm.sim.scene import build_scene
from pgswarm.sim.twin_world import EntryConfig, TwinWorld


@pytest.fixture(scope="module")
def layout():
    return load_scenario("brick_layering").layout("physical")


def _touching(scene, body_names: set[str]) -> set[str]:
    """Names of the geoms (floor excluded) in contact with the root bodies ``body_names``."""
    model, data = scene.model, scene.data
    roots = {scene.robots[n].body for n in body_names}
    root = model.body_rootid
    out = set()
    for k in range(data.ncon):
        c = data.contact[k]
        g1, g2 = int(c.geom1), int(c.geom2)
        in1 = int(root[model.geom_bodyid[g1]]) in roots
        in2 = int(root[model.geom_bodyid[g2]]) in roots
        if in1 == in2:
            continue
        other = g2 if in1 else g1
        name = model.geom(other).name
        if name != "floor":
            out.add(name or f"geom {other} of body {model.body(model.geom_bodyid[other]).name}")
    return out


def _wall_geoms(model) -> set[str]:
    return {
        model.geom(g).name
        for g in range(model.ngeom)
        if model.geom(g).name.startswith("wall_") or model.geom(g).name == "gate"
    }


def test_spares_stand_in_the_garage_and_step_a_second_of_noisy_control_quietly(layout) -> None:
    """Spares stand outside the east wall (which has a gate only when there are spares),
    clear of each other, and a second of noisy wheel and arm control on them raises no
    warning and touches no wall, brick or robot."""
    plain = build_scene(layout, 2, {"red": 2}, seed=0)
    assert mujoco.mj_name2id(plain.model, mujoco.mjtObj.mjOBJ_BODY, "gate") < 0
    assert plain.garage is None and plain.spares == ()
    scene = build_scene(layout, 2, {"red": 4, "white": 4}, seed=0, spares=3)
    garage = scene.garage
    assert garage is not None and scene.spares == ("r2", "r3", "r4")
    assert len(garage.slots) == 2 + 3 + 1
    poses = np.array([scene.robot_pose(n) for n in scene.spares])
    assert np.all(poses[:, 0] - garage.radius > layout.arena[0] / 2 + 0.02)  # outside the wall
    gaps = np.hypot(*(poses[:, None, :2] - poses[None, :, :2]).transpose(2, 0, 1))
    assert np.min(gaps[np.triu_indices(3, 1)]) >= 2 * garage.radius + 0.1
    gy, width = garage.gate
    assert layout.field.high[1] < gy < min(a.low[1] for a in layout.areas.values())
    assert width >= 2 * garage.radius + 0.1
    assert {"wall_east", "wall_east_north", "gate"} <= _wall_geoms(scene.model)
    model = scene.model
    south, north, gate = (model.geom(n) for n in ("wall_east", "wall_east_north", "gate"))
    assert south.pos[1] + south.size[1] == pytest.approx(gy - width / 2)  # the gap's edges
    assert north.pos[1] - north.size[1] == pytest.approx(gy + width / 2)
    mujoco.mj_forward(model, scene.data)
    assert scene.data.geom_xpos[gate.id][1] == pytest.approx(gy)
    assert gate.size[1] == pytest.approx(width / 2, abs=2e-3) and scene.gate_depth == 0.0
    rng = np.random.default_rng(7)
    ids = [a for n in scene.spares for a in scene.robots[n].actuators.values()]
    wheels = [
        scene.robots[n].actuators[w] for n in scene.spares for w in ("left_wheel", "right_wheel")
    ]
    low, high = scene.model.actuator_ctrlrange[ids].T
    for _ in range(20):  # 1 s in 50 ms control periods
        scene.data.ctrl[ids] = rng.uniform(low, high)
        scene.data.ctrl[wheels] = rng.uniform(-3.0, 3.0, len(wheels))
        scene.step(25)
        assert not _touching(scene, set(scene.spares))
    assert not scene.warnings()


def _quiet_world(layout, spares: int = 1, **kwargs) -> TwinWorld:
    """Two robots at rest in the field's south-west, away from the gate, and two bricks."""
    world = TwinWorld(
        layout, robots=2, bricks={"red": 2}, seed=0, perception="truth", spares=spares, **kwargs
    )
    world.set_pose("r0", -0.8, -0.6, 0.0)
    world.set_pose("r1", -0.3, -0.6, 0.0)
    world.set_brick(0, -0.6, -0.2)
    world.set_brick(1, 0.2, -0.4)
    return world


def _step_until_entered(world: TwinWorld, name: str, budget: float) -> list[set[str]]:
    """Step (the others halted) until ``name`` has entered; returns the non-floor geoms the
    entering robot touched, per tick."""
    touched = []
    while name in world.entering and world.time < budget:
        for other in world.robot_ids:
            if other not in world.entering:
                world.robot(other).halt()
        world.step()
        touched.append(_touching(world.scene, {world.robots[name].name}))
    return touched


def test_a_spare_drives_in_through_the_gate_goes_back_when_removed_and_joins_again(
    layout,
) -> None:
    """add_robot: the spare enters by its own drive (never touching a wall or the gate), stops
    inside the east wall, gets skills that drive it; removed, an operator carries it back to a
    garage slot with its arm folded; it joins again under a fresh id. No brick moves."""
    world = _quiet_world(layout)
    bricks = [world.scene.brick_pose(n).copy() for n in world._brick_names]
    walls = _wall_geoms(world.scene.model)
    assert world.can_add_robots and world.robot_ids == ["r0", "r1"]
    new = world.add_robot()
    assert new == "r2" and world.robot_ids == ["r0", "r1", "r2"] and new in world.entering
    assert not world.can_add_robots
    start = world.pose_of(new)
    touched = _step_until_entered(world, new, budget=30.0)
    assert new not in world.entering, f"{new} did not enter within 30 s"
    assert not set().union(*touched) & walls
    x, y, _ = world.pose_of(new)
    assert -layout.arena[0] / 2 < x < layout.arena[0] / 2 - 0.178
    assert math.dist((x, y), world.scene.garage.threshold) < 0.06
    assert start[0] > layout.arena[0] / 2  # it came from outside
    record = world.joins[-1]
    assert record["id"] == new and record["robot"] == "r2" and record["entered"] == world.tick - 1
    kinds = [a["act"] for a in world.acts]
    assert kinds == ["gate opens", "gate closes"], world.acts
    skills = world.robot(new)
    goal = (x - 0.6, y - 0.5)  # out of the way in
    status = Status.RUNNING
    while status is not Status.SUCCESS and world.time < 50.0:
        status = skills.drive_to(*goal, 0.05)
        world.step()
    assert status is Status.SUCCESS, f"{new} did not drive inside the arena to {goal}"
    assert world.scene.gate_depth == 0.0  # closed again behind it

    world.remove_robot("r0")
    assert world.robot_ids == ["r1", "r2"] and world.spares == ["r0"] and world.can_add_robots
    parked = world.scene.robot_pose("r0")
    assert parked[0] > layout.arena[0] / 2 + 0.2  # in the garage
    assert world.acts[-1]["act"].startswith("operator carries it to the garage slot")
    again = world.add_robot()
    assert again == "r3" and world.robots[again].name == "r0"  # a fresh id for the same body
    touched = _step_until_entered(world, again, budget=world.time + 30.0)
    assert again not in world.entering
    assert not set().union(*touched) & walls
    for before, name in zip(bricks, world._brick_names, strict=True):
        assert np.allclose(world.scene.brick_pose(name)[:2], before[:2], atol=1e-4), name
    assert not world.scene.warnings()


def test_a_brick_in_the_way_waits_then_is_cleared_by_a_logged_operator_act(layout) -> None:
    world = _quiet_world(layout, entry=EntryConfig(brick_patience=2.0))
    tx, ty = world.scene.garage.threshold
    world.set_brick(0, tx - 0.05, ty)
    new = world.add_robot()
    _step_until_entered(world, new, budget=40.0)
    assert new not in world.entering
    cleared = [a for a in world.acts if a["act"].startswith("operator clears the entry")]
    assert [a["brick"] for a in cleared] == [world._brick_names[0]]
    assert cleared[0]["tick"] * world.dt >= 2.0
    moved = world.scene.brick_pose(world._brick_names[0])
    assert bool(layout.field.contains(moved[:2]))
    assert not world.scene.warnings()


def _run(events: tuple[str, ...], max_ticks: int, agents: int = 2, seed: int = 0):
    opts = RunOptions(
        "brick_layering",
        world="twin",
        layout="physical",
        agents=agents,
        bricks_per_area=1,
        perception="truth",
        events=events,
        max_ticks=max_ticks,
        seed=seed,
    )
    built = build(opts)
    outcome, ticks = loop(built)
    return built, summarise(built, outcome, ticks)


def test_agents_plus_one_joins_drives_in_then_its_executive_starts_and_repeats_by_seed() -> None:
    """agents+1@tick20: the spare becomes agent r2 at tick 20, drives in, and only then does its
    executive run (its first log entry is after it entered); it then moves inside the arena.
    The same seed gives the same joins at the same ticks and the same poses."""
    built, result = _run(("agents+1@tick20",), max_ticks=700)
    joined = result.events[0]
    assert joined["kind"] == "agents" and joined["tick"] == 20
    assert [j["id"] for j in joined["joined"]] == ["r2"] and joined["agents"] == 3
    entered = [e for e in result.events if e["kind"] == "entered"]
    assert [e["id"] for e in entered] == ["r2"]
    tick = entered[0]["tick"]
    assert 20 < tick < 20 + 30 / result.dt  # in at most 30 s
    world = built.world
    assert abs(entered[0]["at"][0]) < world.layout.arena[0] / 2
    first = min(e["tick"] for e in result.log if e["agent"] == "r2")
    assert first >= tick  # the executive started once inside
    assert math.dist(world.positions()["r2"], entered[0]["at"]) > 0.05  # then it moved
    assert not world.scene.warnings()

    again, second = _run(("agents+1@tick20",), max_ticks=700)
    assert second.events == result.events and second.ticks == result.ticks
    assert again.world.positions() == world.positions()
    assert np.array_equal(again.world.scene.data.qpos, world.scene.data.qpos)


def test_churn_walks_the_count_within_its_bounds_with_robots_going_and_coming_back() -> None:
    """churn:100:1-3 with 2 robots over 45 s: the count stays in 1..3, removed robots go back
    to the garage and join again under fresh ids; the scene holds 3 robots in all."""
    built, result = _run(("churn:100:1-3",), max_ticks=900)
    world = built.world
    assert len(world.scene.robots) == 3  # max(start, HI) robots whatever the events do
    churns = [e for e in result.events if e["kind"] == "churn"]
    assert [e["tick"] for e in churns] == list(range(100, 900, 100))
    counts = [e["agents"] for e in churns]
    assert all(1 <= n <= 3 for n in counts) and len(set(counts)) > 1
    joined = [j["id"] for e in churns for j in e.get("joined", [])]
    removed = [r for e in churns for r in e.get("removed", [])]
    assert joined and removed and "refused" not in str(churns)
    assert len(set(joined)) == len(joined) and not set(joined) & {"r0", "r1"}  # fresh ids
    assert [r["agents"] for r in result.periods][1:] == counts
    in_run = set(world.robot_ids)
    assert in_run == set(built.swarm.agents)
    bodies = {world.robots[n].name for n in in_run} | set(world.spares)
    assert bodies == {"r0", "r1", "r2"}  # every robot is in the run or in the garage
    assert not world.scene.warnings()


def test_bad_join_requests_name_the_key_and_the_valid_range() -> None:
    with pytest.raises(ConfigError, match=r"--events.*the twin holds at most 17 robots"):
        build(
            RunOptions(
                "brick_layering",
                world="twin",
                layout="large",
                agents=1,
                events=("churn:100:1-20",),
                max_ticks=10_000,
            )
        )
    with pytest.raises(ConfigError, match=r"--events.*11 robots do not fit the field"):
        build(
            RunOptions(
                "brick_layering",
                world="twin",
                layout="physical",
                agents=2,
                events=("churn:100:1-11",),
                max_ticks=10_000,
            )
        )


@pytest.mark.slow
def test_with_camera_perception_a_joiner_drives_in_by_odometry_then_the_tags_fix_its_pose(
    layout,
) -> None:
    """Camera perception: no tag is in view outside the arena, so the joiner drives in on its
    wheel odometry from the known slot; inside, its camera filter converges on the tags (about
    30 s wall)."""
    world = TwinWorld(layout, robots=1, bricks={"red": 1}, seed=0, perception="camera", spares=1)
    world.set_pose("r0", -0.8, -0.6, 0.0)
    world.set_brick(0, -0.5, -0.3)
    new = world.add_robot()
    _step_until_entered(world, new, budget=40.0)
    assert new not in world.entering
    assert math.dist(world.pose_of(new)[:2], world.scene.garage.threshold) < 0.08
    skills = world.robot(new)
    x, y, _ = world.pose_of(new)
    for _ in range(200):
        world.robot("r0").halt()
        skills.drive_to(x - 0.5, y - 0.4, 0.05)
        world.step()
    assert math.dist(world.pose_of(new)[:2], skills.pose()[:2]) < 0.03
    assert not world.scene.warnings()
