"""M_act / M_pred as data: the scenario mappings load, ground, and fail with named keys."""

from __future__ import annotations

import copy
from typing import Any

import pytest

from pgswarm.behaviors import Collect, register_behavior
from pgswarm.errors import ConfigError
from pgswarm.executive.expressions import FixedContext
from pgswarm.executive.mappings import Mappings, SwarmProgram
from pgswarm.planning import Action, Atom, load_problem
from pgswarm.scenario import load_scenario


@pytest.fixture(scope="module")
def brick():
    scenario = load_scenario("brick_layering")
    problem = load_problem(scenario.domain_path, scenario.problem_path)
    return scenario, problem


def _load(brick, edit) -> Mappings:
    scenario, problem = brick
    raw: dict[str, Any] = copy.deepcopy(dict(scenario.mappings))
    edit(raw)
    return Mappings(raw, problem, scenario.layout().area_sizes(), "scenario.yaml")


@pytest.mark.parametrize("name", ["brick_layering", "two_walls"])
@pytest.mark.parametrize("layout", ["physical", "large"])
def test_scenarios_load_and_ground(name, layout):
    program = SwarmProgram.from_scenario(load_scenario(name), layout)
    preds = program.mappings.ground_predicates()
    assert [p.atom for p in preds] == list(program.problem.atoms())
    plan = program.plan_for(program.problem.initial)
    assert plan is not None
    for step in plan.steps:
        for action in step.actions:
            ga = program.mappings.ground_action(action)
            assert ga.behavior == "collect"
            dest = ga.params["destination"]
            assert dest in program.area_sizes
            assert ga.params["source"] == "field"
            assert ga.params["item"] in ("red", "yellow", "green", "white")
            assert ga.complete.counts == {ga.key}


def test_parameters_are_substituted_and_translated(brick):
    m = _load(brick, lambda raw: None)
    ga = m.ground_action(Action("empty-area2", ("yellow-brick",)))
    assert dict(ga.params) == {"item": "yellow", "source": "area2", "destination": "field"}
    assert ga.key == "(empty-area2 yellow-brick)"


def _Ctx(counts=None, init=(), sensor=None) -> FixedContext:  # noqa: N802
    return FixedContext(counts or {}, frozenset(init), sensor)


def _value(m: Mappings, atom: str, ctx: FixedContext) -> bool:
    by_key = {p.key: p for p in m.ground_predicates()}
    return bool(by_key[atom].value.fn(ctx))


def test_predicates_hold_their_initial_value_until_the_action_completes(brick):
    """The paper's rule (fills - empties == size) with hysteresis over the plan's start."""
    m = _load(brick, lambda raw: None)
    start = {"(area1-empty)", "(area2-empty)"}
    half = _Ctx({"(fill-area1 red-brick)": 2}, start)
    assert _value(m, "(area1-empty)", half)  # half-filled: still empty for planning
    assert not _value(m, "(area1-contains red-brick)", half)
    full = _Ctx({"(fill-area1 red-brick)": 4}, start)
    assert not _value(m, "(area1-empty)", full)
    assert _value(m, "(area1-contains red-brick)", full)
    # Emptying area2 of yellow: contains until the last one is gone.
    filled = {"(area2-contains yellow-brick)", "(area1-contains red-brick)"}
    emptying = _Ctx({"(empty-area2 yellow-brick)": 3}, filled)
    assert _value(m, "(area2-contains yellow-brick)", emptying)
    assert not _value(m, "(area2-empty)", emptying)
    emptied = _Ctx({"(empty-area2 yellow-brick)": 4}, filled)
    assert not _value(m, "(area2-contains yellow-brick)", emptied)
    assert _value(m, "(area2-empty)", emptied)


def test_sensor_reports_override_token_counts(brick):
    m = _load(brick, lambda raw: None)
    filled = {"(area1-contains red-brick)"}
    removed = _Ctx({}, filled, sensor={("area1", "red"): 0})
    assert not _value(m, "(area1-contains red-brick)", removed)
    assert _value(m, "(area1-empty)", removed)
    intact = _Ctx({}, filled, sensor={("area1", "red"): 4})
    assert _value(m, "(area1-contains red-brick)", intact)
    # A report that does not cover area2 leaves area2 to the tokens.
    assert _value(m, "(area2-empty)", _Ctx({}, {"(area2-empty)"}, sensor={("area1", "red"): 0}))


