"""The decentralized agent loop on a scripted toy world (tests/executive/toy_swarm.py)."""

from __future__ import annotations

import copy
from typing import Any

import pytest

from pgswarm.comms.radio import Radio
from pgswarm.errors import ConfigError
from pgswarm.executive import Agent, EventLog, SwarmProgram, root_epoch, state_text
from pgswarm.executive.mappings import Mappings
from pgswarm.scenario import load_scenario

GOAL = {
    ("area1", "red"): 4,
    ("area2", "yellow"): 4,
    ("area3", "green"): 4,
    ("area4", "white"): 4,
}


def _filled(swarm: Any) -> dict[tuple[str, str], int]:
    return {k: v for k, v in swarm.world.areas.items() if v}


def _plans_of(swarm: Any, agent: str, since: int = 0) -> list[str]:
    return [
        e.detail.split(" ", 1)[1]
        for e in swarm.log.events[since:]
        if e.kind == "plan" and e.agent == agent
    ]


def test_steps_advance_replanning_after_each_step(toy):
    swarm = toy("brick_layering", 4, k=3)
    swarm.run_until(swarm.all_done, 500)
    assert _filled(swarm) == GOAL
    agents = list(swarm.agents.values())
    assert {a.epoch for a in agents} == {agents[0].epoch}  # all agree on the final epoch
    assert all(a.record.depth == 4 and a.done and a.current_action is None for a in agents)
    firsts = [p.split(" -> ")[0] for p in _plans_of(swarm, "r0")]
    assert firsts == [
        "(fill-area1 red-brick)",
        "(fill-area2 yellow-brick)",
        "(fill-area3 green-brick)",
        "(fill-area4 white-brick)",
    ]
    assert len(agents[0].tokens) == 16  # every delivery reached every agent
    assert sorted(swarm.stops).count("red:area1") >= 1  # behaviours stopped on completion
    assert len(swarm.log.of_kind("done")) == 4


def test_groups_spread_over_parallel_actions(toy):
    rr = toy("two_walls", 8, k=50, group_assignment="round-robin")
    rr.run(2)
    actions = [str(a.current_action) for a in rr.agents.values()]
    assert actions.count("(fill-north1 red-brick)") == 4
    assert actions.count("(fill-south1 green-brick)") == 4
    rnd = toy("two_walls", 8, k=50, seed=3)
    rnd.run(2)
    actions = {str(a.current_action) for a in rnd.agents.values()}
    assert actions == {"(fill-north1 red-brick)", "(fill-south1 green-brick)"}


def _early_north_program() -> SwarmProgram:
    """two_walls where fill-north1 counts as complete after 2 bricks (state needs 4)."""
    scenario = load_scenario("two_walls")
    base = SwarmProgram.from_scenario(scenario)
    raw = copy.deepcopy(dict(scenario.mappings))
    raw["actions"]["fill-north1"]["complete_when"] = "count(fill-north1 ?item) >= 2"
    m = Mappings(raw, base.problem, base.area_sizes)
    return SwarmProgram(base.problem, m, base.area_sizes, "two_walls", base.layout)


@pytest.mark.parametrize("p", [0.0, 1.0])
def test_switch_groups_moves_agents_off_a_completed_action(p, toy):
    # Round-robin, 3 agents: r0 and r2 on north1, r1 on south1.
    swarm = toy(
        program=_early_north_program(),
        n=3,
        k=3,
        group_assignment="round-robin",
        p_switch_groups=p,
    )
    swarm.run(3)  # tick 2: r0, r2 deliver -> north1 complete by its criterion
    swarm.run(2)
    actions = {a.agent_id: str(a.current_action) for a in swarm.agents.values()}
    switches = swarm.log.of_kind("switch")
    assert "red:north1" in swarm.stops  # the completed action's behaviour was stopped
    if p == 0.0:
        assert actions["r0"] == actions["r2"] == "(fill-north1 red-brick)"
        assert switches == []
    else:
        assert set(actions.values()) == {"(fill-south1 green-brick)"}
        assert {e.agent for e in switches} == {"r0", "r2"}


