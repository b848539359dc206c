"""The one module that wires a run: world, one executive Agent per robot, radio, sensor, events.

:func:`run` is three steps: :func:`build` makes the world from a scenario layout (any
:class:`pgswarm.world.World`), an :class:`pgswarm.executive.Agent` per robot (its behaviours
bound to that robot's skills), the simulated radio and the run's event hooks; :func:`loop`
ticks them until every agent is done and no event is still due (or a tick limit); and
:func:`summarise` turns the run into a :class:`RunResult`. Per tick: every event hook's
``before_tick``, every agent's tick (in the order the agents joined), one world step, radio
delivery.

Events (``--events``; several may be given, comma-separated or repeated). :data:`EVENTS_HELP`
is their one short grammar (``pgswarm run --help`` prints it); in more detail:

``remove-COLOUR@stepK[+D]``
    The adaptability experiment: once plan step K of the initial plan is complete in the world
    (e.g. step 2: areas 1 and 2 full), every COLOUR brick is taken out of the areas and scattered
    in the field; D ticks later (default 0) the layout's external sensor reports the areas'
    current brick counts to the agents within its range: at the first tick (a multiple of
    ``SENSOR_PERIOD``) at which any agent is in range, and for ``RunOptions.sensor_window``
    ticks after that (default: that one report); the agents spread the news by gossip.
``remove-COLOUR@tickT[+D]``
    The same at a fixed tick T.
``churn:P:LO-HI[:x2]``
    The robustness experiment: every P ticks add or remove one random agent (a coin flip; forced
    at the bounds) so that the count walks within LO..HI; with ``:x2`` the count doubles or
    halves instead (e.g. 4, 8, 16, 32, 64). Deliveries are counted per period of P ticks.
``agents+N@tickT`` / ``agents-N@tickT``
    Add N new agents (late joiners, in the field) or remove N random agents at tick T.

A joining agent's robot is new to the run, with an id never used before (the flat world places
it at a free spot of the field; the twin brings in a robot from its garage outside the arena,
which drives in through a gate in the east wall before its agent starts ticking: see
:mod:`pgswarm.sim.twin_world`). The run's events record where each joined (``"joined": [{"id":
..., "at": [x, y]}]``: the twin's garage slot), which agents were removed (``"removed": [...]``)
and, in the twin, when each joiner was inside (``"entered"``) and every operator act and gate
move (``"operator"``). A removed twin robot goes back to the garage and can join again (under a
new id), so the twin is built with the most robots the events may hold at once beyond the start
(churn's HI plus every ``agents+N``, at most :data:`pgswarm.sim.twin_world.MAX_SPARES`: more is
refused before the run); an add the world cannot honour (no robot in the garage) is skipped and
recorded (``"refused": "no spare robot"``), never silently.

A removed robot's agent is stopped first (its behaviour halts the robot), and its carried brick
is put back in the field (as an operator would).

Event ticks and delays count the world's ticks (:attr:`pgswarm.world.World.dt`: 0.2 s in the
flat world, the 50 ms control period in the twin); the sensor's period (1 s) and a
notification's patience (40 s) are times. A world that cannot add robots during a run
(:attr:`pgswarm.world.World.can_add_robots` False from the start) refuses events that add
agents before the run starts.
"""

from __future__ import annotations

import dataclasses
import json
import re
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, get_args

import numpy as np

from pgswarm.behaviors.base import Behavior, BehaviorFactory, Status
from pgswarm.behaviors.registry import make_factory
from pgswarm.comms import Radio, SensorReading
from pgswarm.core.bricks import PERCEPTION_LEVELS, PerceptionLevel
from pgswarm.core.skills import FIELD
from pgswarm.errors import ConfigError, PgswarmError, choices
from pgswarm.executive import Agent, EventLog, SwarmProgram, plan_text
from pgswarm.facts import BASE_RADIUS
from pgswarm.planning import Action
from pgswarm.planning.grounding import ground as ground_task
from pgswarm.scenario import BRICK_COLORS, Layout, Scenario, load_scenario, slot_fit_error
from pgswarm.world import World

__all__ = [
    "EVENTS_HELP",
    "EVENT_FORMS",
    "MAX_AGENTS",
    "OUTCOMES",
    "PERCEPTION_LEVELS",
    "SEED_MAX",
    "WORLDS",
    "ChurnEvent",
    "CountEvent",
    "EventHook",
    "Outcome",
    "Perception",
    "ProgressInfo",
    "RemoveEvent",
    "RunOptions",
    "RunResult",
    "WorldName",
    "build",
    "default_json_path",
    "loop",
    "parse_events",
    "prepare_scenario",
    "run",
    "spares_needed",
    "summarise",
]

