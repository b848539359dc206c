"""Fixtures of the executive tests: a scripted toy world.

Bricks per (area, colour), a collect behaviour that succeeds every ``k`` ticks when the move is
possible (``observing``: it also reports its destination full, like collect()'s camera;
``watching``: and the rows behind it short, like collect()'s row watch), an inspect_rows
that looks at every row after ``k`` ticks (for agents built with ``inspect_goal=True``), fixed
agent positions, a radio and an optional external sensor. Not a physics model:
only what the executive's loop needs. Tests get the :class:`ToySwarm` class from the ``toy``
fixture (the suite runs with ``--import-mode=importlib``, so test modules cannot import this).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import pytest

from pgswarm.behaviors.base import Behavior, Status
from pgswarm.comms.radio import Radio
from pgswarm.comms.sensor import SensorReading
from pgswarm.executive import Agent, EventLog, SwarmProgram
from pgswarm.scenario import load_scenario

FIELD = "field"


class ToyWorld:
    """Brick counts: field[colour] and areas[(area, colour)]; areas hold at most their size."""

    def __init__(self, sizes: Mapping[str, int], bricks: Mapping[str, int]):
        self.sizes = dict(sizes)
        self.field = dict(bricks)
        self.areas: dict[tuple[str, str], int] = {}

    def in_area(self, area: str) -> int:
        return sum(n for (a, _), n in self.areas.items() if a == area)

    def can_move(self, item: str, source: str, destination: str) -> bool:
        have = self.field.get(item, 0) if source == FIELD else self.areas.get((source, item), 0)
        if have <= 0:
            return False
        return destination == FIELD or self.in_area(destination) < self.sizes[destination]

    def move(self, item: str, source: str, destination: str) -> None:
        if source == FIELD:
            self.field[item] -= 1
        else:
            self.areas[(source, item)] -= 1
        if destination == FIELD:
            self.field[item] = self.field.get(item, 0) + 1
        else:
            key = (destination, item)
            self.areas[key] = self.areas.get(key, 0) + 1

    def reading(self, now: int) -> SensorReading:
        counts = {(a, c): n for (a, c), n in self.areas.items()}
        for a in self.sizes:
            counts.setdefault((a, "red"), 0)
        return SensorReading(now, counts)


class ToyCollect:
    """collect(item, source, destination): a success every ``k`` running ticks, if possible."""

    name = "collect"

    def __init__(self, world: ToyWorld, params: Mapping[str, str], k: int, stops: list[str]):
        self.world = world
        self.params = dict(params)
        self.k = k
        self.ticks = 0
        self.stops = stops

    def tick(self) -> Status:
        self.ticks += 1
        p = self.params
        if self.ticks >= self.k and self.world.can_move(p["item"], p["source"], p["destination"]):
            self.ticks = 0
            self.world.move(p["item"], p["source"], p["destination"])
            return Status.SUCCESS
        return Status.RUNNING

    def stop(self) -> None:
        self.stops.append(f"{self.params['item']}:{self.params['destination']}")


class ObservingToyCollect(ToyCollect):
    """ToyCollect whose robot also sees its destination: a full area is observed as such."""

    def observed(self) -> int:
        dest = self.params["destination"]
        if dest == FIELD:
            return 0
        n = self.world.in_area(dest)
        return n if n >= self.world.sizes[dest] else 0


class WatchingToyCollect(ObservingToyCollect):
    """ObservingToyCollect whose robot also watches the rows behind its destination (those
    filled before it), like collect(): every tick, each such row's bricks by colour."""

    def short(self) -> list[tuple[str, dict[str, int]]]:
        dest = self.params["destination"]
        if dest == FIELD or self.params["source"] != FIELD:
            return []
        order = list(self.world.sizes)
        return [
            (a, {c: n for (b, c), n in self.world.areas.items() if b == a and n})
            for a in order[: order.index(dest)]
        ]