def test_parallel_progress_survives_the_other_actions_replan(toy):
    """north1 finishes first; the half-done south1 keeps its count in the new epoch."""
    swarm = toy("two_walls", 3, k=3, group_assignment="round-robin")
    r1 = swarm.agents["r1"]
    swarm.run_until(lambda: r1.record.depth == 1, 50)
    behaviour = r1._behavior
    assert swarm.world.areas.get(("south1", "green"), 0) == 2
    assert r1.count("(fill-south1 green-brick)") == 2  # inherited from epoch 0
    swarm.run(1)
    assert r1._behavior is behaviour  # same ground action: the behaviour keeps running
    swarm.run_until(swarm.all_done, 200)
    assert sum(1 for t in r1.tokens if t.action == "(fill-south1 green-brick)") == 4
    assert swarm.world.areas[("south1", "green")] == 4


@pytest.mark.parametrize(
    ("after", "first_steps"),
    [
        (2, ["(empty-area2 yellow-brick)", "(fill-area1 red-brick)"]),
        (3, ["(empty-area3 green-brick)", "(empty-area2 yellow-brick)", "(fill-area1 red-brick)"]),
        (
            4,
            [
                "(empty-area4 white-brick)",
                "(empty-area3 green-brick)",
                "(empty-area2 yellow-brick)",
                "(fill-area1 red-brick)",
            ],
        ),
    ],
)
def test_replan_when_the_sensor_reports_red_removed(after, first_steps, toy):
    swarm = toy("brick_layering", 4, k=3)
    r0 = swarm.agents["r0"]
    swarm.run_until(lambda: r0.record.depth == after, 500)
    swarm.run(1)
    # Someone takes the red row back to the field; the sensor near r0 reports every tick.
    swarm.world.field["red"] += swarm.world.areas.pop(("area1", "red"))
    swarm.sensor_targets = {"r0"}
    mark = len(swarm.log.events)
    swarm.run(2)  # after step 4 every agent is done: let the report arrive first
    swarm.run_until(swarm.all_done, 1000)
    new_plan = _plans_of(swarm, "r0", mark)[0].split(" -> ")
    assert new_plan[: len(first_steps)] == first_steps
    assert len(new_plan) == (after - 1) + 4
    # The others learn it by gossip (adopting r0's epoch), not from the sensor.
    for agent in ("r1", "r2", "r3"):
        assert _plans_of(swarm, agent, mark)[0].split(" -> ")[: len(first_steps)] == first_steps
    assert _filled(swarm) == GOAL
    final = {a.record.depth for a in swarm.agents.values()}
    assert final == {after + 1 + (after - 1) + 4}  # sensor replan, the empties, four fills
    # Back at the problem's initial state (all empty) the epoch is new: old fills do not count.
    start = state_text(swarm.program.problem.initial)
    revisits = [e for e in swarm.log.of_kind("replan") if e.detail.endswith("state=" + start)]
    root_id = root_epoch(swarm.program.problem.initial).id
    assert revisits and all(not e.detail.startswith(f"epoch={root_id}") for e in revisits)
    # Reports keep coming; states, not readings, are compared: no further replans.
    swarm.run(50)
    assert {a.record.depth for a in swarm.agents.values()} == final


def test_work_done_before_a_late_report_is_not_lost(toy):
    """Red removed after step 2, reported only once area3 is half-laid with green."""
    swarm = toy("brick_layering", 2, k=3)
    r0 = swarm.agents["r0"]
    swarm.run_until(lambda: r0.record.depth == 2, 500)
    swarm.world.field["red"] += swarm.world.areas.pop(("area1", "red"))
    swarm.run_until(lambda: swarm.world.areas.get(("area3", "green"), 0) == 2, 100)
    swarm.sensor_targets = {"r0"}
    swarm.run(2)
    assert _plans_of(swarm, "r0")[-1].startswith("(empty-area2 yellow-brick)")
    assert r0.count("(fill-area3 green-brick)") == 2  # the half-laid row still counts
    swarm.run_until(swarm.all_done, 1000)
    assert _filled(swarm) == GOAL  # the toy world caps areas: a lost count would deadlock


