"""The flat world: no overlap, speed limit, sensing, pick/place rules, adding/removing robots."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pgswarm.behaviors import SLOT_FREE, SLOT_OCCUPIED, SLOT_UNSEEN, Status
from pgswarm.errors import ConfigError
from pgswarm.flat import LOCOBOT_RADIUS, FlatConfig, FlatWorld, WorldError
from pgswarm.scenario import Area, Layout, Region, load_scenario


def tiny_layout(red: int = 2, green: int = 1, capacity: int = 3) -> Layout:
    """A 3 x 2 m arena: field in the south half, one area of ``capacity`` slots on the north wall."""
    return Layout(
        name="tiny",
        arena=(3.0, 2.0),
        wall_height=0.3,
        field=Region((0.0, -0.5), (2.8, 0.9)),
        areas={"area1": Area((0.0, 0.95), (0.6, 0.04), "area1", capacity)},
        area_order=("area1",),
        bricks={"red": red, "green": green},
        robots=1,
        tags=(),
        sensor=None,
    )


def pairwise_min(xy: np.ndarray) -> float:
    d = np.sqrt(((xy[:, None] - xy[None]) ** 2).sum(-1))
    np.fill_diagonal(d, np.inf)
    return float(d.min())


def test_crowd_never_overlaps_and_respects_speed_limit() -> None:
    layout = load_scenario("brick_layering").layout("large")
    world = FlatWorld(layout, seed=3)
    robots = [world.add_agent(f"r{i}") for i in range(40)]
    cfg = world.config
    # Everyone drives to one point near the rows: a jam that pushes robots against each other.
    prev = np.array([world.pose_of(f"r{i}")[:2] for i in range(40)])
    for t in range(250):
        for i, r in enumerate(robots):
            if i % 4 == 0:
                r.wander("field")
            else:
                r.drive_to(0.0, 3.9, tolerance=0.05)
        world.step()
        xy = np.array([world.pose_of(f"r{i}")[:2] for i in range(40)])
        assert pairwise_min(xy) >= 2 * LOCOBOT_RADIUS - 1e-9, f"overlap at tick {t}"
        step = np.sqrt(((xy - prev) ** 2).sum(-1))
        assert step.max() <= cfg.max_speed * cfg.dt + 1e-9, f"too fast at tick {t}"
        half = np.asarray(layout.arena) / 2 - LOCOBOT_RADIUS
        assert np.all(np.abs(xy) <= half + 1e-9)
        prev = xy
    # The jam moved robots toward the goal (the world is not frozen).
    assert np.mean(xy[:, 1]) > 1.5


def test_single_robot_reaches_goal_at_full_speed() -> None:
    world = FlatWorld(tiny_layout(), seed=0)
    r = world.add_agent("a", (-1.0, -0.5))
    ticks = 0
    while r.drive_to(1.0, -0.5, tolerance=0.05) is Status.RUNNING:
        world.step()
        ticks += 1
        assert ticks < 1000
    cfg = world.config
    # 1.95 m at 0.3 m/s with a 0.2 s tick: about 33 ticks, a few more for turning.
    assert math.ceil(1.95 / (cfg.max_speed * cfg.dt)) <= ticks <= 45
    x, y, _ = r.pose()
    assert math.hypot(x - 1.0, y + 0.5) <= 0.05


def test_pick_only_within_reach_and_takes_pick_ticks() -> None:
    world = FlatWorld(tiny_layout(red=1, green=0), seed=1)
    world.set_brick(0, 0.0, -0.5)
    r = world.add_agent("a", (-1.0, -0.5))
    assert r.pick(0) is Status.FAILURE  # 1 m away: out of reach
    world.set_pose("a", -(r.reach + 0.02), -0.5)
    assert r.pick(0) is Status.FAILURE  # just out of reach
    world.step()
    world.set_pose("a", -0.9 * r.reach, -0.5)
    statuses = [r.pick(0) for _ in range(world.config.pick_ticks)]
    assert statuses[:-1] == [Status.RUNNING] * (world.config.pick_ticks - 1)
    assert statuses[-1] is Status.SUCCESS
    assert r.holding() == "red"
    assert world.bricks()[0][3] == "held"
    assert r.pick(0) is Status.FAILURE  # hand full / brick held


def test_two_robots_cannot_take_the_same_brick() -> None:
    world = FlatWorld(tiny_layout(red=1, green=0), seed=1)
    world.set_brick(0, 0.0, -0.5)
    a = world.add_agent("a", (-0.25, -0.5))
    b = world.add_agent("b", (0.25, -0.5))
    assert a.pick(0) is Status.RUNNING
    assert b.pick(0) is Status.FAILURE  # already being grasped


def test_abandoned_grasp_releases_the_brick() -> None:
    world = FlatWorld(tiny_layout(red=1, green=0), seed=1)
    world.set_brick(0, 0.0, -0.5)
    a = world.add_agent("a", (-0.25, -0.5))
    b = world.add_agent("b", (0.25, -0.5))
    assert a.pick(0) is Status.RUNNING
    world.step()  # a keeps grasping this tick (pick was called)
    world.step()  # a did not call pick: its claim lapses
    assert b.pick(0) is Status.RUNNING


def test_place_into_slot_and_slot_states() -> None:
    layout = tiny_layout(red=2, green=0, capacity=3)
    world = FlatWorld(layout, seed=2)
    slots = layout.areas["area1"].slots()
    r = world.add_agent("a", (float(slots[0, 0]), 0.7))
    assert r.place("area1", 0) is Status.FAILURE  # nothing held
    world.set_brick(0, float(slots[0, 0]) + 0.1, 0.7)
    while (st := r.pick(0)) is Status.RUNNING:
        pass
    assert st is Status.SUCCESS
    while (st := r.place("area1", 0)) is Status.RUNNING:
        pass
    assert st is Status.SUCCESS
    assert world.area_counts()[("area1", "red")] == 1
    states = r.slot_states("area1")
    assert states[0] == SLOT_OCCUPIED and set(states[1:].tolist()) <= {SLOT_FREE, SLOT_UNSEEN}
    # A second brick cannot go into the occupied slot.
    world.set_brick(1, float(slots[0, 0]) - 0.1, 0.7)
    while r.pick(1) is Status.RUNNING:
        pass
    assert r.holding() == "red"
    while (st := r.place("area1", 0)) is Status.RUNNING:
        pass
    assert st is Status.FAILURE
    assert r.holding() == "red"
    with pytest.raises(ConfigError, match="area1"):
        r.place("area9", 0)


def test_slots_far_away_are_unseen() -> None:
    world = FlatWorld(load_scenario("brick_layering").layout("large"), seed=0)
    r = world.add_agent("a", (0.0, -3.0))
    assert set(r.slot_states("area1").tolist()) == {SLOT_UNSEEN}


def test_sensing_range_and_field_of_view() -> None:
    world = FlatWorld(tiny_layout(red=2, green=1), seed=0)
    r = world.add_agent("a", (0.0, -0.5))
    world.set_pose("a", 0.0, -0.5, heading=0.0)  # facing +x
    world.set_brick(0, 1.0, -0.5)  # ahead, in range
    world.set_brick(1, -1.0, -0.5)  # behind
    world.set_brick(2, 1.0, -0.4)  # green, ahead
    seen = r.visible_bricks()
    assert [s.handle for s in seen] == [0, 2]
    assert [s.colour for s in r.visible_bricks("red")] == ["red"]
    assert seen[0].area is None and seen[0].distance == pytest.approx(1.0)
    world.set_brick(0, 0.0 + world.config.sense_range + 0.1, -0.5)
    assert [s.handle for s in r.visible_bricks("red")] == []


def test_add_and_remove_agents() -> None:
    world = FlatWorld(tiny_layout(), seed=4)
    world.add_agent("a")
    world.add_agent("b")
    with pytest.raises(WorldError, match="already exists"):
        world.add_agent("a")
    world.step()
    world.remove_robot("a")
    assert world.robot_ids == ["b"]
    assert set(world.positions()) == {"b"}
    with pytest.raises(WorldError, match="no robot 'a'"):
        world.remove_robot("a")
    world.add_agent("c")
    world.step()
    assert world.robot_ids == ["b", "c"]


def test_removed_robot_returns_its_brick_to_the_field() -> None:
    layout = tiny_layout(red=1, green=0)
    world = FlatWorld(layout, seed=5)
    world.set_brick(0, 0.0, -0.5)
    r = world.add_agent("a", (0.2, -0.5))
    while r.pick(0) is Status.RUNNING:
        pass
    assert r.holding() == "red"
    world.remove_robot("a")
    _, x, y, where = world.bricks()[0]
    assert where == "floor" and bool(layout.field.contains(np.array([x, y])))


def test_remove_from_areas_scatters_in_the_field() -> None:
    layout = tiny_layout(red=2, green=1, capacity=3)
    world = FlatWorld(layout, seed=6)
    slots = layout.areas["area1"].slots()
    r = world.add_agent("a", (float(slots[1, 0]), 0.75))
    for b, slot in ((0, 0), (1, 1), (2, 2)):  # red, red, green into the slots
        world.set_brick(b, float(slots[slot, 0]), 0.75)
        while r.pick(b) is Status.RUNNING:
            pass
        while r.place("area1", slot) is Status.RUNNING:
            pass
    assert world.area_counts()[("area1", "red")] == 2
    assert world.remove_from_areas("red") == 2
    counts = world.area_counts()
    assert counts[("area1", "red")] == 0 and counts[("area1", "green")] == 1
    for colour, x, y, where in world.bricks():
        if colour == "red":
            assert where == "floor" and bool(layout.field.contains(np.array([x, y])))


def test_same_seed_same_world() -> None:
    layout = load_scenario("brick_layering").layout("physical")
    a, b = FlatWorld(layout, seed=9), FlatWorld(layout, seed=9)
    assert np.array_equal(a.brick_xy, b.brick_xy)
    c = FlatWorld(layout, seed=10)
    assert not np.array_equal(a.brick_xy, c.brick_xy)
    assert all(bool(layout.field.contains(xy)) for xy in a.brick_xy)


def test_bricks_per_colour_override_and_config() -> None:
    layout = load_scenario("brick_layering").layout("physical")
    world = FlatWorld(layout, seed=0, config=FlatConfig(dt=0.1), bricks_per_colour=2)
    assert len(world.bricks()) == 8
    assert world.config.dt == 0.1


def test_visible_bricks_match_a_per_brick_reference_as_the_world_changes() -> None:
    """The shared per-tick sighting tables give, for every robot and colour, exactly the
    bricks a direct per-brick check gives (range, field of view, nearest first), also after
    robots move, bricks are picked and placed, and a robot joins mid-tick."""
    layout = load_scenario("brick_layering").layout("large")
    world = FlatWorld(layout, seed=5, robots=24)
    cfg = world.config

    def reference(agent: str, colour: str | None) -> list[tuple[int, float, float, float]]:
        x, y, h = world.pose_of(agent)
        out = []
        for b, (c, bx, by, where) in enumerate(world.bricks()):
            if where == "held" or (colour is not None and c != colour):
                continue
            dx, dy = bx - x, by - y
            d = math.sqrt(dx * dx + dy * dy)
            if (
                d <= cfg.sense_range
                and dx * math.cos(h) + dy * math.sin(h) >= math.cos(cfg.fov / 2) * d
            ):
                out.append((b, x + dx, y + dy, d))
        return sorted(out, key=lambda s: (s[3], s[0]))

    rng = np.random.default_rng(1)
    checked = 0
    for tick in range(40):
        for agent in world.robot_ids:
            skills = world.robot(agent)
            for colour in (None, "red", "white"):
                got = [(s.handle, s.x, s.y, s.distance) for s in skills.visible_bricks(colour)]
                want = reference(agent, colour)
                assert got == want  # the same float operations: equal to the last bit
                checked += len(got)
            seen = skills.visible_bricks()
            if seen and seen[0].distance < cfg.reach and world.held_colour(agent) is None:
                skills.pick(seen[0].handle)  # a multi-tick grasp: the bricks change state
            else:
                skills.drive_to(*(rng.uniform(-3, 3, 2)), tolerance=0.1)
        if tick == 20:
            world.add_robot()
        world.step()
    assert checked > 100


@pytest.mark.parametrize("fov_deg", [30.0, 90.0, 179.0, 180.0, 270.0])
def test_visible_bricks_equal_a_check_of_every_brick_at_any_heading(fov_deg: float) -> None:
    """The column scan inside the view's box misses no brick the exact tests accept and adds
    none, at headings all round (the axis directions and the sector edges on an axis
    included), for narrow and wide cameras, with bricks on the floor, in slots and outside
    the arena; the sightings are whole Sighting tuples (colour, area, seated) as well."""
    from pgswarm.core.skills import Sighting

    layout = load_scenario("brick_layering").layout("large")
    cfg = FlatConfig(fov=math.radians(fov_deg))
    world = FlatWorld(layout, seed=2, config=cfg, robots=6)
    rng = np.random.default_rng(4)
    for b in range(0, 40, 3):
        world.set_brick(b, *rng.uniform(-6.0, 6.0, 2))  # some beyond the walls
    skills = world.robot(world.robot_ids[0])
    half = math.radians(fov_deg) / 2
    headings = [k * math.pi / 4 for k in range(-4, 4)] + [half, -half, math.pi / 2 - half]
    headings += list(rng.uniform(-math.pi, math.pi, 40))
    checked = 0
    for heading in headings:
        x, y = rng.uniform(-4.5, 4.5), rng.uniform(-3.5, 3.9)
        world._a.pos[world._rows[skills.agent_id]] = (x, y)
        world._a.heading[world._rows[skills.agent_id]] = heading
        world._reindex()
        x, y, h = world.pose_of(skills.agent_id)
        want = []
        for b, (colour, bx, by, where) in enumerate(world.bricks()):
            if where == "held":
                continue
            dx, dy = bx - x, by - y
            d2 = dx * dx + dy * dy
            if d2 <= cfg.sense_range**2:
                d = math.sqrt(d2)
                if dx * math.cos(h) + dy * math.sin(h) >= math.cos(cfg.fov / 2) * d:
                    area = None if where == "floor" else where
                    want.append(Sighting(b, colour, x + dx, y + dy, d, area))
        want.sort(key=lambda s: (s.distance, s.handle))
        got = skills.visible_bricks()
        assert got == want
        assert all(type(s) is Sighting and s.seated for s in got)
        checked += len(got)
    assert checked > 50


def test_step_with_a_removed_robot_matches_the_step_without_it() -> None:
    """Once a robot has left, the step works on the live rows (gathers and scatters) rather
    than on whole arrays: the remaining robots move exactly as in a world where the robot
    never was (same seed, same draws)."""
    layout = load_scenario("brick_layering").layout("large")

    def run(extra: bool) -> list[tuple[float, float, float]]:
        world = FlatWorld(layout, seed=9)
        spots = [(-2.0 + 0.5 * i, -1.0 + 0.3 * (i % 3)) for i in range(8)]
        for i, xy in enumerate(spots):
            world.add_agent(f"r{i}", xy)
            if extra and i == 3:
                world.add_agent("ghost", (4.0, -3.0))
        if extra:
            world.remove_robot("ghost")
        world.rng = np.random.default_rng(11)  # the same draws from here on
        for i in range(8):
            world._a.heading[world._rows[f"r{i}"]] = 0.3 * i
        world._reindex()
        for tick in range(120):
            for i in range(8):
                robot = world.robot(f"r{i}")
                if i % 2:
                    robot.wander("field")
                else:
                    robot.drive_to(2.0 - 0.2 * i, 0.5 if tick < 60 else -2.0, tolerance=0.05)
            world.step()
        return [world.pose_of(f"r{i}") for i in range(8)]

    assert run(extra=True) == run(extra=False)
