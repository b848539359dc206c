"""The paper's three experiments as data: treatments, measures and the paper's numbers.

Schader & Luke, section 4. Simulation (MASON, 256 bricks): scalability with 4, 8, 16, 32, 64
agents, "average steps to completion ranged from 23,537 with four agents down to 3643 with 64";
robustness with agents added and removed every 500 steps, "average rates ranged from 8.5
deliveries per 500-step period up to 33.7" (4 and 64 agents); adaptability with 32 agents
notified after plan step 2, 3 and 4: "5491, 6569, and 7494" steps. Physical robots (16 bricks,
Figures 7, 9, 11): two robots "87% faster than one", three "2.5 times as fast", four 2.75;
robustness from three robots, one added or removed every two minutes among 1-4, "0.53 bricks
per minute for one robot up to 1.26 for four"; adaptability with eight bricks and two robots
(no numbers in the text: earlier notice finished sooner). Numbers the text does not give (the
intermediate bars of the figures) are absent, not guessed.

:func:`spec` gives one experiment for one world, with ``agents`` overriding the treatment
counts. Nothing here imports the runner or a world.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Literal, get_args

from pgswarm.errors import ConfigError, choices

__all__ = [
    "FLAT_DT",
    "NAMES",
    "TWIN_DT",
    "WORLDS",
    "ExperimentName",
    "ExperimentSpec",
    "Measure",
    "Treatment",
    "spec",
]

ExperimentName = Literal["scalability", "robustness", "adaptability"]
NAMES: tuple[ExperimentName, ...] = get_args(ExperimentName)
WORLDS: tuple[str, ...] = ("flat", "twin")
FLAT_DT = 0.2
"""The flat world's tick [s] (a tick is one of the paper's simulation steps)."""
TWIN_DT = 0.05
"""The twin's tick, its control period [s]."""
Measure = Literal["ticks", "minutes", "rate"]
"""What one sample is: ticks to completion, simulated minutes to completion, or a delivery
rate per period (robustness: deliveries per period in the flat world, bricks per minute in
the twin)."""


@dataclass(frozen=True)
class Treatment:
    """One set of run options a sweep repeats with K seeds.

    label: the treatment's name in runs.csv (and its group in the summary, except for
    robustness, whose groups are agent counts); agents: agents at the start; events: the
    run's ``--events`` specs.
    """

    label: str
    agents: int
    events: tuple[str, ...] = ()


@dataclass(frozen=True)
class ExperimentSpec:
    """One experiment in one world: what to run and how the summary compares it with the paper.

    The summary's groups are the treatments' labels, or for robustness the agent counts of
    the churn periods (``groups``). ``paper`` maps a group to the paper's number for the
    compared quantity (``compare``): 'mean' (mean of the measure over completed runs),
    'speedup' (median time of the 1-agent group over the group's median) or 'rate' (deliveries
    per period pooled over every period with that agent count, normalised to ``period`` ticks
    in the flat world and to one minute in the twin).
    """

    name: ExperimentName
    world: str
    treatments: tuple[Treatment, ...]
    measure: Measure
    measure_label: str
    """Axis label of the measure, with its unit."""
    compare: Literal["mean", "speedup", "rate"]
    compare_label: str
    paper: Mapping[str, float] = field(default_factory=dict)
    paper_text: str = ""
    """Where the paper's numbers come from (section and figure)."""
    scenario: str = "brick_layering"
    layout: str | None = None
    """None: the runner's default (large in the flat world, physical in the twin)."""
    bricks_per_area: int | None = None
    max_ticks: int = 100_000
    period: int | None = None
    """Robustness: the churn period [ticks]; deliveries are counted per period."""
    groups: tuple[str, ...] = ()
    """Robustness: the agent counts the churn walks among, as group labels."""
    x_label: str = "agents"
    title: str = ""

    @property
    def dt(self) -> float:
        """The world's tick [s]."""
        return TWIN_DT if self.world == "twin" else FLAT_DT

    def group_labels(self) -> tuple[str, ...]:
        """The summary's groups, in order."""
        return self.groups or tuple(t.label for t in self.treatments)

    def config(self) -> dict[str, object]:
        """What a results folder must agree on to resume (treatments are keyed per row)."""
        return {
            "experiment": self.name,
            "world": self.world,
            "scenario": self.scenario,
            "layout": self.layout,
            "bricks_per_area": self.bricks_per_area,
            "max_ticks": self.max_ticks,
        }