def test_a_one_shot_report_reaches_the_swarm_even_if_its_fork_loses(toy):
    """The only agent told (a newcomer, epoch 0) forks below the swarm's depth; the report
    itself must travel, or the others finish with area1 empty."""
    swarm = toy("brick_layering", 3, k=3)
    swarm.run_until(lambda: swarm.agents["r0"].record.depth == 2, 200)
    swarm.world.field["red"] += swarm.world.areas.pop(("area1", "red"))
    late = swarm.add("late", (0.05, 0.0))
    late.sense_external(swarm.world.reading(swarm.now))  # once, like the runner's notification
    swarm.run(2)
    forks = [e for e in swarm.log.of_kind("replan") if e.agent == "late"]
    assert forks and "depth=1 " in forks[0].detail  # below the swarm's depth 2: it loses
    swarm.run_until(swarm.all_done, 1000)
    assert _filled(swarm) == GOAL
    assert all(a.record.sensed_at >= 0 for a in swarm.agents.values())


def test_removed_agent_others_finish(toy):
    swarm = toy("brick_layering", 4, k=3)
    swarm.run(4)  # r0 delivered once in step 1
    assert len(swarm.agents["r0"].tokens) >= 1
    swarm.remove("r0")
    swarm.remove("r1")
    swarm.run_until(swarm.all_done, 500)
    assert _filled(swarm) == GOAL


def test_late_joiner_catches_up_by_gossip(toy):
    swarm = toy("brick_layering", 3, k=3)
    swarm.run_until(lambda: swarm.agents["r0"].record.depth == 2, 200)
    swarm.run(1)
    late = swarm.add("late", (0.05, 0.0))
    assert late.record.depth == 0 and len(late.tokens) == 0
    swarm.run(3)
    leader = swarm.agents["r0"]
    assert late.epoch == leader.epoch
    assert late.count("(fill-area3 green-brick)") == leader.count("(fill-area3 green-brick)")
    swarm.run_until(swarm.all_done, 500)
    assert any(t.agent == "late" for t in leader.tokens)  # it worked, and others counted it
    assert _filled(swarm) == GOAL


def test_late_joiner_after_completion_is_done_without_working(toy):
    swarm = toy("brick_layering", 2, k=3)
    swarm.run_until(swarm.all_done, 200)
    late = swarm.add("late", (0.0, 0.1))
    swarm.run(3)
    assert late.done and late.epoch == swarm.agents["r0"].epoch
    assert not any(t.agent == "late" for t in late.tokens)


def test_lossy_delayed_radio_still_completes(toy):
    swarm = toy("brick_layering", 6, k=3, radio=Radio(range_m=10.0, loss=0.3, delay_ticks=2))
    swarm.run_until(swarm.all_done, 1500)
    assert _filled(swarm) == GOAL
    assert len({a.epoch for a in swarm.agents.values()}) == 1


def test_seeded_determinism(toy):
    def run(seed: int) -> str:
        swarm = toy("two_walls", 8, k=3, seed=seed, radio=Radio(range_m=10.0, loss=0.2, seed=seed))
        swarm.run_until(swarm.all_done, 500)
        return swarm.log.to_json()

    assert run(5) == run(5)
    assert run(5) != run(6)


def test_disabled_log_records_nothing_and_bad_options_fail(toy):
    log = EventLog(enabled=False)
    swarm = toy("brick_layering", 2, k=3, log=False)
    swarm.run_until(swarm.all_done, 200)
    assert len(swarm.log) == 0 and len(log) == 0
    program = swarm.program
    with pytest.raises(ConfigError, match="'random', 'round-robin'"):
        Agent("x", program, swarm.factory, index=0, seed=0, group_assignment="greedy")
    with pytest.raises(ConfigError, match="p_switch_groups"):
        Agent("x", program, swarm.factory, index=0, seed=0, p_switch_groups=2.0)


