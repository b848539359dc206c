"""collect(item, source, destination) on a tiny flat layout, the registry, and bad parameters."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pgswarm.behaviors import Collect, Phase, Status, behavior_names, make_factory
from pgswarm.core.skills import Sighting
from pgswarm.errors import ConfigError
from pgswarm.flat import FlatWorld
from pgswarm.scenario import Area, Layout, Region, load_scenario


def tiny_layout(red: int = 3, green: int = 2, capacity: int = 3) -> Layout:
    """A 3 x 2 m arena: field in the south, one area of ``capacity`` slots on the north wall."""
    return Layout(
        name="tiny",
        arena=(3.0, 2.0),
        wall_height=0.3,
        field=Region((0.0, -0.45), (2.8, 1.0)),
        areas={"area1": Area((0.0, 0.95), (0.6, 0.04), "area1", capacity)},
        area_order=("area1",),
        bricks={"red": red, "green": green},
        robots=1,
        tags=(),
        sensor=None,
    )


def run_until(world: FlatWorld, behaviours: list[Collect], successes: int, limit: int) -> int:
    """Tick behaviours and world until ``successes`` SUCCESS results; returns the ticks used."""
    got = 0
    for tick in range(limit):
        for b in behaviours:
            if b.tick() is Status.SUCCESS:
                got += 1
        world.step()
        if got >= successes:
            return tick + 1
    raise AssertionError(f"only {got} of {successes} successes in {limit} ticks")


def test_collect_fills_the_area_with_the_right_colour_only() -> None:
    world = FlatWorld(tiny_layout(), seed=0)
    robot = world.add_agent("a", (0.0, -0.5))
    b = Collect(robot, "red", "field", "area1", np.random.default_rng(0))
    run_until(world, [b], 3, 3000)
    counts = world.area_counts()
    assert counts[("area1", "red")] == 3 and counts[("area1", "green")] == 0
    assert b.deliveries == 3
    greens = [w for c, _, _, w in world.bricks() if c == "green"]
    assert greens == ["floor", "floor"]
    # Nothing is left to collect: the robot keeps looking and never reports another success.
    for _ in range(300):
        assert b.tick() is not Status.SUCCESS
        world.step()


def test_two_robots_share_the_work_without_double_counting() -> None:
    world = FlatWorld(tiny_layout(red=3, green=0, capacity=3), seed=1)
    robots = [world.add_agent("a", (-0.8, -0.5)), world.add_agent("b", (0.8, -0.5))]
    bs = [
        Collect(r, "red", "field", "area1", np.random.default_rng(i)) for i, r in enumerate(robots)
    ]
    run_until(world, bs, 3, 3000)
    assert world.area_counts()[("area1", "red")] == 3
    assert sum(b.deliveries for b in bs) == 3


def test_collect_empties_an_area_into_the_field() -> None:
    layout = tiny_layout(red=3, green=0)
    world = FlatWorld(layout, seed=2)
    robot = world.add_agent("a", (0.0, -0.5))
    fill = Collect(robot, "red", "field", "area1", np.random.default_rng(0))
    run_until(world, [fill], 3, 3000)
    fill.stop()
    empty = Collect(robot, "red", "area1", "field", np.random.default_rng(1))
    run_until(world, [empty], 3, 3000)
    assert world.area_counts()[("area1", "red")] == 0
    for _, x, y, where in world.bricks():
        assert where == "floor" and bool(layout.field.contains(np.array([x, y])))


def test_stop_keeps_the_brick_and_a_new_colour_discards_it_in_the_field() -> None:
    layout = tiny_layout(red=1, green=1)
    world = FlatWorld(layout, seed=3)
    robot = world.add_agent("a", (0.0, -0.5))
    red = Collect(robot, "red", "field", "area1", np.random.default_rng(0))
    for _ in range(2000):
        red.tick()
        world.step()
        if robot.holding() == "red":
            break
    assert robot.holding() == "red"
    red.stop()
    world.step()
    assert robot.holding() == "red"  # kept (documented choice)
    green = Collect(robot, "green", "field", "area1", np.random.default_rng(1))
    statuses = []
    for _ in range(3000):
        statuses.append(green.tick())
        world.step()
        if world.area_counts()[("area1", "green")] == 1:
            break
    assert statuses.count(Status.SUCCESS) == 1  # the discard was not a delivery
    assert world.area_counts()[("area1", "red")] == 0
    red_brick = next(b for b in world.bricks() if b[0] == "red")
    assert red_brick[3] == "floor" and bool(layout.field.contains(np.array(red_brick[1:3])))


def test_a_held_brick_of_the_item_colour_is_delivered_directly() -> None:
    world = FlatWorld(tiny_layout(red=1, green=0), seed=4)
    robot = world.add_agent("a", (0.0, -0.5))
    world.set_brick(0, 0.2, -0.5)
    while robot.pick(0) is Status.RUNNING:
        pass
    b = Collect(robot, "red", "field", "area1", np.random.default_rng(0))
    b.tick()
    assert b.phase is Phase.DELIVER
    run_until(world, [b], 1, 1000)
    assert world.area_counts()[("area1", "red")] == 1


class _Butterfingers:
    """A flat robot whose picks of one brick always fail (crowded, say), else unchanged."""

    def __init__(self, robot: object, bad: int):
        self._robot = robot
        self.bad = bad
        self.tries: list[int] = []

    def __getattr__(self, name: str) -> object:
        return getattr(self._robot, name)

    def pick(self, handle: int) -> Status:
        if handle == self.bad:
            self.tries.append(handle)
            return Status.FAILURE
        return self._robot.pick(handle)  # type: ignore[attr-defined]


def test_a_brick_that_cannot_be_picked_is_passed_over_for_another() -> None:
    world = FlatWorld(tiny_layout(red=2, green=0), seed=5)
    robot = world.add_agent("a", (0.0, -0.5))
    world.set_brick(0, 0.15, -0.5)  # the nearest, and it cannot be picked
    world.set_brick(1, 1.0, -0.7)
    clumsy = _Butterfingers(robot, bad=0)
    b = Collect(clumsy, "red", "field", "area1", np.random.default_rng(0))  # type: ignore[arg-type]
    run_until(world, [b], 1, 2000)
    assert world.area_counts()[("area1", "red")] == 1
    assert clumsy.tries == [0]  # tried once, then the other brick was fetched


class _FixedDraws:
    """A Generator stand-in whose draws are fixed: random() gives 0.5 (pairs: 0.5, 1.0)."""

    def random(self, size: int | None = None) -> object:
        return np.array([0.5, 1.0]) if size == 2 else 0.5

    def integers(self, n: int) -> int:
        return 0


def test_a_robot_just_outside_the_field_enters_it_to_seek() -> None:
    """The entry point lies 0.25 m inside the field edge and the robot 6 cm outside it: it
    must not stop within a loose tolerance of the point while still outside the field."""
    layout = tiny_layout(red=0, green=1)
    world = FlatWorld(layout, seed=6)
    robot = world.add_agent("a", (0.0, 0.11))
    b = Collect(robot, "red", "field", "area1", _FixedDraws())  # type: ignore[arg-type]
    for _ in range(100):
        b.tick()
        world.step()
    x, y, _ = robot.pose()
    assert bool(layout.field.contains(np.array([x, y]))), (x, y)


def test_bad_parameters_name_the_key_and_the_choices() -> None:
    world = FlatWorld(tiny_layout(), seed=0)
    robot = world.add_agent("a")
    factory = make_factory(robot, seed=0)
    with pytest.raises(ConfigError, match=r"unknown behaviour 'dance'.*'collect'"):
        factory("dance", {})
    with pytest.raises(ConfigError, match="'destination' missing"):
        factory("collect", {"item": "red", "source": "field"})
    with pytest.raises(ConfigError, match="'colour' unknown"):
        factory(
            "collect", {"item": "red", "source": "field", "destination": "area1", "colour": "x"}
        )
    with pytest.raises(ConfigError, match=r"unknown item 'blue'.*'red'"):
        factory("collect", {"item": "blue", "source": "field", "destination": "area1"})
    with pytest.raises(ConfigError, match=r"unknown region 'area7'.*'area1', 'field'"):
        factory("collect", {"item": "red", "source": "area7", "destination": "field"})
    with pytest.raises(ConfigError, match="both 'field'"):
        factory("collect", {"item": "red", "source": "field", "destination": "field"})
    assert "collect" in behavior_names()
    b = factory("collect", {"item": "red", "source": "field", "destination": "area1"})
    assert b.name == "collect"


class _DropsWhilePlacing:
    """A robot whose first place() fails after the brick fell out of the gripper."""

    def __init__(self, inner: object) -> None:
        self._inner = inner
        self.lost = False

    def __getattr__(self, name: str) -> object:
        return getattr(self._inner, name)

    def holding(self) -> object:
        return None if self.lost else self._inner.holding()  # type: ignore[attr-defined]

    def place(self, area: str, slot: int) -> Status:
        if not self.lost:
            self.lost = True
            return Status.FAILURE
        return self._inner.place(area, slot)  # type: ignore[attr-defined]


def test_a_brick_lost_while_placing_sends_the_robot_back_to_seek() -> None:
    world = FlatWorld(tiny_layout(), seed=0)
    robot = _DropsWhilePlacing(world.add_agent("a", (0.0, -0.5)))
    b = Collect(robot, "red", "field", "area1", np.random.default_rng(0))  # type: ignore[arg-type]
    for _ in range(3000):
        b.tick()
        world.step()
        if robot.lost:
            break
    assert robot.lost, "the robot never tried to place"
    assert b.phase is Phase.SEEK  # not stuck delivering with empty hands


def test_rows_in_front_of_the_destination_are_the_ones_nearer_the_field() -> None:
    layout = load_scenario("brick_layering").layout("physical")
    robot = FlatWorld(layout, seed=0).add_agent("a")
    fronts = {
        area: Collect(robot, "red", "field", area, np.random.default_rng(0))._front
        for area in layout.area_order
    }
    assert fronts == {
        "area1": {"area2", "area3", "area4"},
        "area2": {"area3", "area4"},
        "area3": {"area4"},
        "area4": set(),
    }


def test_a_robot_filling_a_row_tidies_it_and_the_row_behind() -> None:
    """Which sightings count as misplaced bricks of the item (pgswarm.behaviors.collect doc)."""
    from pgswarm.core.skills import Sighting

    layout = load_scenario("brick_layering").layout("physical")
    robot = FlatWorld(layout, seed=0).add_agent("a")
    rng = np.random.default_rng(0)
    tidied = {
        area: Collect(robot, "white", "field", area, rng)._tidied for area in layout.area_order
    }
    assert tidied == {
        "area1": {"area1"},
        "area2": {"area2", "area1"},
        "area3": {"area3", "area2"},
        "area4": {"area4", "area3"},
    }
    assert Collect(robot, "white", "area4", "field", rng)._tidied == set()
    fill4 = Collect(robot, "white", "field", "area4", rng)

    def seen(colour: str, area: str | None, seated: bool = True) -> Sighting:
        return Sighting(0, colour, 0.0, 0.0, 1.0, area, seated)

    greens = [seen("green", "area3")] * 3
    assert fill4._misplaced(seen("white", "area4", seated=False), [])
    assert not fill4._misplaced(seen("white", "area4"), [])  # seated in the destination
    assert not fill4._misplaced(seen("green", "area4", seated=False), [])  # not the item
    assert fill4._misplaced(seen("white", "area3", seated=False), [])
    stray = seen("white", "area3")
    assert fill4._misplaced(stray, [*greens, stray])  # among more bricks of other colours
    assert not fill4._misplaced(stray, [stray, seen("white", "area3"), greens[0]])
    # In a row behind holding more bricks than it has slots (4), one of the item is the extra.
    assert fill4._misplaced(stray, [stray, seen("white", "area3"), *greens])
    assert not fill4._misplaced(seen("white", "area2", seated=False), [])  # two rows back
    assert not fill4._misplaced(seen("white", None), [])  # on the floor: a source brick


def test_bricks_taken_out_of_other_rows_are_reported_as_removals() -> None:
    """A robot filling area1 clears a green lying in area2 in front of it: collect reports
    (area2, green) once, so the executive can take it off area2's count; picks from its own
    source area of its item are its job and are not reported."""
    layout = load_scenario("brick_layering").layout("physical")
    world = FlatWorld(layout, seed=0, bricks_per_colour=2)
    slots = layout.areas["area2"].slots()
    green = next(i for i, (c, *_r) in enumerate(world.bricks()) if c == "green")
    sx, sy = float(slots[0, 0]), float(slots[0, 1])
    world.set_brick(green, sx, sy - 0.25)
    helper = world.add_agent("b", (sx, sy - 0.3))
    for skill in (lambda: helper.pick(green), lambda: helper.place("area2", 0)):
        while (status := skill()) is Status.RUNNING:
            world.step()
        assert status is Status.SUCCESS
    world.remove_robot("b")
    assert world.area_counts()[("area2", "green")] == 1
    robot = world.add_agent("a", (sx, sy - 0.3))
    fill = Collect(robot, "red", "field", "area1", np.random.default_rng(0))
    reported: list[tuple[str, str]] = []
    for _ in range(2000):
        fill.tick()
        world.step()
        reported += fill.removed()
        if reported and robot.holding() is None:
            break
    assert reported == [("area2", "green")]
    assert world.area_counts()[("area2", "green")] == 0
    assert fill.removed() == []  # drained
    # Emptying area1 of red is the action's job: no removals.
    world2 = FlatWorld(tiny_layout(red=3, green=0), seed=2)
    robot2 = world2.add_agent("a", (0.0, -0.5))
    run_until(world2, [Collect(robot2, "red", "field", "area1", np.random.default_rng(0))], 3, 3000)
    empty = Collect(robot2, "red", "area1", "field", np.random.default_rng(1))
    run_until(world2, [empty], 3, 3000)
    assert empty.removed() == []


class _Eyes:
    """A flat robot whose view of the destination's slots is set by the test (``view``: any
    brick; ``item_view``: bricks of the colour asked for, default the same), with a sighting
    lifetime (the twin's skills have one: 20 s)."""

    def __init__(self, robot: object, lifetime: float | None):
        self._robot = robot
        self.sighting_lifetime = lifetime
        self.view: np.ndarray | None = None
        self.item_view: np.ndarray | None = None

    def __getattr__(self, name: str) -> object:
        return getattr(self._robot, name)

    def slot_states(self, area: str, colour: str | None = None) -> np.ndarray:
        view = self.item_view if colour is not None and self.item_view is not None else self.view
        assert view is not None
        return view.copy()


@pytest.mark.parametrize("lifetime", [None, 1.0])
def test_a_row_counts_as_seen_full_only_on_recent_sightings(lifetime: float | None) -> None:
    """Every slot seen occupied once, then only slot 0 in view: with a sighting lifetime the
    row stops counting as full (no observation) once the other slots' sightings are older than
    it, and those slots are the ones to go and look at; without one it still counts."""
    from pgswarm.core.skills import SLOT_FREE, SLOT_OCCUPIED, SLOT_UNSEEN

    world = FlatWorld(tiny_layout(), seed=0)
    eyes = _Eyes(world.add_agent("a", (0.0, -0.5)), lifetime)
    b = Collect(eyes, "red", "field", "area1", np.random.default_rng(0))  # type: ignore[arg-type]
    eyes.view = np.full(3, SLOT_OCCUPIED, np.int8)
    b._look_at_slots()
    assert b._seen_full() and list(b._unsure()) == []
    eyes.view = np.array([SLOT_OCCUPIED, SLOT_UNSEEN, SLOT_UNSEEN], np.int8)
    b._clock += round(2.0 / world.config.dt)  # 2 s later (the lifetime is 1 s)
    b._look_at_slots()
    if lifetime is None:
        assert b._seen_full() and list(b._unsure()) == []
    else:
        assert not b._seen_full() and list(b._unsure()) == [1, 2]
    # A brick taken from next to slot 2 makes that slot unseen whatever the lifetime.
    slot2 = b._slots[2]
    b._forget_slot_at(slot2[0] + 0.02, slot2[1])
    assert not b._seen_full() and 2 in b._unsure()
    # Every slot seen occupied now, but slot 1 by a brick of another colour: not full.
    eyes.view = np.full(3, SLOT_OCCUPIED, np.int8)
    eyes.item_view = np.array([SLOT_OCCUPIED, SLOT_FREE, SLOT_OCCUPIED], np.int8)
    b._look_at_slots()
    assert not b._seen_full() and list(b._unsure()) == [1]
    eyes.item_view = None  # all of the item
    b._look_at_slots()
    assert b._seen_full()


class _RowEyes:
    """A flat robot whose whole views of rows are set by the test (``rows``: area -> view or
    None)."""

    def __init__(self, robot: object):
        self._robot = robot
        self.rows: dict[str, dict[str, int] | None] = {}

    def __getattr__(self, name: str) -> object:
        return getattr(self._robot, name)

    def row_view(self, area: str) -> dict[str, int] | None:
        return self.rows.get(area)


def test_rows_behind_the_destination_seen_short_for_a_while_are_reported() -> None:
    """A robot filling area4 watches area1-3 (filled before it). area2 seen with three
    yellows of four is reported, with that view, only after SHORT_VIEWS whole views over at
    least SHORT_TIME; views that are not whole (None) neither count nor break the streak; a
    view of the row full ends it. Full rows (of one colour) are never reported. Filling area1 (nothing behind) or emptying watches
    nothing."""
    from pgswarm.behaviors.collect import LOOK_EVERY
    from pgswarm.behaviors.row_watch import SHORT_TIME, SHORT_VIEWS

    layout = load_scenario("brick_layering").layout("physical")
    world = FlatWorld(layout, seed=0)
    eyes = _RowEyes(world.add_agent("a", (0.0, 0.0)))
    b = Collect(eyes, "white", "field", "area4", np.random.default_rng(0))  # type: ignore[arg-type]
    assert b._watched == ("area1", "area2", "area3")
    look = round(LOOK_EVERY / world.config.dt)
    full = {"area1": {"red": 4}, "area3": {"green": 4}}

    def look_once(area2: dict[str, int] | None) -> list[tuple[str, dict[str, int]]]:
        b._clock += look
        eyes.rows = {**full, "area2": area2}
        b._watch_rows()
        return b.short()

    short = {"yellow": 3, "green": 1}
    # every other look is not whole: the k-th short view comes (k - 1) * 2 looks after the first
    views = max(SHORT_VIEWS, math.ceil(SHORT_TIME / (2 * LOOK_EVERY)) + 1)
    found = [look_once(short if i % 2 == 0 else None) for i in range(2 * views - 1)]
    assert all(f == [] for f in found[:-1]) and found[-1] == [("area2", short)]
    assert look_once(short) == [("area2", short)]  # at every look while it stays short
    assert look_once({"yellow": 4}) == []  # seen full: the streak ends
    assert look_once(short) == []
    for making in (("red", "field", "area1"), ("white", "area4", "field")):
        assert Collect(eyes, *making, np.random.default_rng(0))._watched == ()  # type: ignore[arg-type]


class _TidyEyes:
    """A flat robot that sees one brick, as the test sets it (``sighting``), and counts halts."""

    def __init__(self, robot: object):
        self._robot = robot
        self.sighting: Sighting | None = None
        self.halts = 0

    def __getattr__(self, name: str) -> object:
        return getattr(self._robot, name)

    def visible_bricks(self, colour: str | None = None) -> list[Sighting]:
        return [] if self.sighting is None else [self.sighting]

    def halt(self) -> None:
        self.halts += 1


@pytest.mark.parametrize("second", ["misplaced", "floor", "seated"])
def test_a_brick_is_taken_out_of_its_row_only_when_two_near_looks_agree(second: str) -> None:
    """On arrival at a red brick seen off the end of area1 (not seated), the robot filling area1
    halts CONFIRM_TIME and looks again: still off the row (or now looking like a floor brick)
    -> pick; now seen seated in the row (the first look had a bad pose) -> left be, passed over
    for a while."""
    from pgswarm.behaviors.collect import CONFIRM_TIME

    layout = load_scenario("brick_layering").layout("physical")
    world = FlatWorld(layout, seed=0)
    eyes = _TidyEyes(world.add_agent("a", (0.0, 0.5)))
    b = Collect(eyes, "red", "field", "area1", np.random.default_rng(0))  # type: ignore[arg-type]
    end = layout.areas["area1"].high
    off = Sighting(7, "red", float(end[0]) + 0.01, 0.955, 0.3, "area1", False)
    eyes.sighting = off
    assert b._to_tidy(off, [off])
    b._handle, b._tidying, b._target = 7, True, (off.x, off.y)
    b._go(Phase.APPROACH)
    assert not b._confirmed() and eyes.halts == 1  # first look: wait
    wait = round(CONFIRM_TIME / world.config.dt)
    for _ in range(wait - 1):
        b._clock += 1
        assert not b._confirmed()
    assert eyes.halts == wait and b.phase is Phase.APPROACH
    b._clock += 1
    eyes.sighting = {
        "misplaced": off,
        "floor": off._replace(area=None, seated=True, y=0.9),
        "seated": off._replace(x=float(end[0]) - 0.05, seated=True),
    }[second]
    if second == "seated":
        assert not b._confirmed()
        seen = eyes.sighting
        assert b.phase is Phase.SEEK and b._is_shunned(seen.x, seen.y)
    else:
        assert b._confirmed() and b.phase is Phase.APPROACH