_TWIN_CHURN = round(120 / TWIN_DT)  # every two simulated minutes
_TWIN_MAX_TICKS = round(3000 / TWIN_DT)  # 3,000 s simulated (issue 12's limit)
_FLAT_CHURN = 500


def _scalability(world: str, agents: Sequence[int] | None) -> ExperimentSpec:
    if world == "twin":
        counts = tuple(agents or (1, 2, 3, 4))
        return ExperimentSpec(
            name="scalability",
            world=world,
            treatments=tuple(Treatment(str(n), n) for n in counts),
            measure="minutes",
            measure_label="time to completion [simulated min]",
            compare="speedup",
            compare_label="speedup over one robot (median / median)",
            paper={"1": 1.0, "2": 1.87, "3": 2.5, "4": 2.75},
            paper_text="section 4.1, Figure 7: 16 bricks, speedups 1.87x, 2.5x, 2.75x",
            max_ticks=_TWIN_MAX_TICKS,
            x_label="robots",
            title="Scalability in the twin: 16 bricks (Figure 7)",
        )
    counts = tuple(agents or (4, 8, 16, 32, 64))
    return ExperimentSpec(
        name="scalability",
        world=world,
        treatments=tuple(Treatment(str(n), n) for n in counts),
        measure="ticks",
        measure_label="ticks to completion",
        compare="mean",
        compare_label="mean ticks to completion",
        paper={"4": 23_537.0, "64": 3_643.0},
        paper_text="section 4.1, Figure 6: 256 bricks, 23,537 (4 agents) down to 3,643 (64)",
        title="Scalability in the flat world: 256 bricks (Figure 6)",
    )


def _doubling(counts: Sequence[int]) -> bool:
    return len(counts) > 1 and all(b == 2 * a for a, b in itertools.pairwise(counts))