@pytest.mark.parametrize("observing", [False, True])
def test_tokens_lost_with_a_removed_agent_are_replaced_by_observation(toy, observing):
    """r0 works out of everyone's range, so its tokens are its own; it is removed. The area is
    full in the world but the others count less than its size: without observations they wait
    forever; with them (a robot sees the full row) they finish."""
    swarm = toy("brick_layering", 3, k=3, radio=Radio(range_m=1.0), observing=observing)
    swarm.positions["r0"] = (50.0, 0.0)
    swarm.run_until(lambda: len(swarm.agents["r0"].tokens) >= 2, 50)
    lost = len(swarm.agents["r0"].tokens)
    swarm.remove("r0")
    if not observing:
        swarm.run(400)
        assert swarm.world.in_area("area1") == 4
        assert all(a.count("(fill-area1 red-brick)") == 4 - lost for a in swarm.agents.values())
        assert not any(a.done for a in swarm.agents.values())
        return
    swarm.run_until(swarm.all_done, 1000)
    assert _filled(swarm) == GOAL
    observed = swarm.log.of_kind("observe")
    assert observed and "(fill-area1 red-brick) >= 4" in observed[0].detail
    # An observation is a floor, not a success: no count exceeds the area's size through it.
    r1 = swarm.agents["r1"]
    assert any(t.observed for t in r1.tokens)


def test_a_deeper_branch_without_the_report_is_left_for_the_sensed_one(toy):
    """Only r0 hears that red was removed; r1 and r2, out of range, finish step 3 meanwhile
    (a deeper epoch). When they meet, everyone takes the sensed branch (newest sensor
    information first), not the deeper one, and the swarm rebuilds area1 (the rows the
    others laid meanwhile are then seen full: observations)."""
    swarm = toy("brick_layering", 3, k=3, radio=Radio(range_m=1.0), observing=True)
    swarm.run_until(lambda: all(a.record.depth == 2 for a in swarm.agents.values()), 500)
    swarm.world.areas[("area1", "red")] = 0
    swarm.world.field["red"] += 4
    swarm.positions["r0"] = (50.0, 0.0)
    swarm.sensor_targets = {"r0"}
    swarm.run(1)
    swarm.sensor_targets = set()
    sensed = swarm.agents["r0"].record
    assert sensed.sensed_at >= 0
    swarm.run_until(lambda: swarm.agents["r1"].record.depth > sensed.depth, 500)
    deeper = swarm.agents["r1"].record
    assert deeper.sensed_at < sensed.sensed_at
    swarm.positions["r0"] = (0.05, 0.0)
    swarm.run(3)
    assert all(a.record.sensed_at >= sensed.sensed_at for a in swarm.agents.values())
    swarm.run_until(swarm.all_done, 2000)
    assert swarm.world.areas[("area1", "red")] == 4


def test_cached_counts_follow_every_token_and_epoch_change(toy):
    """Agent.count is cached until the token set, the epoch or the known records change: at
    every tick of a run with replans, adoptions, removals of agents and a lossy radio, every
    agent's cached count of every action equals the uncached one."""
    swarm = toy("brick_layering", 5, k=3, radio=Radio(range_m=10.0, loss=0.2, seed=3))
    ids = list(swarm.agents)
    keys = sorted({k for gp in swarm.agents[ids[0]]._preds for k in gp.value.counts})
    assert keys
    compared = nonzero = 0
    for tick in range(400):
        swarm.step()
        if tick == 60:
            swarm.remove(ids[1])
        for agent in swarm.agents.values():
            for key in keys:
                cached = agent.count(key)
                assert cached == agent._count(key)
                assert agent.count(key) == cached  # a cache hit gives it again
                compared += 1
                nonzero += cached != 0
        if swarm.all_done():
            break
    assert compared > 100 and nonzero > 0


