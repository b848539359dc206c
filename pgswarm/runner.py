"""The one module that wires a run: world, one executive Agent per robot, radio, sensor, events.

:func:`run` builds the world from a scenario layout, an :class:`pgswarm.executive.Agent` per
robot (its behaviours bound to that robot's skills), the simulated radio and the run's event log,
then ticks them until every agent is done (or a tick limit) and returns a :class:`RunResult`.
Per tick: scheduled events, external sensor report, every agent's tick (in index order), one
world step, radio delivery.

Events (``--events``; several may be given, comma-separated or repeated):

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

A removed robot's agent is stopped first (its behaviour halts the robot), and its carried brick
is put back in the field (as an operator would).

Worlds: ``flat`` (the fast 2D world, ticks of 0.2 s) and ``twin`` (the MuJoCo twin: LoCoBots
with physics grasping, ticks of the 50 ms control period, perception ``oracle`` or
``camera``). Event ticks
and delays count the world's ticks; the sensor's period (1 s) and a notification's patience
(40 s) are times. The twin builds its robots once, so it refuses events that add agents
(``churn``, ``agents+N``); removals park the robot off the arena.
"""

from __future__ import annotations

import dataclasses
import json
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pgswarm.behaviors.base import Behavior, BehaviorFactory, Status
from pgswarm.behaviors.registry import make_factory
from pgswarm.behaviors.skills import FIELD
from pgswarm.comms import Radio, SensorReading
from pgswarm.errors import ConfigError, choices
from pgswarm.executive import Agent, EventLog, SwarmProgram, plan_text
from pgswarm.flat import FlatWorld
from pgswarm.scenario import BRICK_COLORS, Scenario, load_scenario

if TYPE_CHECKING:  # the twin imports MuJoCo; only twin runs load it
    from pgswarm.sim.twin_world import TwinWorld

    World = FlatWorld | TwinWorld

__all__ = [
    "EVENT_FORMS",
    "WORLDS",
    "ChurnEvent",
    "CountEvent",
    "RemoveEvent",
    "RunOptions",
    "RunResult",
    "default_json_path",
    "parse_events",
    "prepare_scenario",
    "run",
]

WORLDS = ("flat", "twin")
EVENT_FORMS = (
    "remove-COLOUR@stepK[+D]",
    "remove-COLOUR@tickT[+D]",
    "churn:P:LO-HI[:x2]",
    "agents+N@tickT",
    "agents-N@tickT",
)
NOTIFY_PATIENCE = 40.0
"""How long a due sensor notification waits for an agent in range before the run may end [s]."""
SENSOR_PERIOD = 1.0
"""Once switched on, the external sensor reports fresh counts this often [s]."""
PERCEPTION_LEVELS = ("oracle", "camera")
"""Perception levels a twin run offers (the flat world has no perception to choose)."""
LOGGED_KINDS = ("plan", "replan", "adopt", "step", "done", "unsolvable", "observe")
"""Event kinds of the executive's log copied into the result (tokens and switches are not)."""


# ---------------------------------------------------------------------------------- events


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


# --------------------------------------------------------------------------------- options


@dataclass(frozen=True)
class RunOptions:
    """Everything that defines a run (with the scenario); recorded in the result.

    layout: None for 'large' in the flat world when the scenario has it (the paper's simulation
    sizes), else (and in the twin) the scenario's default; perception: the twin's perception
    level (one of PERCEPTION_LEVELS; ignored by the flat world); agents: None for the layout's robot count;
    bricks_per_area: None for the layout's sizes, else every area holds K and there are K bricks
    of each colour; max_ticks: give up after this many ticks; radio_range [m], radio_loss,
    radio_delay [ticks]: the simulated radio; p_switch_groups: None for the executive's default;
    sensor_window: once the external sensor has reached an agent, it keeps reporting for this
    many ticks [ticks] (1, the default: one report, to the agents in range at that tick; None:
    until the run ends). One report was the most reliable in 24-run trials (1 run failed; with
    continuous reports 3 finished believing a row was complete that was not).
    """

    scenario: str
    world: str = "flat"
    layout: str | None = None
    agents: int | None = None
    seed: int = 0
    bricks_per_area: int | None = None
    events: tuple[str, ...] = ()
    max_ticks: int = 100_000
    radio_range: float = 1.0
    radio_loss: float = 0.0
    radio_delay: int = 0
    p_switch_groups: float | None = None
    group_assignment: str = "random"
    sensor_window: int | None = 1
    perception: str = "oracle"


