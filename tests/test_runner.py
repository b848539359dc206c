"""The runner: completion in the flat world, the paper's adaptability replans, churn, determinism."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pgswarm.errors import ConfigError
from pgswarm.executive import Agent
from pgswarm.runner import (
    OUTCOMES,
    ChurnEvent,
    CountEvent,
    EventHook,
    ProgressInfo,
    RemoveEvent,
    RunOptions,
    build,
    loop,
    parse_events,
    run,
    spares_needed,
    summarise,
)

# The replanned plans the paper reports (section 4.3), as prefixes of the new plans' text.
PAPER_REPLANS = {
    2: "(empty-area2 yellow-brick) -> (fill-area1 red-brick) -> (fill-area2 yellow-brick)",
    3: "(empty-area3 green-brick) -> (empty-area2 yellow-brick) -> (fill-area1 red-brick)",
    4: "(empty-area4 white-brick) -> (empty-area3 green-brick) -> (empty-area2 yellow-brick) "
    "-> (fill-area1 red-brick)",
}


def check_complete(result, bricks_per_area: int) -> None:  # type: ignore[no-untyped-def]
    assert result.completed and result.world_goal
    for area, colour in (("area1", "red"), ("area2", "yellow"), ("area3", "green")):
        assert result.area_counts[area] == {colour: bricks_per_area}
        assert result.deliveries[area][colour] >= bricks_per_area
    assert result.agreement["agreed"] and result.agreement["done"] == result.agents_final


@pytest.mark.parametrize("seed", [0, 1])
def test_brick_layering_completes_with_4_agents_physical(seed: int) -> None:
    result = run(RunOptions("brick_layering", layout="physical", agents=4, seed=seed))
    check_complete(result, 4)
    assert result.deliveries_total == 16
    assert result.replans >= 4  # each agent replans (or adopts) after every step
    assert 100 < result.ticks < 5000
    assert result.plans()[0] == (
        "(fill-area1 red-brick) -> (fill-area2 yellow-brick) -> (fill-area3 green-brick) "
        "-> (fill-area4 white-brick)"
    )


def test_brick_layering_completes_with_32_agents() -> None:
    result = run(RunOptions("brick_layering", layout="large", agents=32, seed=3, bricks_per_area=6))
    check_complete(result, 6)
    assert result.agents_final == 32
    assert sum(p["deliveries"] for p in result.periods) == result.deliveries_total


def test_more_agents_finish_sooner() -> None:
    few = run(RunOptions("brick_layering", layout="large", agents=2, seed=5, bricks_per_area=6))
    many = run(RunOptions("brick_layering", layout="large", agents=16, seed=5, bricks_per_area=6))
    assert few.completed and many.completed
    assert many.ticks < few.ticks


@pytest.mark.parametrize("step", [2, 3, 4])
def test_adaptability_replans_follow_the_paper(step: int) -> None:
    result = run(
        RunOptions(
            "brick_layering",
            layout="large",
            agents=16,
            seed=0,
            bricks_per_area=4,
            events=(f"remove-red@step{step}+20",),
        )
    )
    kinds = [e["kind"] for e in result.events]
    assert kinds[:2] == ["remove", "notify"]
    removed, notified = result.events[0], result.events[1]
    assert removed["bricks"] == 4 and notified["tick"] >= removed["tick"] + 20
    plans = result.plans()
    replanned = [p for p in plans if p.startswith("(empty-")]
    assert replanned and replanned[0].startswith(PAPER_REPLANS[step])
    # The swarm undid and redid the work, and finished with the right rows in the world.
    check_complete(result, 4)
    assert result.deliveries["area1"]["red"] == 8


def test_robustness_churn_runs_to_completion() -> None:
    result = run(
        RunOptions(
            "brick_layering",
            layout="large",
            agents=8,
            seed=2,
            bricks_per_area=6,
            events=("churn:500:4-12",),
            max_ticks=20_000,
        )
    )
    check_complete(result, 6)
    counts = [p["agents"] for p in result.periods]
    assert all(4 <= c <= 12 for c in counts) and len(set(counts)) > 1
    assert all(p["end"] - p["start"] == 500 for p in result.periods[:-1])
    assert [e["kind"] for e in result.events].count("churn") == len(result.periods) - 1


def test_churn_that_lost_tokens_completes_by_observation() -> None:
    """Churn every 100 ticks at 4-12 agents used to hang (seed 0: 15,000 ticks, not done): a
    removed robot's unshared tokens left a full row counted short. Robots waiting in front of
    the row now see it full and share that observation. (Seed 8: since robots stopped counting
    bricks already in rows as seen, seed 0 no longer needs an observation; 8 needs three.)"""
    result = run(
        RunOptions(
            "brick_layering",
            layout="large",
            agents=8,
            seed=8,
            bricks_per_area=8,
            events=("churn:100:4-12",),
            max_ticks=15_000,
        )
    )
    check_complete(result, 8)
    assert any(e["kind"] == "observe" for e in result.log)


@pytest.mark.parametrize(("seed", "step"), [(5, 3), (6, 4)])
def test_adaptability_seeds_that_forked_complete(seed: int, step: int) -> None:
    """Seeds whose sensor report lost a fork to a deeper branch (before: stuck at 12,000 ticks
    with the rows wrong); the sensed branch now wins and the swarm ends with the right rows."""
    result = run(
        RunOptions(
            "brick_layering",
            layout="large",
            agents=16,
            seed=seed,
            bricks_per_area=8,
            events=(f"remove-red@step{step}+20",),
            max_ticks=12_000,
        )
    )
    check_complete(result, 8)


def test_removed_agents_are_stopped(monkeypatch: pytest.MonkeyPatch) -> None:
    stopped: list[str] = []
    original = Agent.stop

    def stop(self: Agent) -> None:
        stopped.append(self.agent_id)
        original(self)

    monkeypatch.setattr(Agent, "stop", stop)
    result = run(
        RunOptions(
            "brick_layering", layout="physical", agents=3, seed=4, events=("agents-2@tick60",)
        )
    )
    assert len(stopped) == 2 and len(set(stopped)) == 2
    assert result.agents_final == 1 and not set(stopped) & set(result.agreement["epochs"])


def test_agents_added_and_removed_at_ticks() -> None:
    result = run(
        RunOptions(
            "brick_layering",
            layout="physical",
            agents=3,
            seed=4,
            events=("agents+2@tick50", "agents-1@tick120"),
        )
    )
    check_complete(result, 4)
    assert [e["agents"] for e in result.events] == [5, 4]
    assert result.agents_final == 4


def test_same_seed_same_json_and_other_seed_differs() -> None:
    opts = RunOptions(
        "brick_layering", layout="physical", agents=4, seed=7, events=("remove-red@step2+5",)
    )
    a, b = run(opts).to_json(), run(opts).to_json()
    assert a == b
    data = json.loads(a)
    assert data["fidelity"] == "flat" and data["seed"] == 7 and data["world"] == "flat"
    assert data["options"]["events"] == ["remove-red@step2+5"]
    other = run(RunOptions("brick_layering", layout="physical", agents=4, seed=8)).to_json()
    assert json.loads(other)["ticks"] != data["ticks"] or other != a


def test_tick_limit_reports_not_completed() -> None:
    result = run(RunOptions("brick_layering", layout="physical", agents=2, seed=0, max_ticks=50))
    assert not result.completed and result.ticks == 50


def test_parse_events_forms() -> None:
    events = parse_events(["remove-red@step2+200,churn:500:4-64", "agents+3@tick10"])
    assert events == (
        RemoveEvent("red", ("step", 2), 200),
        ChurnEvent(500, 4, 64, False),
        CountEvent(3, 10),
    )
    assert parse_events(["churn:500:4-64:x2", "remove-red@tick30"]) == (
        ChurnEvent(500, 4, 64, True),
        RemoveEvent("red", ("tick", 30), 0),
    )


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("explode@tick3", "valid forms: remove-COLOUR@stepK"),
        ("remove-blue@step2", "unknown colour 'blue'"),
        ("remove-red@step0", "steps count from 1"),
        ("churn:500:64-4", "LO <= HI"),
        ("churn:5:1-2,churn:6:1-2", "at most one churn"),
    ],
)
def test_parse_events_errors(spec: str, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        parse_events([spec])


def test_bad_options_are_config_errors() -> None:
    with pytest.raises(ConfigError, match="unknown world 'moon'"):
        run(RunOptions("brick_layering", world="moon"))
    with pytest.raises(ConfigError, match="no layout 'huge'"):
        run(RunOptions("brick_layering", layout="huge"))
    with pytest.raises(ConfigError, match="has none"):
        run(RunOptions("two_walls", layout="physical", events=("remove-red@step1",)))
    with pytest.raises(ConfigError, match="initial plan has 4 steps"):
        run(RunOptions("brick_layering", layout="physical", events=("remove-red@step5",)))
    with pytest.raises(ConfigError, match="at least one agent"):
        run(RunOptions("brick_layering", layout="physical", agents=0))


def test_twin_runs_complete_brick_layering_and_repeat_bit_for_bit() -> None:
    """Two LoCoBots in MuJoCo lay four one-brick rows on at least 3 of seeds 0-3 (a rate, not
    one seed's luck): the executive's tokens come from the physics behaviours, and the same
    seed gives the same result file."""
    results = [
        run(RunOptions("brick_layering", world="twin", agents=2, bricks_per_area=1, seed=seed))
        for seed in range(4)
    ]
    done = [r for r in results if r.completed and r.world_goal]
    assert len(done) >= 3, [r.outcome for r in results]
    result = done[0]
    opts = RunOptions("brick_layering", world="twin", agents=2, bricks_per_area=1, seed=result.seed)
    check_complete(result, 1)
    assert result.layout == "physical" and result.dt == 0.05
    assert result.fidelity.startswith("twin (perception oracle (noise model noise_model.yaml ")
    assert result.fidelity.endswith(", grasp physics)")
    assert result.deliveries_total == 4
    assert {e["agent"] for e in result.log} == {"r0", "r1"}
    assert result.plans()[0].count("fill-area") == 4
    assert run(opts).to_json() == result.to_json()


@pytest.mark.slow
def test_two_twin_robots_lay_eight_bricks_on_most_seeds() -> None:
    """The paper's physical adaptability size (2 LoCoBots, 8 bricks) without the event: over
    seeds 0-4 at least 4 runs complete with the world goal held within 3,000 s simulated
    (several minutes wall)."""
    done = []
    for seed in range(5):
        opts = RunOptions(
            "brick_layering", world="twin", agents=2, bricks_per_area=2, seed=seed, max_ticks=60_000
        )
        result = run(opts)
        done.append(result.outcome == "completed" and result.world_goal)
    assert sum(done) >= 4, done


def test_twin_run_goes_on_when_a_robot_is_removed() -> None:
    opts = RunOptions(
        "brick_layering", world="twin", agents=2, bricks_per_area=1, events=("agents-1@tick200",)
    )
    result = run(opts)
    check_complete(result, 1)
    assert result.agents_final == 1
    assert result.events[0]["kind"] == "agents" and result.events[0]["agents"] == 1


def test_spares_needed_counts_every_add_the_events_may_make() -> None:
    events = parse_events(["agents+3@tick10,agents-2@tick20", "churn:400:1-3"])
    assert spares_needed(events, 2000) == 3 + 4  # churn ticks 400, 800, 1200, 1600
    assert spares_needed(parse_events(["churn:500:4-64:x2"]), 2001) == 4 * 32
    assert spares_needed(parse_events(["remove-red@tick5", "agents-1@tick9"]), 100) == 0


def test_twin_run_with_a_robot_that_joins_adopts_the_epoch_and_delivers() -> None:
    """agents+1 in the twin: a LoCoBot from the garage outside the arena is called at tick 10,
    drives in through the east gate (its agent waits until it is inside), takes up the swarm's
    epoch from its tokens and lays bricks (two per row: with one, the two robots inside often
    lay all four before it gets one)."""
    opts = RunOptions(
        "brick_layering",
        world="twin",
        layout="physical",
        agents=2,
        bricks_per_area=2,
        perception="truth",
        events=("agents+1@tick10",),
        max_ticks=20_000,
    )
    result = run(opts)
    assert result.completed and result.world_goal
    joined = result.events[0]
    assert joined["kind"] == "agents" and joined["tick"] == 10 and joined["agents"] == 3
    assert [j["id"] for j in joined["joined"]] == ["r2"] and "refused" not in joined
    world = result.world_state
    assert world is not None
    half_x, half_y = (v / 2 for v in world.layout.arena)
    gx, gy = joined["joined"][0]["at"]  # its garage slot: outside the arena
    assert abs(gx) > half_x or abs(gy) > half_y
    entered = [e for e in result.events if e["kind"] == "entered"]
    assert [e["id"] for e in entered] == ["r2"] and entered[0]["tick"] > 10
    x, y = entered[0]["at"]
    assert abs(x) < half_x and abs(y) < half_y  # inside when its agent starts
    kinds = [e["kind"] for e in result.log if e["agent"] == "r2"]
    assert "adopt" in kinds, kinds  # it took the swarm's epoch from the others' tokens
    assert result.agreement["agreed"] and result.agreement["agents"] == 3
    into_areas = [d for d in world.deliveries if d.agent == "r2" and d.area != "field"]
    assert into_areas, f"r2 laid no brick: {world.deliveries}"


def test_twin_churn_reuses_garage_robots_under_fresh_ids() -> None:
    """churn in 1..3 in the twin, from one robot: the twin holds 3 robots (2 in the garage);
    a removed robot goes back to the garage and joins again under a fresh id, so no add is
    refused; every removal is recorded and the count stays within 1..3."""
    opts = RunOptions(
        "brick_layering",
        world="twin",
        layout="physical",
        agents=1,
        bricks_per_area=1,
        perception="truth",
        events=("churn:400:1-3",),
        max_ticks=2100,
    )
    result = run(opts)
    assert result.outcome == "tick_limit" and result.ticks == 2100
    churns = [e for e in result.events if e["kind"] == "churn"]
    assert [e["tick"] for e in churns] == [400, 800, 1200, 1600, 2000]
    joined = [j["id"] for e in churns for j in e.get("joined", [])]
    assert joined and "r0" not in joined and len(set(joined)) == len(joined)  # fresh ids
    assert not any("refused" in e for e in churns)
    removed = [r for e in churns for r in e.get("removed", [])]
    assert len(set(removed)) == len(removed)
    assert all(1 <= e["agents"] <= 3 for e in churns)
    assert [r["agents"] for r in result.periods] == [1] + [e["agents"] for e in churns]
    world = result.world_state
    assert world is not None and world.can_add_robots


def test_two_walls_completes_with_two_groups() -> None:
    result = run(RunOptions("two_walls", layout="physical", agents=4, seed=1))
    assert result.completed and result.world_goal
    assert " + " in result.plans()[0]  # parallel actions: two groups


@pytest.mark.slow
@pytest.mark.parametrize("agents", [4, 32])
def test_full_256_brick_run_completes(agents: int) -> None:
    result = run(RunOptions("brick_layering", layout="large", agents=agents, seed=11))
    check_complete(result, 64)
    assert result.deliveries_total == 256


@pytest.mark.slow
@pytest.mark.parametrize("step", [2, 3, 4])
def test_full_adaptability_run_32_agents(step: int) -> None:
    result = run(
        RunOptions(
            "brick_layering",
            layout="large",
            agents=32,
            seed=12,
            events=(f"remove-red@step{step}+200",),
        )
    )
    check_complete(result, 64)
    assert any(p.startswith(PAPER_REPLANS[step]) for p in result.plans())


@pytest.mark.slow
def test_full_robustness_churn_4_to_64() -> None:
    result = run(
        RunOptions(
            "brick_layering",
            layout="large",
            agents=32,
            seed=13,
            events=("churn:500:4-64",),
        )
    )
    check_complete(result, 64)
    assert len({p["agents"] for p in result.periods}) > 1


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_readme_adaptability_example_reaches_the_world_goal(seed: int) -> None:
    """`pgswarm run brick_layering --agents 32 --events remove-red@step2+200` printed
    "completed" with area3 holding 41 of its 64 greens (seeds 0-2): robots clearing area3 in
    front of area1 took greens out that the inherited fill-area3 count still held. Removal
    tokens now take them off the count, so the swarm refills area3."""
    result = run(
        RunOptions("brick_layering", agents=32, seed=seed, events=("remove-red@step2+200",))
    )
    assert result.outcome == "completed"
    check_complete(result, 64)
    assert any(e["kind"] == "removal" for e in result.log)


def test_every_agent_removed_is_no_agents_not_completed() -> None:
    result = run(
        RunOptions("brick_layering", layout="physical", agents=4, events=("agents-4@tick10",))
    )
    assert result.outcome == "no_agents" and not result.completed
    assert result.agents_final == 0 and result.ticks == 11


class _TakeRedWhenDone(EventHook):
    """A test event: once every agent is done, silently take the red row out of the world
    (no sensor tells the agents); it holds the run open until it has."""

    def __init__(self) -> None:
        self.taken = False

    def before_tick(self, run, now: int) -> None:  # type: ignore[no-untyped-def]
        agents = run.swarm.agents.values()
        if not self.taken and agents and all(a.done for a in agents):
            self.taken = run.world.remove_from_areas("red") > 0

    def waiting(self, now: int) -> bool:
        return not self.taken


def test_agents_done_without_the_world_goal_is_reported_as_such() -> None:
    built = build(RunOptions("brick_layering", layout="physical", agents=4, seed=1))
    built.hooks.append(_TakeRedWhenDone())
    outcome, ticks = loop(built)
    result = summarise(built, outcome, ticks)
    assert result.outcome == "goal_not_held"
    assert result.agents_done and not result.completed and result.world_goal is False


def test_a_run_interrupted_by_ctrl_c_gives_a_partial_result() -> None:
    built = build(RunOptions("brick_layering", layout="physical", agents=4, seed=1))

    def interrupt(info: ProgressInfo) -> None:
        if info.tick >= 100:
            raise KeyboardInterrupt

    outcome, ticks = loop(built, progress=interrupt)
    result = summarise(built, outcome, ticks)
    assert result.outcome == "interrupted" and not result.completed and result.ticks == 101
    assert json.loads(result.to_json())["outcome"] == "interrupted"


_EVENTS = st.one_of(
    st.builds(
        lambda c, k, d: f"remove-{c}@step{k}+{d}",
        st.sampled_from(["red", "yellow", "green"]),
        st.integers(1, 4),
        st.integers(0, 60),
    ),
    st.builds(lambda t, n: f"agents-{n}@tick{t}", st.integers(0, 400), st.integers(1, 3)),
    st.builds(lambda t, n: f"agents+{n}@tick{t}", st.integers(0, 400), st.integers(1, 3)),
    st.builds(lambda p, lo: f"churn:{p}:{lo}-{lo + 3}", st.integers(50, 300), st.integers(1, 3)),
)


@settings(
    max_examples=10,
    deadline=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    st.lists(_EVENTS, max_size=3).filter(lambda es: sum(e.startswith("churn") for e in es) <= 1),
    st.integers(1, 6),
    st.integers(0, 2**16),
)
def test_completed_always_means_the_world_holds_the_goal(
    events: list[str], agents: int, seed: int
) -> None:
    """Over random mixes of removals, joins, leaves and churn: whatever the outcome, a run
    that says completed has its bricks where the goal says, and one whose world holds the
    goal at the end with every agent done says completed."""
    result = run(
        RunOptions(
            "brick_layering",
            layout="physical",
            agents=agents,
            seed=seed,
            events=tuple(events),
            max_ticks=6_000,
        )
    )
    assert result.outcome in OUTCOMES
    if result.completed:
        assert result.world_goal is True and result.agents_done
    if result.outcome == "goal_not_held":
        assert result.world_goal is False and result.agents_done


@pytest.mark.slow
@pytest.mark.parametrize("step", [2, 3, 4])
def test_adaptability_reaches_the_world_goal_over_20_seeds(step: int) -> None:
    """The paper's adaptability setting (32 agents, 256 bricks, notice 200 ticks after the
    step), seeds 0-19: every run completes with the world goal held."""
    for seed in range(20):
        result = run(
            RunOptions(
                "brick_layering", agents=32, seed=seed, events=(f"remove-red@step{step}+200",)
            )
        )
        assert result.outcome == "completed", (seed, result.outcome, result.area_counts)


@pytest.mark.slow
@pytest.mark.parametrize("churn", ["churn:500:4-64", "churn:500:4-64:x2"])
def test_churn_reaches_the_world_goal_over_20_seeds(churn: str) -> None:
    for seed in range(20):
        result = run(RunOptions("brick_layering", agents=8, seed=seed, events=(churn,)))
        assert result.outcome == "completed", (seed, result.outcome, result.area_counts)


def test_a_replanning_storm_ends_the_run_instead_of_looping() -> None:
    """Agents that replan every tick while no brick moves (as a scenario whose plan can never
    start would make them) end the run as replan_storm within a few storm windows."""
    built = build(RunOptions("brick_layering", layout="physical", agents=2, seed=0))
    for agent in built.swarm.agents.values():

        def stuck(port, now, _agent=agent):  # type: ignore[no-untyped-def]
            _agent.replans += 1  # replans, never acts

        agent.tick = stuck  # type: ignore[method-assign]
    outcome, ticks = loop(built)
    assert outcome == "replan_storm" and ticks <= 200
    assert summarise(built, outcome, ticks).outcome == "replan_storm"


def _believing_three_rows_laid(tmp_path) -> Path:
    """A copy of brick_layering whose problem starts with area1-3 laid (area4 empty)."""
    import shutil

    from pgswarm.scenario import SCENARIOS_DIR

    folder = tmp_path / "brick_layering"
    shutil.copytree(SCENARIOS_DIR / "brick_layering", folder)
    problem = (folder / "problem.pddl").read_text()
    start = "(area1-contains red-brick) (area2-contains yellow-brick) (area3-contains green-brick)"
    (folder / "problem.pddl").write_text(
        problem.replace("(area1-empty) (area2-empty) (area3-empty)", start)
    )
    return folder


def test_a_twin_row_found_short_after_its_step_is_refilled(tmp_path) -> None:
    """The swarm starts believing area1-3 laid (the problem's initial state; two bricks per
    row), but area3 holds one green: the other lies in the field, as if knocked out. The
    LoCoBot filling area4 sees area3 short from in front of it; its view is taken as a sensor
    report of area3 (a 'row' event), the agent replans to refill area3 and the run completes
    with every row full. Without the row watch it would finish with area3 short, and the
    world check (which covers goal atoms the initial state holds) says goal_not_held."""
    folder = _believing_three_rows_laid(tmp_path)
    opts = RunOptions(
        str(folder), world="twin", agents=1, seed=0, bricks_per_area=2, max_ticks=24_000
    )
    built = build(opts)
    world = built.world
    for colour, area, n in (("red", "area1", 2), ("yellow", "area2", 2), ("green", "area3", 1)):
        slots = world.layout.areas[area].slots()
        for handle, (x, y) in zip(world.brick_handles(colour)[:n], slots[:n], strict=True):
            world.set_brick(handle, float(x), float(y), 0.0)
    assert world.area_counts()[("area3", "green")] == 1
    outcome, ticks = loop(built)
    result = summarise(built, outcome, ticks)
    rows = [e for e in result.log if e["kind"] == "row"]
    assert rows and rows[0]["detail"] == "area3 green=1", rows
    assert outcome == "completed", (outcome, result.area_counts)
    assert result.area_counts == {
        "area1": {"red": 2},
        "area2": {"yellow": 2},
        "area3": {"green": 2},
        "area4": {"white": 2},
    }


def test_the_world_check_covers_goal_atoms_the_initial_state_already_holds(tmp_path) -> None:
    """A problem whose initial state says area1-3 are laid, in a world whose rows are empty:
    the agents fill area4 (all their plan asks) and are done, but the world holds only area4,
    so the run is goal_not_held, never completed."""
    folder = _believing_three_rows_laid(tmp_path)
    result = run(RunOptions(str(folder), layout="physical", agents=4, seed=1))
    assert result.plans()[0].count("fill-area") == 1
    assert result.outcome == "goal_not_held" and result.world_goal is False
    assert result.area_counts == {"area4": {"white": 4}}