@pytest.mark.parametrize("watching", [False, True])
def test_a_brick_knocked_out_of_a_finished_row_is_put_back(toy, watching):
    """area2 is full and counted when a yellow is knocked out of it (to the field) while the
    swarm fills area3. Without the row watch the swarm finishes with area2 short (the
    state says it contains yellow); with it (robots at area3 see area2 three yellows of
    four) the view counts as a sensor report of area2, the swarm replans, refills area2
    and completes the goal."""
    swarm = toy("brick_layering", 3, k=3, observing=True, watching=watching)
    swarm.run_until(lambda: swarm.world.areas.get(("area3", "green"), 0) >= 1, 2000)
    swarm.world.areas[("area2", "yellow")] -= 1
    swarm.world.field["yellow"] += 1
    swarm.run_until(swarm.all_done, 3000)
    rows = swarm.log.of_kind("row")
    if not watching:
        assert swarm.world.areas[("area2", "yellow")] == 3 and not rows
        return
    assert _filled(swarm) == GOAL
    assert rows and rows[0].detail == "area2 yellow=3"
    replans = [e for e in swarm.log.events if e.kind == "replan" and e.tick >= rows[0].tick]
    assert "(area2-empty)" in replans[0].detail
    assert all("area2-contains" not in e.detail for e in replans[:1])


@pytest.mark.parametrize("inspecting", [False, True])
def test_a_last_row_knocked_short_is_seen_before_the_agents_are_done(toy, inspecting):
    """The fourth white lands in area4 and one is knocked out at once: the tokens count the
    last row full. Without the last look the agents are done with area4 short; with it
    (``inspect_goal``: the robots look at every row before counting themselves done) the view
    is a sensor report of area4, the swarm replans, refills it and is done with the goal."""
    swarm = toy("brick_layering", 3, k=3, observing=True, inspect_goal=inspecting)
    swarm.run_until(lambda: swarm.world.areas.get(("area4", "white"), 0) >= 4, 3000)
    swarm.world.areas[("area4", "white")] -= 1
    swarm.world.field["white"] += 1
    swarm.run_until(swarm.all_done, 3000)
    rows = swarm.log.of_kind("row")
    if not inspecting:
        assert swarm.world.areas[("area4", "white")] == 3 and not rows
        assert not swarm.log.of_kind("inspect")
        return
    assert _filled(swarm) == GOAL
    assert [e.detail for e in rows][:1] == ["area4 white=3"]
    inspections = swarm.log.of_kind("inspect")
    assert len(inspections) >= 2 * len(swarm.agents)  # looked, replanned, looked again
    done = swarm.log.of_kind("done")
    assert min(e.tick for e in done) > rows[0].tick


def test_a_row_view_that_agrees_with_the_state_is_no_report(toy):
    """A whole view of a row is taken as a sensor report only when it changes the state: a
    full row (state: contains), a row being filled (state: empty) and an empty one are
    dropped; a finished row found short is taken, once (a second view at the same tick is
    not newer)."""
    swarm = toy("brick_layering", 2, k=3)
    agent = swarm.agents["r0"]
    swarm.run_until(lambda: agent.init("(area1-contains red-brick)"), 500)
    now = swarm.now
    agent._row_seen("area1", {"red": 4}, now)  # full, as the state says
    agent._row_seen("area2", {"yellow": 1}, now)  # being filled
    agent._row_seen("area3", {}, now)  # empty
    assert agent._reading is None and not swarm.log.of_kind("row")
    agent._row_seen("area1", {"red": 3, "yellow": 1}, now + 1)
    agent._row_seen("area1", {"red": 2}, now + 1)
    assert [e.detail for e in swarm.log.of_kind("row")] == ["area1 red=3 yellow=1"]
    assert agent.viewed("area1") and agent.sensor("area1", "red") == 3