class ToyInspect:
    """inspect_rows: after ``k`` ticks, every row's bricks by colour (short()) and SUCCESS."""

    name = "inspect_rows"

    def __init__(self, world: ToyWorld, k: int):
        self.world = world
        self.k = k
        self.ticks = 0
        self._found: list[tuple[str, dict[str, int]]] = []

    def tick(self) -> Status:
        self.ticks += 1
        if self.ticks < self.k:
            return Status.RUNNING
        self._found = [
            (a, {c: n for (b, c), n in self.world.areas.items() if b == a and n})
            for a in self.world.sizes
        ]
        return Status.SUCCESS

    def short(self) -> list[tuple[str, dict[str, int]]]:
        out, self._found = self._found, []
        return out

    def stop(self) -> None:
        pass


class ToySwarm:
    """Agents in a toy world. positions: agent id -> (x, y) [m]; all in range by default."""

    def __init__(
        self,
        scenario: str = "brick_layering",
        n: int = 4,
        *,
        k: int = 3,
        seed: int = 0,
        program: SwarmProgram | None = None,
        radio: Radio | None = None,
        log: bool = True,
        observing: bool = False,
        watching: bool = False,
        **agent_kw: Any,
    ):
        self.program = program or SwarmProgram.from_scenario(load_scenario(scenario))
        sizes = self.program.area_sizes
        bricks = {"red": 64, "yellow": 64, "green": 64, "white": 64}
        self.world = ToyWorld(sizes, bricks)
        self.radio = radio or Radio(range_m=10.0, seed=seed)
        self.log = EventLog(enabled=log)
        self.k = k
        self.observing = observing
        self.watching = watching
        self.seed = seed
        self.agent_kw = agent_kw
        self.agents: dict[str, Agent] = {}
        self.positions: dict[str, tuple[float, float]] = {}
        self.stops: list[str] = []
        self.sensor_targets: set[str] = set()
        self.now = 0
        for i in range(n):
            self.add(f"r{i}", (0.1 * i, 0.0))

    def factory(self, name: str, params: Mapping[str, str]) -> Behavior:
        if name == "inspect_rows":
            return ToyInspect(self.world, self.k)
        assert name == "collect", name
        cls = (
            WatchingToyCollect
            if self.watching
            else ObservingToyCollect
            if self.observing
            else ToyCollect
        )
        return cls(self.world, params, self.k, self.stops)

    def add(self, agent_id: str, position: tuple[float, float]) -> Agent:
        agent = Agent(
            agent_id,
            self.program,
            self.factory,
            index=len(self.agents),
            seed=self.seed,
            log=self.log,
            **self.agent_kw,
        )
        self.agents[agent_id] = agent
        self.positions[agent_id] = position
        return agent

    def remove(self, agent_id: str) -> None:
        self.agents.pop(agent_id).stop()
        del self.positions[agent_id]
        self.radio.remove(agent_id)

    def step(self) -> None:
        if self.sensor_targets:
            reading = self.world.reading(self.now)
            for a in sorted(self.sensor_targets):
                if a in self.agents:
                    self.agents[a].sense_external(reading)
        for agent_id, agent in self.agents.items():
            agent.tick(self.radio.port(agent_id), self.now)
        self.radio.deliver(self.positions, self.now)
        self.now += 1

    def run(self, ticks: int) -> None:
        for _ in range(ticks):
            self.step()

    def run_until(self, cond: Callable[[], bool], max_ticks: int = 5000) -> int:
        for _ in range(max_ticks):
            if cond():
                return self.now
            self.step()
        raise AssertionError(f"condition not reached in {max_ticks} ticks: {self.summary()}")

    def all_done(self) -> bool:
        return all(a.done for a in self.agents.values())

    def summary(self) -> list[object]:
        return [a.status() for a in self.agents.values()]


@pytest.fixture
def toy() -> type[ToySwarm]:
    """The toy swarm class: ``toy("brick_layering", 4, k=3)``."""
    return ToySwarm