def _set(path: list[str], value: Any):
    def edit(raw: dict[str, Any]) -> None:
        node = raw
        for key in path[:-1]:
            node = node[key]
        if value is _DELETE:
            del node[path[-1]]
        else:
            node[path[-1]] = value

    return edit


_DELETE = object()


@pytest.mark.parametrize(
    ("path", "value", "key", "words"),
    [
        (
            ["actions", "fill-area1", "behavior"],
            "dance",
            "mappings.actions.fill-area1.behavior",
            ["dance", "'collect'"],
        ),
        (
            ["actions", "fill-area9"],
            {"behavior": "collect"},
            "mappings.actions.fill-area9",
            ["'fill-area1'"],
        ),
        (["actions", "empty-area3"], _DELETE, "mappings.actions.empty-area3", ["no mapping"]),
        (["predicates", "area2-empty"], _DELETE, "mappings.predicates.area2-empty", ["no mapping"]),
        (
            ["predicates", "area9-empty"],
            "true",
            "mappings.predicates.area9-empty",
            ["'area1-empty'"],
        ),
        (
            ["predicates", "area1-empty"],
            "count(fill-area1 *) <",
            "mappings.predicates.area1-empty",
            ["bad expression", "end"],
        ),
        (
            ["predicates", "area1-empty"],
            "size(area7) > 0",
            "mappings.predicates.area1-empty",
            ["unknown area 'area7'", "'area4'"],
        ),
        (
            ["actions", "fill-area1", "complete_when"],
            "count(fill-area1 ?colour) >= 4",
            "mappings.actions.fill-area1.complete_when",
            ["?colour", "'?item'"],
        ),
        (
            ["actions", "fill-area1", "complete_when"],
            "count(fly-area1 ?item) >= 4",
            "mappings.actions.fill-area1.complete_when",
            ["unknown action 'fly-area1'"],
        ),
        (
            ["actions", "fill-area1", "complete_when"],
            "count(fill-area1) >= 4",
            "mappings.actions.fill-area1.complete_when",
            ["takes 1 argument"],
        ),
        (
            ["actions", "fill-area1", "complete_when"],
            "__import__(os)",
            "mappings.actions.fill-area1.complete_when",
            ["unknown name"],
        ),
        (
            ["actions", "fill-area1", "params", "destination"],
            "area7",
            "mappings.actions.fill-area1.params.destination",
            ["unknown area 'area7'", "'field'"],
        ),
        (
            ["actions", "fill-area1", "params", "speed"],
            "fast",
            "mappings.actions.fill-area1.params.speed",
            ["'destination'"],
        ),
        (
            ["actions", "fill-area1", "params", "item"],
            "?colour",
            "mappings.actions.fill-area1.params.item",
            ["'?item'"],
        ),
        (["objects", "blue-brick"], "blue", "mappings.objects.blue-brick", ["'red-brick'"]),
        (["colour"], {}, "mappings.colour", ["'actions'"]),
    ],
)
def test_errors_name_the_key(brick, path, value, key, words):
    with pytest.raises(ConfigError) as info:
        _load(brick, _set(path, value))
    err = info.value
    assert err.key == key
    assert "scenario.yaml" in str(err)
    for w in words:
        assert w in str(err), (w, str(err))


def test_registered_behaviours_become_valid(brick):
    register_behavior(
        "collect-gently", Collect.from_params, ("item", "source", "destination"), ("source",)
    )
    m = _load(brick, _set(["actions", "fill-area1", "behavior"], "collect-gently"))
    assert m.ground_action(Action("fill-area1", ("red-brick",))).behavior == "collect-gently"


def test_plan_cache_and_goal(brick):
    program = SwarmProgram.from_scenario(brick[0])
    p1 = program.plan_for(program.problem.initial)
    assert program.plan_for(program.problem.initial) is p1
    # No area empty and none holding anything: no action applies, so no plan.
    assert program.plan_for(frozenset()) is None
    assert program.plan_for(frozenset({Atom("area1-empty")})) is None
    goal = frozenset(program.problem.goal_pos)
    assert program.goal_holds(goal) and not program.goal_holds(program.problem.initial)