WorldName = Literal["flat", "twin", "hardware"]
WORLDS: tuple[WorldName, ...] = get_args(WorldName)
Perception = PerceptionLevel
"""The twin's perception levels (:data:`pgswarm.core.bricks.PerceptionLevel`, re-exported as
:data:`PERCEPTION_LEVELS`; the flat world has no perception to choose)."""
EVENT_FORMS = (
    "remove-COLOUR@stepK[+D]",
    "remove-COLOUR@tickT[+D]",
    "churn:P:LO-HI[:x2]",
    "agents+N@tickT",
    "agents-N@tickT",
)
EVENTS_HELP = """\
events (--events SPEC, comma-separated or repeated):
  remove-COLOUR@stepK[+D]  once step K of the initial plan is done in the world, take every
                           COLOUR brick out of the areas into the field; the external sensor
                           starts telling agents near it D ticks later (adaptability)
  remove-COLOUR@tickT[+D]  the same at tick T
  churn:P:LO-HI[:x2]       every P ticks add or remove a random agent, keeping the count in
                           LO..HI; with :x2 double or halve it (robustness)
  agents+N@tickT           add N agents (late joiners) at tick T
  agents-N@tickT           remove N random agents at tick T
Ticks are the world's: 0.2 s in the flat world, 0.05 s (the control period) in the twin; every
event tick must lie within --max-ticks.
"""
"""The events grammar, written once: the ``run`` command's help prints it."""
SEED_MAX = 2**32 - 1
"""Largest run seed (seeds are 0..SEED_MAX, what numpy's SeedSequence entropy words hold)."""
MAX_AGENTS = 4096
"""Most agents a run may hold at once (also bounded by what fits the layout's field)."""
NOTIFY_PATIENCE = 40.0
"""How long a due sensor notification waits for an agent in range before the run may end [s]."""
SENSOR_PERIOD = 1.0
"""Once switched on, the external sensor reports fresh counts this often [s]."""
Outcome = Literal[
    "completed", "tick_limit", "goal_not_held", "no_agents", "replan_storm", "interrupted"
]
"""How a run ended.

completed: every agent is done **and** the world holds the goal (the initial plan's effects,
from ground truth); tick_limit: ``max_ticks`` ran out first; goal_not_held: every agent
believes the goal reached, but the world does not hold it; no_agents: events removed every
agent; replan_storm: the agents kept replanning without a brick moving (see
:data:`STORM_WINDOW`); interrupted: stopped from outside (Ctrl-C) before any of these.
"""
OUTCOMES: tuple[Outcome, ...] = (
    "completed",
    "tick_limit",
    "goal_not_held",
    "no_agents",
    "replan_storm",
    "interrupted",
)
STORM_WINDOW = 100
"""Replanning storm: over a window of this many ticks, more than :data:`STORM_REPLANS` replans
per agent while no brick was delivered anywhere [ticks]."""
STORM_REPLANS = 20
"""Replans per agent within :data:`STORM_WINDOW` that make a storm (a healthy run replans a
handful of times in all)."""
DEFAULT_PERIOD = 500
"""Deliveries are counted per period of this many ticks when no churn event sets the period."""
LOGGED_KINDS = (
    "plan",
    "replan",
    "adopt",
    "step",
    "done",
    "unsolvable",
    "observe",
    "removal",
    "row",
)
"""Event kinds of the executive's log copied into the result (tokens and switches are not)."""


# ----------------------------------------------------------------------------- event specs


@dataclass(frozen=True)
class RemoveEvent:
    """Take every ``colour`` brick out of the areas at a trigger, notify ``delay`` ticks later.

    trigger: ('step', K) for once step K (1-based) of the initial plan is complete in the world,
    or ('tick', T).
    """

    colour: str
    trigger: tuple[str, int]
    delay: int = 0


@dataclass(frozen=True)
class ChurnEvent:
    """Every ``period`` ticks change the agent count within lo..hi (by one, or x2 / /2)."""

    period: int
    lo: int
    hi: int
    double: bool = False


@dataclass(frozen=True)
class CountEvent:
    """Add (delta > 0) or remove (delta < 0) agents at a tick."""

    delta: int
    tick: int


Event = RemoveEvent | ChurnEvent | CountEvent

_REMOVE = re.compile(r"remove-([a-z]+)@(step|tick)(\d+)(?:\+(\d+))?")
_CHURN = re.compile(r"churn:(\d+):(\d+)-(\d+)(:x2)?")
_COUNT = re.compile(r"agents([+-])(\d+)@tick(\d+)")


def parse_events(specs: Sequence[str]) -> tuple[Event, ...]:
    """Parse ``--events`` specs (each may hold several, comma-separated).

    Raises:
        ConfigError: a spec matches no form (the message lists the valid forms), or bad values.
    """
    out: list[Event] = []
    forms = ", ".join(EVENT_FORMS)
    for spec in specs:
        for part in (p.strip() for p in spec.split(",")):
            if not part:
                continue
            if m := _REMOVE.fullmatch(part):
                colour = m.group(1)
                if colour not in BRICK_COLORS:
                    raise ConfigError(
                        f"event '{part}': unknown colour '{colour}'; colours: "
                        f"{choices(BRICK_COLORS)}",
                        key="--events",
                    )
                k = int(m.group(3))
                if m.group(2) == "step" and k < 1:
                    raise ConfigError(f"event '{part}': steps count from 1", key="--events")
                out.append(RemoveEvent(colour, (m.group(2), k), int(m.group(4) or 0)))
            elif m := _CHURN.fullmatch(part):
                period, lo, hi = int(m.group(1)), int(m.group(2)), int(m.group(3))
                if period < 1 or lo < 1 or hi < lo:
                    raise ConfigError(
                        f"event '{part}': need period >= 1 and 1 <= LO <= HI", key="--events"
                    )
                out.append(ChurnEvent(period, lo, hi, m.group(4) is not None))
            elif m := _COUNT.fullmatch(part):
                n = int(m.group(2))
                out.append(CountEvent(n if m.group(1) == "+" else -n, int(m.group(3))))
            else:
                raise ConfigError(f"bad event '{part}'; valid forms: {forms}", key="--events")
    if sum(isinstance(e, ChurnEvent) for e in out) > 1:
        raise ConfigError("at most one churn event per run", key="--events")
    return tuple(out)


def _adds(event: Event) -> bool:
    """Whether the event may add agents."""
    return isinstance(event, ChurnEvent) or (isinstance(event, CountEvent) and event.delta > 0)