@dataclass
class RunResult:
    """The outcome of a run; :meth:`to_json` gives the result file (deterministic by seed).

    completed: every agent is done (what the swarm believes); world_goal: the initial plan's
    effects hold in the world (ground truth; None when the world cannot tell);
    ticks: ticks run (to completion when completed); dt: tick [s]; deliveries: successes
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
    completed: bool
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
        """Write :meth:`to_json` to path (parents created); returns the path."""
        out = Path(path)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(self.to_json() + "\n")
        return out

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
    bricks = dict.fromkeys(lay.bricks, bricks_per_area)
    new = dataclasses.replace(lay, areas=areas, bricks=bricks)
    return dataclasses.replace(scenario, layouts={**scenario.layouts, layout_name: new})


class _Counted:
    """Wraps a behaviour to count its successes (the run's deliveries)."""

    __slots__ = ("_inner", "_key", "_sink", "name", "observed")

    def __init__(self, inner: Behavior, key: tuple[str, str], sink: list[tuple[str, str]]):
        self._inner = inner
        self._key = key
        self._sink = sink
        self.name = inner.name
        observed = getattr(inner, "observed", None)
        if observed is not None:
            self.observed = observed  # the executive reads the behaviour's observations

    def tick(self) -> Status:
        status = self._inner.tick()
        if status is Status.SUCCESS:
            self._sink.append(self._key)
        return status

    def stop(self) -> None:
        self._inner.stop()


def _counting(factory: BehaviorFactory, sink: list[tuple[str, str]]) -> BehaviorFactory:
    def make(name: str, params: Mapping[str, str]) -> Behavior:
        key = (params.get("destination", name), params.get("item", ""))
        return _Counted(factory(name, params), key, sink)

    return make


def _step_done_fn(program: SwarmProgram, k: int) -> Callable[[Mapping[tuple[str, str], int]], bool]:
    """Whether steps 1..k of the initial plan are complete in the world's area counts."""
    plan = program.plan_for(program.problem.initial)
    if plan is None or k > len(plan.steps):
        n = 0 if plan is None else len(plan.steps)
        raise ConfigError(f"event step {k}: the initial plan has {n} steps", key="--events")
    checks: list[tuple[str, str, bool]] = []  # (area, colour, full?)
    for step in plan.steps[:k]:
        for action in step.actions:
            ground = program.mappings.ground_action(action)
            params = ground.params
            if ground.behavior != "collect":
                raise ConfigError(
                    f"event step {k}: cannot tell when '{ground.behavior}' is done in the world",
                    key="--events",
                )
            if params["destination"] != FIELD:
                checks.append((params["destination"], params["item"], True))
            if params["source"] != FIELD:
                checks.append((params["source"], params["item"], False))
    sizes = program.area_sizes

    def done(counts: Mapping[tuple[str, str], int]) -> bool:
        return all(
            (counts[(a, c)] >= sizes[a]) if full else (counts[(a, c)] == 0) for a, c, full in checks
        )

    return done


class _Swarm:
    """The run's agents, robots and ports; adds and removes them together."""

    def __init__(self, world: World, program: SwarmProgram, radio: Radio, opts: RunOptions):
        self.world = world
        self.prefix = "a" if isinstance(world, FlatWorld) else "r"  # the twin's robot names
        self.program = program
        self.radio = radio
        self.opts = opts
        self.log = EventLog(enabled=True)
        self.sink: list[tuple[str, str]] = []
        self.agents: dict[str, Agent] = {}
        self.next_index = 0
        self.retired_replans = 0

    def add(self) -> str:
        index = self.next_index
        self.next_index += 1
        agent_id = f"{self.prefix}{index}"
        robot = self.world.add_agent(agent_id)
        seq = np.random.SeedSequence([self.opts.seed, 1, index])
        factory = _counting(make_factory(robot, int(seq.generate_state(1)[0])), self.sink)
        kwargs: dict[str, Any] = {"group_assignment": self.opts.group_assignment}
        if self.opts.p_switch_groups is not None:
            kwargs["p_switch_groups"] = self.opts.p_switch_groups
        self.agents[agent_id] = Agent(
            agent_id,
            self.program,
            factory,
            index=index,
            seed=self.opts.seed,
            log=self.log,
            **kwargs,
        )
        self.radio.port(agent_id)
        return agent_id

    def remove(self, agent_id: str) -> None:
        agent = self.agents.pop(agent_id)
        agent.stop()  # its behaviour leaves the robot safe (halted) before it leaves the world
        self.retired_replans += agent.replans
        self.radio.remove(agent_id)
        self.world.remove_agent(agent_id)


def run(
    opts: RunOptions,
    progress: Callable[[int, int, int], None] | None = None,
) -> RunResult:
    """Run one scenario to completion (or opts.max_ticks).

    progress: called as progress(tick, deliveries, agents) every 100 ticks (e.g. a tqdm bar).

    Raises:
        ConfigError: unknown world, layout or scenario; bad events or options.
    """
    if opts.world not in WORLDS:
        raise ConfigError(f"unknown world '{opts.world}'; worlds: {choices(WORLDS)}", key="--world")
    events = parse_events(opts.events)
    twin = opts.world == "twin"
    if twin:
        adds = [e for e in events if isinstance(e, ChurnEvent | CountEvent) and _adds(e)]
        if adds:
            raise ConfigError(
                "the twin builds its robots once and cannot add agents during a run (churn, "
                "agents+N); use --world flat for those events",
                key="--events",
            )
        if opts.perception not in PERCEPTION_LEVELS:
            raise ConfigError(
                f"unknown perception '{opts.perception}'; levels: {choices(PERCEPTION_LEVELS)}",
                key="--perception",
            )
    base = load_scenario(opts.scenario)
    layout_name = opts.layout
    if layout_name is None:
        large = "large" in base.layouts and not twin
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
    removes = [e for e in events if isinstance(e, RemoveEvent)]
    if removes and layout.sensor is None:
        raise ConfigError(
            f"remove events need an external sensor, and layout '{layout_name}' of "
            f"'{scenario.name}' has none",
            key="--events",
        )
    world_seed = int(np.random.SeedSequence([opts.seed, 0]).generate_state(1)[0])
    world: World
    if twin:
        from pgswarm.sim.twin_world import TwinWorld

        world = TwinWorld(layout, robots=n_agents, seed=world_seed, perception=opts.perception)
    else:
        world = FlatWorld(layout, seed=world_seed)
    sensor_period = max(1, round(SENSOR_PERIOD / world.dt))
    notify_patience = max(1, round(NOTIFY_PATIENCE / world.dt))
    radio = Radio(opts.radio_range, opts.radio_loss, opts.radio_delay, seed=opts.seed)
    swarm = _Swarm(world, program, radio, opts)
    rng = np.random.default_rng(np.random.SeedSequence([opts.seed, 2]))
    for _ in range(n_agents):
        swarm.add()

    churn = next((e for e in events if isinstance(e, ChurnEvent)), None)
    period = churn.period if churn is not None else 500
    counts_by_tick = sorted((e.tick, e.delta) for e in events if isinstance(e, CountEvent))
    # Pending removals: [event, step check or None, fired tick or None, notified?]
    pending: list[dict[str, Any]] = []
    for e in removes:
        check = _step_done_fn(program, e.trigger[1]) if e.trigger[0] == "step" else None
        pending.append({"event": e, "check": check, "fired": None, "notified": None})
    applied: list[dict[str, Any]] = []
    periods: list[dict[str, int]] = []
    period_start, period_agents, period_base = 0, len(swarm.agents), 0
    delivered_seen = 0
    sensor_on = False

    def remove_random(n: int, now: int) -> None:
        for _ in range(min(n, len(swarm.agents))):
            ids = sorted(swarm.agents, key=lambda a: int(a[1:]))
            swarm.remove(ids[int(rng.integers(len(ids)))])

    now = 0
    completed = False
    for now in range(opts.max_ticks):
        # Scheduled agent changes.
        if churn is not None and now > 0 and now % churn.period == 0:
            n = len(swarm.agents)
            if churn.double:
                up = n * 2 <= churn.hi and (n // 2 < churn.lo or rng.random() < 0.5)
                target = n * 2 if up else max(churn.lo, n // 2)
            else:
                up = n + 1 <= churn.hi and (n - 1 < churn.lo or rng.random() < 0.5)
                target = n + 1 if up else n - 1
            target = min(max(target, churn.lo), churn.hi)
            if target > n:
                for _ in range(target - n):
                    swarm.add()
            elif target < n:
                remove_random(n - target, now)
            applied.append({"kind": "churn", "tick": now, "agents": len(swarm.agents)})
        while counts_by_tick and counts_by_tick[0][0] <= now:
            _tick, delta = counts_by_tick.pop(0)
            if delta > 0:
                for _ in range(delta):
                    swarm.add()
            else:
                remove_random(-delta, now)
            applied.append({"kind": "agents", "tick": now, "agents": len(swarm.agents)})
        # Period bookkeeping (deliveries per period with the agent count in it).
        if now > 0 and now % period == 0:
            periods.append(
                {
                    "start": period_start,
                    "end": now,
                    "agents": period_agents,
                    "deliveries": len(swarm.sink) - period_base,
                }
            )
            period_start, period_agents, period_base = now, len(swarm.agents), len(swarm.sink)
        # Adaptability: removals and the sensor's notification.
        if pending:
            changed = len(world.deliveries) != delivered_seen
            delivered_seen = len(world.deliveries)
            counts = None
            for p in pending:
                ev: RemoveEvent = p["event"]
                if p["fired"] is None:
                    if p["check"] is None:
                        fire = now >= ev.trigger[1]
                    else:
                        fire = changed and p["check"](counts := counts or world.area_counts())
                    if fire:
                        moved = world.remove_from_areas(ev.colour)
                        p["fired"] = now
                        counts = None
                        applied.append(
                            {
                                "kind": "remove",
                                "colour": ev.colour,
                                "trigger": f"{ev.trigger[0]}{ev.trigger[1]}",
                                "tick": now,
                                "bricks": moved,
                            }
                        )
                elif now >= p["fired"] + ev.delay:
                    sensor_on = opts.sensor_window is None or (
                        p["notified"] is None or now < p["notified"] + opts.sensor_window
                    )
            if sensor_on and now % sensor_period == 0:
                assert layout.sensor is not None
                near = world.agents_near(layout.sensor.position, layout.sensor.range)
                if near:
                    reading = SensorReading(now, world.area_counts())
                    for agent_id in near:
                        swarm.agents[agent_id].sense_external(reading)
                    for p in pending:
                        if p["fired"] is not None and p["notified"] is None:
                            p["notified"] = now
                            applied.append(
                                {
                                    "kind": "notify",
                                    "tick": now,
                                    "agents": len(near),
                                    "of": p["event"].colour,
                                }
                            )
        # The agents, the world, the radio.
        for agent_id, agent in swarm.agents.items():
            agent.tick(radio.port(agent_id), now)
        world.step()
        radio.deliver(world.positions(), now)
        if progress is not None and now % 100 == 0:
            progress(now, len(swarm.sink), len(swarm.agents))
        if all(a.done for a in swarm.agents.values()) and not _waiting(
            pending, now, notify_patience
        ):
            completed = True
            break
    ticks = now + 1
    periods.append(
        {
            "start": period_start,
            "end": ticks,
            "agents": period_agents,
            "deliveries": len(swarm.sink) - period_base,
        }
    )
    for p in pending:
        if p["fired"] is not None and p["notified"] is None:
            applied.append({"kind": "notify-missed", "tick": ticks, "of": p["event"].colour})
    plan = program.plan_for(program.problem.initial)
    world_goal = None
    if plan is not None:
        try:
            world_goal = _step_done_fn(program, len(plan.steps))(world.area_counts())
        except ConfigError:
            world_goal = None  # a behaviour whose effect the world cannot check
    result = _result(opts, scenario, layout_name, world, swarm, completed, ticks, periods, applied)
    result.world_goal = world_goal
    return result


def _adds(event: ChurnEvent | CountEvent) -> bool:
    """Whether the event may add agents."""
    return isinstance(event, ChurnEvent) or event.delta > 0


def _waiting(pending: list[dict[str, Any]], now: int, patience: int) -> bool:
    """Whether a removal has yet to fire, or its notification is due and may still reach
    (within ``patience`` ticks of becoming due)."""
    for p in pending:
        if p["fired"] is None:
            return True
        if p["notified"] is None and now < p["fired"] + p["event"].delay + patience:
            return True
    return False


def _result(
    opts: RunOptions,
    scenario: Scenario,
    layout_name: str,
    world: World,
    swarm: _Swarm,
    completed: bool,
    ticks: int,
    periods: list[dict[str, int]],
    applied: list[dict[str, Any]],
) -> RunResult:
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
        scenario=scenario.name,
        layout=layout_name,
        world=opts.world,
        fidelity=_fidelity(world),
        seed=opts.seed,
        options=options,
        completed=completed,
        ticks=ticks,
        dt=world.dt,
        agents_initial=opts.agents if opts.agents is not None else world.layout.robots,
        agents_final=len(swarm.agents),
        deliveries_total=len(swarm.sink),
        deliveries=deliveries,
        periods=periods,
        replans=swarm.retired_replans + sum(a.replans for a in swarm.agents.values()),
        agreement={
            "agreed": len(epochs) == 1,
            "epochs": epochs,
            "plans": plans,
            "done": sum(a.done for a in swarm.agents.values()),
            "agents": len(swarm.agents),
        },
        events=applied,
        area_counts=area_counts,
        log=[e._asdict() for e in swarm.log.events if e.kind in LOGGED_KINDS],
        world_state=world,
    )


def _fidelity(world: World) -> str:
    """What a result records as its fidelity: 'flat', or the twin's perception and grasp."""
    if isinstance(world, FlatWorld):
        return "flat"
    return f"twin (perception {world.perception}, grasp {world.grasp_level})"


def default_json_path(result: RunResult) -> Path:
    """out/run_<scenario>_<layout>_<world>_n<agents>_s<seed>.json (under the working dir)."""
    return Path("out") / (
        f"run_{result.scenario}_{result.layout}_{result.world}_n{result.agents_initial}"
        f"_s{result.seed}.json"
    )