def _robustness(world: str, agents: Sequence[int] | None) -> ExperimentSpec:
    twin = world == "twin"
    counts = sorted(set(agents or ((1, 2, 3, 4) if twin else (4, 8, 16, 32, 64))))
    start = counts[len(counts) // 2]  # 3 of 1-4; 16 of 4-64
    period = _TWIN_CHURN if twin else _FLAT_CHURN
    lo, hi = counts[0], counts[-1]
    x2 = not twin and _doubling(counts)
    churn = f"churn:{period}:{lo}-{hi}{':x2' if x2 else ''}"
    walked = counts if x2 or twin else list(range(lo, hi + 1))
    common = {
        "name": "robustness",
        "world": world,
        "treatments": (Treatment(f"{churn} from {start}", start, (churn,)),),
        "measure": "rate",
        "period": period,
        "groups": tuple(str(n) for n in walked),
    }
    if twin:
        return ExperimentSpec(
            **common,  # type: ignore[arg-type]
            measure_label="bricks per minute",
            compare="rate",
            compare_label="bricks per minute, pooled over the periods with N robots",
            paper={"1": 0.53, "4": 1.26},
            paper_text="section 4.2, Figure 9: 0.53 bricks/min (one robot) up to 1.26 (four)",
            max_ticks=_TWIN_MAX_TICKS,
            x_label="robots",
            title="Robustness in the twin: a robot in or out every 2 min (Figure 9)",
        )
    return ExperimentSpec(
        **common,  # type: ignore[arg-type]
        measure_label=f"deliveries per {period}-tick period",
        compare="rate",
        compare_label=f"deliveries per {period} ticks, pooled over the periods with N agents",
        paper={"4": 8.5, "64": 33.7},
        paper_text="section 4.2, Figure 8: 8.5 (4 agents) up to 33.7 (64) deliveries per period",
        title=f"Robustness in the flat world: churn every {period} ticks (Figure 8)",
    )


def _adaptability(world: str, agents: Sequence[int] | None) -> ExperimentSpec:
    twin = world == "twin"
    counts = tuple(agents or ((2,) if twin else (32,)))
    delay = 100 if twin else 200  # the README's notice delays [ticks]: 5 s / 40 s
    treatments = tuple(
        Treatment(
            f"step{k}" if len(counts) == 1 else f"n{n} step{k}", n, (f"remove-red@step{k}+{delay}",)
        )
        for n in counts
        for k in (2, 3, 4)
    )
    if twin:
        return ExperimentSpec(
            name="adaptability",
            world=world,
            treatments=treatments,
            measure="minutes",
            measure_label="time to completion [simulated min]",
            compare="mean",
            compare_label="mean time to completion [simulated min]",
            paper={},
            paper_text="section 4.3, Figure 11: 8 bricks, 2 robots; earlier notice finished "
            "sooner (no numbers in the text)",
            bricks_per_area=2,
            max_ticks=_TWIN_MAX_TICKS,
            x_label="red layer removed after plan step",
            title="Adaptability in the twin: 8 bricks, 2 robots (Figure 11)",
        )
    return ExperimentSpec(
        name="adaptability",
        world=world,
        treatments=treatments,
        measure="ticks",
        measure_label="ticks to completion",
        compare="mean",
        compare_label="mean ticks to completion",
        paper={"step2": 5_491.0, "step3": 6_569.0, "step4": 7_494.0},
        paper_text="section 4.3, Figure 10: 32 agents, 256 bricks: 5,491 / 6,569 / 7,494",
        x_label="red layer removed after plan step",
        title="Adaptability in the flat world: 32 agents, 256 bricks (Figure 10)",
    )


def spec(
    name: str,
    world: str = "flat",
    agents: Sequence[int] | None = None,
    *,
    layout: str | None = None,
    bricks_per_area: int | None = None,
    max_ticks: int | None = None,
) -> ExperimentSpec:
    """The experiment ``name`` in ``world`` with the paper's parameters; the keywords override.

    agents: treatment counts (scalability), the counts the churn walks among (robustness:
    from the middle one; doubling in the flat world when each count doubles the one before)
    or the agents of every notice step (adaptability).

    Raises:
        ConfigError: unknown name or world, or counts below 1.
    """
    if name not in NAMES:
        raise ConfigError(f"unknown experiment '{name}'; experiments: {choices(NAMES)}")
    if world not in WORLDS:
        raise ConfigError(f"unknown world '{world}'; worlds: {choices(WORLDS)}", key="--world")
    if agents is not None:
        agents = list(dict.fromkeys(agents))
        if not agents or min(agents) < 1:
            raise ConfigError(f"agent counts must be >= 1, got {agents}", key="--agents")
    make = {"scalability": _scalability, "robustness": _robustness, "adaptability": _adaptability}
    out = make[name](world, agents)
    changed = []
    if layout is not None and layout != out.layout:
        out = replace(out, layout=layout)
        changed.append(f"layout {layout}")
    if bricks_per_area is not None and bricks_per_area != out.bricks_per_area:
        out = replace(out, bricks_per_area=bricks_per_area)
        changed.append(f"{bricks_per_area} bricks per area")
    if (
        name == "adaptability"
        and agents is not None
        and list(agents) != [t.agents for t in make[name](world, None).treatments[:1]]
    ):
        changed.append(f"{', '.join(map(str, agents))} agents")
    if changed:  # the title's sizes are the paper's: say what differs, and compare nothing
        out = replace(
            out,
            title=f"{out.title} [here: {', '.join(changed)}]",
            paper={},
            paper_text=f"{out.paper_text} (not compared: other sizes here)",
        )
    if max_ticks is not None:
        if max_ticks < 1:
            raise ConfigError(f"must be >= 1, got {max_ticks}", key="--max-ticks")
        out = replace(out, max_ticks=max_ticks)
    return out