def spares_needed(events: Sequence[Event], max_ticks: int) -> int:
    """The most robots ``events`` may add within ``max_ticks`` ticks (a joiner never reuses a
    removed robot, so every add counts): N for each ``agents+N``; for churn, one per period
    (``churn:P:LO-HI``) or HI // 2 per period (``:x2``, doubling from at most HI // 2) at each
    of its (max_ticks - 1) // P ticks. The twin builds this many spares (capped)."""
    total = 0
    for e in events:
        if isinstance(e, CountEvent) and e.delta > 0:
            total += e.delta
        elif isinstance(e, ChurnEvent):
            total += ((max_ticks - 1) // e.period) * (e.hi // 2 if e.double else 1)
    return total


def _twin_spares(events: Sequence[Event], start: int, adds: int) -> int:
    """Spare robots the twin is built with for a run of ``start`` robots: a removed robot goes
    back to the twin's garage and can join again, so the most robots the events may hold at once
    beyond ``start`` (churn's HI, plus every ``agents+N``), and never more than ``adds`` (the
    adds the events may make at all).

    Raises:
        ConfigError (key ``--events``): more than the twin's MAX_SPARES would be needed.
    """
    from pgswarm.sim.twin_world import MAX_SPARES  # imports MuJoCo: twin only

    churn_hi = max((e.hi for e in events if isinstance(e, ChurnEvent)), default=start)
    plus = sum(e.delta for e in events if isinstance(e, CountEvent) and e.delta > 0)
    need = min(adds, max(0, max(start, churn_hi) + plus - start))
    if need > MAX_SPARES:
        raise ConfigError(
            f"the twin holds at most {start + MAX_SPARES} robots with {start} at the start "
            f"({MAX_SPARES} spares); the events may need {start + need}: churn HI (plus "
            f"agents+N) must be at most {start + MAX_SPARES}",
            key="--events",
        )
    return need


# --------------------------------------------------------------------------------- options


@dataclass(frozen=True)
class RunOptions:
    """Everything that defines a run (with the scenario); recorded in the result."""

    scenario: str
    """A shipped scenario's name (``pgswarm/assets/scenarios/``), a scenario folder or its
    scenario.yaml."""
    world: WorldName = "flat"
    """World backend: 'flat' (the fast 2D world), 'twin' (MuJoCo LoCoBots) or 'hardware' (the
    robots of ``fleet`` over DDS: real LoCoBots or `pgswarm twin serve`'s;
    :class:`pgswarm.hardware.dds_world.DdsWorld`)."""
    fleet: str | None = None
    """The fleet file of the 'hardware' world (e.g. hardware/fleet_twin.yaml); None otherwise."""
    layout: str | None = None
    """None for 'large' in the flat world when the scenario has it (the paper's simulation
    sizes), else (and in the twin) the scenario's default layout."""
    agents: int | None = None
    """Robot count at the start; None for the layout's."""
    seed: int = 0
    """Base seed: the world, every agent, the radio and the events draw from seeds split off it."""
    bricks_per_area: int | None = None
    """None for the layout's sizes, else every area holds K and there are K bricks a colour."""
    events: tuple[str, ...] = ()
    """``--events`` specs (see the module doc)."""
    max_ticks: int = 100_000
    """Give up after this many ticks."""
    radio_range: float = 1.0
    """The simulated radio's range [m]."""
    radio_loss: float = 0.0
    """Probability that the radio drops a message."""
    radio_delay: int = 0
    """Radio latency [ticks]."""
    p_switch_groups: float | None = None
    """The executive's P_switchGroups; None for its default."""
    group_assignment: str = "random"
    """How agents pick their group in a step (see pgswarm.executive.Agent)."""
    sensor_window: int | None = 1
    """Once the external sensor has reached an agent it keeps reporting for this many ticks (1,
    the default: one report, to the agents in range at that tick; None: until the run ends).
    One report was the most reliable in 24-run trials (1 run failed; with continuous reports 3
    finished believing a row was complete that was not)."""
    perception: Perception = "oracle"
    """The twin's perception level (one of PERCEPTION_LEVELS; the flat world has none)."""
    period: int | None = None
    """Deliveries are counted per period of this many ticks; None: the churn event's period,
    else DEFAULT_PERIOD."""


@dataclass
class RunResult:
    """The outcome of a run; :meth:`to_json` gives the result file (deterministic by seed).

    outcome: how the run ended (see :data:`Outcome`); completed: outcome == 'completed', i.e.
    every agent is done and the world holds the goal; world_goal: the initial plan's effects
    hold in the world (ground truth; None when the world cannot tell); agents_done: every agent
    believes the goal reached; ticks: ticks run (to the end of the run); dt: tick [s]; deliveries: successes
    reported by behaviours (tokens), by destination and colour; periods: deliveries per period
    with the agent count during it; replans: replans summed over every agent that ran;
    agreement: the final epochs and plans of the agents; events: what the run's events did.
    """

    scenario: str
    layout: str
    world: str
    fidelity: str
    seed: int
    options: dict[str, Any]
    outcome: Outcome
    completed: bool
    agents_done: bool
    ticks: int
    dt: float
    agents_initial: int
    agents_final: int
    deliveries_total: int
    deliveries: dict[str, dict[str, int]]
    periods: list[dict[str, int]]
    replans: int
    agreement: dict[str, Any]
    events: list[dict[str, Any]]
    area_counts: dict[str, dict[str, int]]
    log: list[dict[str, Any]] = field(default_factory=list)
    world_goal: bool | None = None
    world_state: World | None = field(default=None, repr=False, compare=False)
    """The world at the end of the run (for drawing); not part of the JSON."""

    def to_dict(self) -> dict[str, Any]:
        """Plain-data view (JSON-ready), without world_state."""
        return {
            f.name: getattr(self, f.name)
            for f in dataclasses.fields(self)
            if f.name != "world_state"
        }

    def to_json(self) -> str:
        """The result as JSON text (sorted keys, so identical runs give identical text)."""
        return json.dumps(self.to_dict(), indent=1, sort_keys=True)

    def write(self, path: str | Path) -> Path:
        """Write :meth:`to_json` to path atomically (parents created); returns the path."""
        from pgswarm.results import atomic_write_text

        return atomic_write_text(path, self.to_json() + "\n")

    def plans(self) -> list[str]:
        """The distinct plan texts of the log, in order of first appearance."""
        seen: dict[str, None] = {}
        for e in self.log:
            if e["kind"] == "plan":
                seen.setdefault(e["detail"].split(" ", 1)[1], None)
        return list(seen)


# ---------------------------------------------------------------------------------- wiring


def prepare_scenario(scenario: Scenario, layout_name: str, bricks_per_area: int | None) -> Scenario:
    """The scenario with its layout resized to ``bricks_per_area`` (None: unchanged).

    Every area gets capacity K and the layout K bricks of each of its colours, so area sizes
    (the completion criteria) and brick counts stay equal.
    """
    if bricks_per_area is None:
        return scenario
    if bricks_per_area < 1:
        raise ConfigError(
            f"bricks per area must be >= 1, got {bricks_per_area}", key="--bricks-per-area"
        )
    lay = scenario.layout(layout_name)
    areas = {n: dataclasses.replace(a, capacity=bricks_per_area) for n, a in lay.areas.items()}
    for area in areas.values():
        why = slot_fit_error(area)
        if why is not None:
            raise ConfigError(
                f"area {area.name} of layout '{layout_name}': {why}", key="--bricks-per-area"
            )
    bricks = dict.fromkeys(lay.bricks, bricks_per_area)
    new = dataclasses.replace(lay, areas=areas, bricks=bricks)
    return dataclasses.replace(scenario, layouts={**scenario.layouts, layout_name: new})


class _Counted:
    """Wraps a behaviour to count its successes (the run's deliveries)."""

    __slots__ = ("_inner", "_key", "_sink", "name", "observed", "removed", "short")

    def __init__(self, inner: Behavior, key: tuple[str, str], sink: list[tuple[str, str]]):
        self._inner = inner
        self._key = key
        self._sink = sink
        self.name = inner.name
        observed = getattr(inner, "observed", None)
        if observed is not None:
            self.observed = observed  # the executive reads the behaviour's observations
        removed = getattr(inner, "removed", None)
        if removed is not None:
            self.removed = removed  # and the bricks it took out of rows
        short = getattr(inner, "short", None)
        if short is not None:
            self.short = short  # and the rows it saw short

    @property
    def inner(self) -> Behavior:
        """The behaviour counted (e.g. for its phase)."""
        return self._inner

    def tick(self) -> Status:
        status = self._inner.tick()
        if status is Status.SUCCESS:
            self._sink.append(self._key)
        return status

    def stop(self) -> None:
        self._inner.stop()


def _counting(factory: BehaviorFactory, sink: list[tuple[str, str]]) -> BehaviorFactory:
    def make(name: str, params: Mapping[str, str]) -> Behavior:
        if name != "collect":  # (inspect_rows: its success is no delivery)
            return factory(name, params)
        key = (params.get("destination", name), params.get("item", ""))
        return _Counted(factory(name, params), key, sink)

    return make


def _collect_checks(
    program: SwarmProgram, actions: Iterable[Action], key: str
) -> dict[tuple[str, str], bool]:
    """{(area, colour): full?} that ``actions``, done in order, leave in the world: a fill
    leaves the area full of the item, an emptying none of it (a later action's check
    replaces an earlier one's). Raises ConfigError for a behaviour other than collect."""
    checks: dict[tuple[str, str], bool] = {}
    for action in actions:
        ground = program.mappings.ground_action(action)
        params = ground.params
        if ground.behavior != "collect":
            raise ConfigError(f"cannot tell when '{ground.behavior}' is done in the world", key=key)
        if params["source"] != FIELD:
            checks[(params["source"], params["item"])] = False
        if params["destination"] != FIELD:
            checks[(params["destination"], params["item"])] = True
    return checks


def _counts_check(
    program: SwarmProgram, checks: Mapping[tuple[str, str], bool]
) -> Callable[[Mapping[tuple[str, str], int]], bool]:
    sizes = program.area_sizes

    def done(counts: Mapping[tuple[str, str], int]) -> bool:
        return all(
            (counts[(a, c)] >= sizes[a]) if full else (counts[(a, c)] == 0)
            for (a, c), full in checks.items()
        )

    return done


def _step_done_fn(program: SwarmProgram, k: int) -> Callable[[Mapping[tuple[str, str], int]], bool]:
    """Whether steps 1..k of the initial plan are complete in the world's area counts."""
    plan = program.plan_for(program.problem.initial)
    if plan is None or k > len(plan.steps):
        n = 0 if plan is None else len(plan.steps)
        raise ConfigError(f"event step {k}: the initial plan has {n} steps", key="--events")
    actions = [a for step in plan.steps[:k] for a in step.actions]
    return _counts_check(program, _collect_checks(program, actions, "--events"))


class _Swarm:
    """The run's agents, robots and radio ports; adds and removes them together."""

    def __init__(self, world: World, program: SwarmProgram, radio: Radio, opts: RunOptions):
        self.world = world
        self.program = program
        self.radio = radio
        self.opts = opts
        self.log = EventLog(enabled=True)
        self.sink: list[tuple[str, str]] = []
        self.agents: dict[str, Agent] = {}  # in the order they joined
        self.next_index = 0
        self.retired_replans = 0
        self.rng = np.random.default_rng(np.random.SeedSequence([opts.seed, 2]))

    def adopt(self, robot_id: str) -> None:
        """Give robot ``robot_id`` of the world an agent and a radio port."""
        index = self.next_index
        self.next_index += 1
        seq = np.random.SeedSequence([self.opts.seed, 1, index])
        skills = self.world.robot(robot_id)
        factory = _counting(make_factory(skills, int(seq.generate_state(1)[0])), self.sink)
        kwargs: dict[str, Any] = {
            "group_assignment": self.opts.group_assignment,
            "inspect_goal": True,
        }
        if self.opts.p_switch_groups is not None:
            kwargs["p_switch_groups"] = self.opts.p_switch_groups
        self.agents[robot_id] = Agent(
            robot_id,
            self.program,
            factory,
            index=index,
            seed=self.opts.seed,
            log=self.log,
            **kwargs,
        )
        self.radio.port(robot_id)

    def add(self, n: int = 1) -> tuple[list[dict[str, Any]], str | None]:
        """Bring up to n new robots into the world, each with an agent. Returns what joined
        (``{"id": ..., "at": [x, y]}``, where it entered [m]) and why the rest did not (None:
        all joined): the world can add no more robots (``no spare robot``), or it refused one
        now (its message, e.g. no free entry spot)."""
        joined: list[dict[str, Any]] = []
        for _ in range(n):
            if not self.world.can_add_robots:
                return joined, "no spare robot"
            try:
                robot_id = self.world.add_robot()
            except PgswarmError as exc:
                return joined, str(exc)
            self.adopt(robot_id)
            x, y = self.world.positions()[robot_id]
            joined.append({"id": robot_id, "at": [round(x, 3), round(y, 3)]})
        return joined, None

    def remove(self, robot_id: str) -> None:
        agent = self.agents.pop(robot_id)
        agent.stop()  # its behaviour leaves the robot safe (halted) before it leaves the world
        self.retired_replans += agent.replans
        self.radio.remove(robot_id)
        self.world.remove_robot(robot_id)

    def replans(self) -> int:
        """Replans so far, summed over every agent that ran (removed ones included)."""
        return self.retired_replans + sum(a.replans for a in self.agents.values())

    def remove_random(self, n: int) -> list[str]:
        """Remove n agents (at most all), each drawn uniformly from those in the run; returns
        their ids."""
        removed = []
        for _ in range(min(n, len(self.agents))):
            ids = list(self.agents)
            removed.append(ids[int(self.rng.integers(len(ids)))])
            self.remove(removed[-1])
        return removed


# ----------------------------------------------------------------------------- event hooks


class EventHook:
    """A run event's lifecycle (after dm_control's composer Task hooks): ``before_tick`` runs
    at the start of every tick, ``waiting`` holds the run open while the event still has
    something to do, and ``after_run`` closes its record when the run ends."""

    def before_tick(self, run: _Run, now: int) -> None:
        """Act at the start of tick ``now`` (before the agents tick)."""

    def waiting(self, now: int) -> bool:
        """Whether the run must go on for this event although every agent is done."""
        return False

    def after_run(self, run: _Run, ticks: int) -> None:
        """The run ended after ``ticks`` ticks."""


class _Churn(EventHook):
    """The robustness experiment: every ``period`` ticks, one random agent more or fewer."""

    def __init__(self, spec: ChurnEvent):
        self.spec = spec

    def before_tick(self, run: _Run, now: int) -> None:
        spec, swarm = self.spec, run.swarm
        if now == 0 or now % spec.period != 0:
            return
        n = len(swarm.agents)
        if spec.double:
            up = n * 2 <= spec.hi and (n // 2 < spec.lo or swarm.rng.random() < 0.5)
            target = n * 2 if up else max(spec.lo, n // 2)
        else:
            up = n + 1 <= spec.hi and (n - 1 < spec.lo or swarm.rng.random() < 0.5)
            target = n + 1 if up else n - 1
        target = min(max(target, spec.lo), spec.hi)
        record: dict[str, Any] = {"kind": "churn", "tick": now}
        if target > n:
            joined, refused = swarm.add(target - n)
            record["joined"] = joined
            if refused is not None:
                record["refused"] = refused
        elif target < n:
            record["removed"] = swarm.remove_random(n - target)
        record["agents"] = len(swarm.agents)
        run.applied.append(record)


class _Counts(EventHook):
    """``agents+N@tickT`` / ``agents-N@tickT``, in tick order."""

    def __init__(self, specs: Sequence[CountEvent]):
        self.queue = sorted((e.tick, e.delta) for e in specs)

    def before_tick(self, run: _Run, now: int) -> None:
        while self.queue and self.queue[0][0] <= now:
            _tick, delta = self.queue.pop(0)
            record: dict[str, Any] = {"kind": "agents", "tick": now}
            if delta > 0:
                joined, refused = run.swarm.add(delta)
                record["joined"] = joined
                if refused is not None:
                    record["refused"] = refused
            else:
                record["removed"] = run.swarm.remove_random(-delta)
            record["agents"] = len(run.swarm.agents)
            run.applied.append(record)


class _Entering(EventHook):
    """The twin's joining robots drive in before their agents start (the loop ticks no agent
    while :attr:`pgswarm.sim.twin_world.TwinWorld.entering` holds its robot): records
    ``{"kind": "entered", "tick": ..., "id": ..., "at": [x, y]}`` once each is inside, and
    copies the world's operator acts and gate moves (its ``acts``) as ``{"kind": "operator",
    "tick": ..., "act": ..., ...}``."""

    def __init__(self) -> None:
        self.pending: set[str] = set()
        self.acts_seen = 0

    def before_tick(self, run: _Run, now: int) -> None:
        acts: list[dict[str, Any]] = getattr(run.world, "acts", [])
        for act in acts[self.acts_seen :]:
            run.applied.append({"kind": "operator", **act})
        self.acts_seen = len(acts)
        entering = _entering(run.world)
        for robot_id in sorted(self.pending - set(entering)):
            if robot_id in run.swarm.agents:
                x, y = run.world.positions()[robot_id]
                run.applied.append(
                    {
                        "kind": "entered",
                        "tick": now,
                        "id": robot_id,
                        "at": [round(x, 3), round(y, 3)],
                    }
                )
        self.pending = set(entering)

    def after_run(self, run: _Run, ticks: int) -> None:
        self.before_tick(run, ticks)


def _entering(world: World) -> Mapping[str, object]:
    """Robots of ``world`` still driving in (the twin's :attr:`entering`; other worlds' robots
    join at once)."""
    entering: Mapping[str, object] = getattr(world, "entering", {})
    return entering


@dataclass
class _PendingRemoval:
    """One remove-COLOUR event in a run: its trigger check and what has happened so far."""

    event: RemoveEvent
    check: Callable[[Mapping[tuple[str, str], int]], bool] | None
    """Whether the trigger step is complete in the world's counts; None for a tick trigger."""
    fired: int | None = None
    """The tick at which the bricks were taken out, or None."""
    notified: int | None = None
    """The tick of the sensor's first report after that, or None."""

    def due(self, now: int) -> bool:
        """Whether the sensor should be reporting this removal at tick ``now``."""
        return self.fired is not None and now >= self.fired + self.event.delay


class _Adaptability(EventHook):
    """The remove-COLOUR events and the external sensor that reports them."""

    def __init__(self, removals: list[_PendingRemoval], layout: Layout, run_dt: float):
        assert layout.sensor is not None
        self.removals = removals
        self.sensor = layout.sensor
        self.sensor_period = max(1, round(SENSOR_PERIOD / run_dt))
        self.patience = max(1, round(NOTIFY_PATIENCE / run_dt))
        self.sensor_on = False
        self.delivered_seen = 0

    def before_tick(self, run: _Run, now: int) -> None:
        world = run.world
        changed = len(world.deliveries) != self.delivered_seen
        self.delivered_seen = len(world.deliveries)
        counts = None
        window = run.opts.sensor_window
        for p in self.removals:
            ev = p.event
            if p.fired is None:
                if p.check is None:
                    fire = now >= ev.trigger[1]
                else:
                    fire = changed and p.check(counts := counts or world.area_counts())
                if fire:
                    moved = world.remove_from_areas(ev.colour)
                    p.fired = now
                    counts = None
                    run.applied.append(
                        {
                            "kind": "remove",
                            "colour": ev.colour,
                            "trigger": f"{ev.trigger[0]}{ev.trigger[1]}",
                            "tick": now,
                            "bricks": moved,
                        }
                    )
            elif p.due(now):
                self.sensor_on = window is None or (p.notified is None or now < p.notified + window)
        if self.sensor_on and now % self.sensor_period == 0:
            near = world.agents_near(self.sensor.position, self.sensor.range)
            if near:
                reading = SensorReading(now, world.area_counts())
                for agent_id in near:
                    run.swarm.agents[agent_id].sense_external(reading)
                for p in self.removals:
                    if p.fired is not None and p.notified is None:
                        p.notified = now
                        run.applied.append(
                            {
                                "kind": "notify",
                                "tick": now,
                                "agents": len(near),
                                "of": p.event.colour,
                            }
                        )

    def waiting(self, now: int) -> bool:
        """A removal has yet to fire, or its notification is due and may still reach (within
        ``patience`` ticks of becoming due)."""
        for p in self.removals:
            if p.fired is None:
                return True
            if p.notified is None and now < p.fired + p.event.delay + self.patience:
                return True
        return False

    def after_run(self, run: _Run, ticks: int) -> None:
        for p in self.removals:
            if p.fired is not None and p.notified is None:
                run.applied.append({"kind": "notify-missed", "tick": ticks, "of": p.event.colour})


class _Periods(EventHook):
    """Deliveries per period of ``length`` ticks, with the agent count at the period's start."""

    def __init__(self, length: int, agents: int):
        self.length = length
        self.rows: list[dict[str, int]] = []
        self.start, self.agents, self.base = 0, agents, 0

    def before_tick(self, run: _Run, now: int) -> None:
        if now > 0 and now % self.length == 0:
            delivered = len(run.swarm.sink)
            self._close(now, delivered)
            self.start, self.agents, self.base = now, len(run.swarm.agents), delivered

    def after_run(self, run: _Run, ticks: int) -> None:
        self._close(ticks, len(run.swarm.sink))

    def _close(self, end: int, delivered: int) -> None:
        self.rows.append(
            {
                "start": self.start,
                "end": end,
                "agents": self.agents,
                "deliveries": delivered - self.base,
            }
        )


@dataclass
class _Run:
    """One run being ticked: what :func:`build` made, and what the events did."""

    opts: RunOptions
    scenario: Scenario
    layout_name: str
    program: SwarmProgram
    world: World
    radio: Radio
    swarm: _Swarm
    hooks: list[EventHook]
    """In the order they act each tick: agent-count events, period bookkeeping, removals."""
    periods: _Periods
    applied: list[dict[str, Any]] = field(default_factory=list)


def _make_world(opts: RunOptions, layout: Layout, robots: int, seed: int, spares: int = 0) -> World:
    """The world backend named by ``opts.world`` with ``robots`` robots; the twin also with
    ``spares`` parked spare robots (at most its MAX_SPARES) for the robots that may join."""
    if opts.world == "hardware":
        from pgswarm.hardware.dds_world import DdsWorld  # imports cyclonedds: hardware only

        return DdsWorld.from_options(
            opts.fleet,
            opts.scenario,
            layout,
            robots,
            seed,
            opts.perception,
            opts.radio_range,
            opts.events,
        )
    if opts.world == "twin":
        from pgswarm.sim.twin_world import MAX_SPARES, TwinWorld  # imports MuJoCo: twin only

        return TwinWorld(
            layout,
            robots=robots,
            seed=seed,
            perception=opts.perception,
            spares=min(spares, MAX_SPARES),
        )
    from pgswarm.flat import FlatWorld

    return FlatWorld(layout, seed=seed, robots=robots)


def _check_events_and_sizes(
    opts: RunOptions,
    events: Sequence[Event],
    scenario: Scenario,
    layout_name: str,
    program: SwarmProgram,
    n_agents: int,
) -> None:
    """Refuse, before anything is built: an event tick beyond ``max_ticks``; more robots than
    fit the field (or :data:`MAX_AGENTS`); fewer bricks of a colour than the areas the initial
    plan fills with it hold."""
    limit = opts.max_ticks
    for e in events:
        if isinstance(e, CountEvent):
            tick, what = e.tick, f"agents{e.delta:+d}@tick{e.tick}"
        elif isinstance(e, ChurnEvent):
            tick, what = e.period, f"churn period {e.period}"
        else:
            tick = (e.trigger[1] if e.trigger[0] == "tick" else 0) + e.delay
            what = f"remove-{e.colour}@{e.trigger[0]}{e.trigger[1]}+{e.delay}"
        if tick >= limit:
            raise ConfigError(
                f"event '{what}' falls at tick {tick}, beyond the run's --max-ticks {limit}",
                key="--events",
            )
    layout = scenario.layout(layout_name)
    width, depth = layout.field.size
    diameter = 2 * BASE_RADIUS
    fit = min(MAX_AGENTS, int(width // diameter) * int(depth // diameter))
    most = n_agents + sum(e.delta for e in events if isinstance(e, CountEvent) and e.delta > 0)
    churn_hi = max((e.hi for e in events if isinstance(e, ChurnEvent)), default=0)
    for count, key in ((n_agents, "--agents"), (max(most, churn_hi), "--events")):
        if count > fit:
            raise ConfigError(
                f"{count} robots do not fit the field of layout '{layout_name}' "
                f"({width:g} x {depth:g} m holds at most {fit} robots of radius "
                f"{BASE_RADIUS} m)",
                key=key,
            )
    plan = program.plan_for(program.problem.initial)
    if plan is None:
        return
    sizes = program.area_sizes
    filled: dict[str, dict[str, int]] = {}  # colour -> area -> capacity, as the plan goes
    for step in plan.steps:
        for action in step.actions:
            params = program.mappings.ground_action(action).params
            item, dest, src = params.get("item"), params.get("destination"), params.get("source")
            if item is None:
                continue
            if src is not None and src in sizes:
                filled.setdefault(item, {}).pop(src, None)
            if dest is not None and dest in sizes:
                filled.setdefault(item, {})[dest] = sizes[dest]
            need = sum(filled.get(item, {}).values())
            have = layout.bricks.get(item, 0)
            if need > have:
                raise ConfigError(
                    f"{have} {item} bricks cannot fill {', '.join(sorted(filled[item]))} "
                    f"(capacity {need} in all)",
                    scenario.directory / "scenario.yaml",
                    f"layouts.{layout_name}.bricks.{item}",
                )


def build(opts: RunOptions) -> _Run:
    """Check the options and build the run: world, agents, radio, event hooks.

    Raises:
        ConfigError: unknown world, layout, perception or scenario; bad events or options.
    """
    if opts.world not in WORLDS:
        raise ConfigError(f"unknown world '{opts.world}'; worlds: {choices(WORLDS)}", key="--world")
    if opts.perception not in PERCEPTION_LEVELS:
        raise ConfigError(
            f"unknown perception '{opts.perception}'; levels: {choices(PERCEPTION_LEVELS)}",
            key="--perception",
        )
    if isinstance(opts.seed, bool) or not 0 <= opts.seed <= SEED_MAX:
        raise ConfigError(f"must be an integer in 0..{SEED_MAX}, got {opts.seed}", key="--seed")
    events = parse_events(opts.events)
    base = load_scenario(opts.scenario)
    layout_name = opts.layout
    if layout_name is None:
        large = "large" in base.layouts and opts.world == "flat"
        layout_name = "large" if large else base.default_layout
    base.layout(layout_name)  # validates the name
    scenario = prepare_scenario(base, layout_name, opts.bricks_per_area)
    layout = scenario.layout(layout_name)
    program = SwarmProgram.from_scenario(scenario, layout_name)
    n_agents = layout.robots if opts.agents is None else opts.agents
    if n_agents < 1:
        raise ConfigError(f"need at least one agent, got {n_agents}", key="--agents")
    if opts.max_ticks < 1:
        raise ConfigError(f"max ticks must be >= 1, got {opts.max_ticks}", key="--max-ticks")
    _check_events_and_sizes(opts, events, scenario, layout_name, program, n_agents)
    removes = [e for e in events if isinstance(e, RemoveEvent)]
    if removes and layout.sensor is None:
        raise ConfigError(
            f"remove events need an external sensor, and layout '{layout_name}' of "
            f"'{scenario.name}' has none",
            key="--events",
        )
    pending = [
        _PendingRemoval(e, _step_done_fn(program, e.trigger[1]) if e.trigger[0] == "step" else None)
        for e in removes
    ]
    world_seed = int(np.random.SeedSequence([opts.seed, 0]).generate_state(1)[0])
    spares = spares_needed(events, opts.max_ticks)
    if opts.world == "twin":
        spares = _twin_spares(events, n_agents, spares)
    world = _make_world(opts, layout, n_agents, world_seed, spares)
    if not world.can_add_robots and any(_adds(e) for e in events):
        raise ConfigError(
            f"the {opts.world} world cannot add agents during a run (churn, agents+N); use "
            "--world flat for those events",
            key="--events",
        )
    radio = Radio(opts.radio_range, opts.radio_loss, opts.radio_delay, seed=opts.seed)
    swarm = _Swarm(world, program, radio, opts)
    for robot_id in world.robot_ids:
        swarm.adopt(robot_id)
    churn = next((e for e in events if isinstance(e, ChurnEvent)), None)
    hooks: list[EventHook] = []
    if churn is not None:
        hooks.append(_Churn(churn))
    counts = [e for e in events if isinstance(e, CountEvent)]
    if counts:
        hooks.append(_Counts(counts))
    if spares and opts.world == "twin":
        hooks.insert(0, _Entering())
    length = opts.period or (churn.period if churn is not None else DEFAULT_PERIOD)
    periods = _Periods(length, len(swarm.agents))
    hooks.append(periods)
    if pending:
        hooks.append(_Adaptability(pending, layout, world.dt))
    return _Run(opts, scenario, layout_name, program, world, radio, swarm, hooks, periods)


def _goal_check(program: SwarmProgram) -> Callable[[Mapping[tuple[str, str], int]], bool] | None:
    """Whether the world's area counts hold the goal: the initial plan's effects, and each
    goal atom that the initial state already holds as well (its achiever's check: area1
    contains red is area1 full of red, whether or not the plan fills it); None when the
    world cannot tell (no plan, a behaviour whose effect the counts do not show, or a goal
    atom no action achieves in one way)."""
    plan = program.plan_for(program.problem.initial)
    if plan is None:
        return None
    try:
        checks = _collect_checks(program, [a for s in plan.steps for a in s.actions], "goal")
        grounded = ground_task(program.problem).actions
        for atom in sorted(program.problem.goal_pos):
            achieved = {
                key: full
                for ground in grounded
                if atom in ground.add
                for key, full in _collect_checks(program, [ground.action], "goal").items()
                if full
            }
            if len(achieved) != 1:
                return None
            key = next(iter(achieved))
            checks.setdefault(key, True)
    except ConfigError:
        return None
    return _counts_check(program, checks)


@dataclass(frozen=True)
class ProgressInfo:
    """What a progress display shows of a run, every 100 ticks (see :func:`loop`).

    bricks_laid: bricks in the areas' slots now (each area counted up to its capacity);
    bricks_goal: the areas' total capacity (the shipped goals fill every area); step: the plan
    step most agents work on, 1-based (0: no plan yet); steps: that plan's length.
    """

    tick: int
    max_ticks: int
    deliveries: int
    agents: int
    bricks_laid: int
    bricks_goal: int
    step: int
    steps: int

    @classmethod
    def of(cls, run: _Run, tick: int) -> ProgressInfo:
        """The progress of ``run`` at ``tick``."""
        sizes = run.world.layout.area_sizes()
        laid: dict[str, int] = {}
        for (area, _), n in run.world.area_counts().items():
            laid[area] = laid.get(area, 0) + n
        steps: dict[tuple[int, int], int] = {}
        for agent in run.swarm.agents.values():
            if agent.plan is not None:
                n_steps = len(agent.plan.steps)
                key = (min(agent.step_index + 1, n_steps), n_steps)
                steps[key] = steps.get(key, 0) + 1
        step, n_steps = max(steps, key=lambda k: (steps[k], k)) if steps else (0, 0)
        return cls(
            tick=tick,
            max_ticks=run.opts.max_ticks,
            deliveries=len(run.swarm.sink),
            agents=len(run.swarm.agents),
            bricks_laid=sum(min(n, sizes.get(a, n)) for a, n in laid.items()),
            bricks_goal=sum(sizes.values()),
            step=step,
            steps=n_steps,
        )


def loop(run: _Run, progress: Callable[[ProgressInfo], None] | None = None) -> tuple[Outcome, int]:
    """Tick the run until it ends (see :data:`Outcome`) or ``opts.max_ticks``.

    The run ends when no agent is left, when every agent is done and no event waits (completed
    if the world holds the goal, else goal_not_held), or in a replanning storm.
    progress: called with a :class:`ProgressInfo` every 100 ticks.
    Returns (outcome, ticks run). Ctrl-C (KeyboardInterrupt) ends it as 'interrupted'.
    """
    swarm, world, radio = run.swarm, run.world, run.radio
    goal = _goal_check(run.program)
    now = 0
    storm_replans, storm_delivered = 0, 0
    try:
        for now in range(run.opts.max_ticks):
            for hook in run.hooks:
                hook.before_tick(run, now)
            if not swarm.agents:
                return "no_agents", now + 1
            entering = _entering(world)
            for agent_id, agent in swarm.agents.items():
                if agent_id not in entering:  # a twin robot still driving in waits to start
                    agent.tick(radio.port(agent_id), now)
            world.step()
            radio.deliver(world.positions(), now)
            if progress is not None and now % 100 == 0:
                progress(ProgressInfo.of(run, now))
            if all(a.done for a in swarm.agents.values()) and not any(
                h.waiting(now) for h in run.hooks
            ):
                held = goal is None or goal(world.area_counts())
                return ("completed" if held else "goal_not_held"), now + 1
            if now % STORM_WINDOW == STORM_WINDOW - 1:
                replans = swarm.replans()
                delivered = len(world.deliveries)
                storm = replans - storm_replans > STORM_REPLANS * len(swarm.agents)
                if storm and delivered == storm_delivered:
                    return "replan_storm", now + 1
                storm_replans, storm_delivered = replans, delivered
    except KeyboardInterrupt:
        return "interrupted", now + 1
    return "tick_limit", now + 1


def summarise(run: _Run, outcome: Outcome, ticks: int) -> RunResult:
    """The run's result after ``ticks`` ticks that ended as ``outcome``."""
    for hook in run.hooks:
        hook.after_run(run, ticks)
    program, world, swarm, opts = run.program, run.world, run.swarm, run.opts
    goal = _goal_check(program)
    world_goal = None if goal is None else goal(world.area_counts())
    deliveries: dict[str, dict[str, int]] = {}
    for dest, colour in swarm.sink:
        by = deliveries.setdefault(dest, {})
        by[colour] = by.get(colour, 0) + 1
    epochs: dict[str, int] = {}
    plans: dict[str, int] = {}
    for agent in swarm.agents.values():
        epochs[agent.epoch] = epochs.get(agent.epoch, 0) + 1
        text = "" if agent.plan is None else plan_text(agent.plan)
        plans[text] = plans.get(text, 0) + 1
    area_counts: dict[str, dict[str, int]] = {}
    for (area, colour), n in world.area_counts().items():
        if n:
            area_counts.setdefault(area, {})[colour] = n
    options = dataclasses.asdict(opts)
    options["events"] = list(opts.events)
    return RunResult(
        scenario=run.scenario.name,
        layout=run.layout_name,
        world=opts.world,
        fidelity=world.fidelity,
        seed=opts.seed,
        options=options,
        outcome=outcome,
        completed=outcome == "completed",
        agents_done=bool(swarm.agents) and all(a.done for a in swarm.agents.values()),
        ticks=ticks,
        dt=world.dt,
        agents_initial=opts.agents if opts.agents is not None else world.layout.robots,
        agents_final=len(swarm.agents),
        deliveries_total=len(swarm.sink),
        deliveries=deliveries,
        periods=run.periods.rows,
        replans=swarm.replans(),
        agreement={
            "agreed": len(epochs) == 1,
            "epochs": epochs,
            "plans": plans,
            "done": sum(a.done for a in swarm.agents.values()),
            "agents": len(swarm.agents),
        },
        events=run.applied,
        area_counts=area_counts,
        log=[e._asdict() for e in swarm.log.events if e.kind in LOGGED_KINDS],
        world_goal=world_goal,
        world_state=world,
    )


def run(
    opts: RunOptions,
    progress: Callable[[ProgressInfo], None] | None = None,
) -> RunResult:
    """Run one scenario until it ends (see :data:`Outcome`): :func:`build`, :func:`loop`,
    :func:`summarise`. Ctrl-C during the loop gives a result with outcome 'interrupted'.

    progress: called with a :class:`ProgressInfo` every 100 ticks (e.g. for a tqdm bar).

    Raises:
        ConfigError: unknown world, layout or scenario; bad events or options.
    """
    built = build(opts)
    outcome, ticks = loop(built, progress)
    return summarise(built, outcome, ticks)


def default_json_path(result: RunResult | _Run) -> Path:
    """out/run_<scenario>_<layout>_<world>_n<agents>_s<seed>[_<events>]_<options hash>.json
    (under the working dir): runs with different events or options get different names.

    result: a finished run's result, or a built run (the same name, known before it runs).
    """
    import hashlib

    if isinstance(result, RunResult):
        scenario, layout, world = result.scenario, result.layout, result.world
        agents, seed, options = result.agents_initial, result.seed, dict(result.options)
    else:
        scenario, layout, world = result.scenario.name, result.layout_name, result.opts.world
        agents, seed = len(result.swarm.agents), result.opts.seed
        options = dataclasses.asdict(result.opts)
    options["events"] = list(options.get("events", ()))
    if options.get("fleet") is None:
        options.pop("fleet", None)  # names of flat and twin runs as before the hardware world
    digest = hashlib.sha256(json.dumps(options, sort_keys=True).encode()).hexdigest()[:8]
    events = "_".join(options["events"])
    slug = re.sub(r"[^A-Za-z0-9@+.-]+", "-", events)[:48].strip("-")
    return Path("out") / (
        f"run_{scenario}_{layout}_{world}_n{agents}_s{seed}{'_' + slug if slug else ''}"
        f"_{digest}.json"
    )
