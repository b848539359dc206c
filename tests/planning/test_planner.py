"""make_plan / plan_files: the entry points the executive calls on every replan."""

from __future__ import annotations

import pytest

from pgswarm.planning import (
    Atom,
    PddlError,
    UnsolvableError,
    load_problem,
    make_plan,
    plan_files,
)

from .conftest import DATA, SCENARIOS, scenario_problem


def test_plan_files_equals_make_plan() -> None:
    d, p = SCENARIOS / "two_walls/domain.pddl", SCENARIOS / "two_walls/problem.pddl"
    assert plan_files(d, p) == make_plan(load_problem(d, p))


def test_replanning_after_every_step_shortens_the_plan() -> None:
    problem = scenario_problem("brick_layering")
    plan = make_plan(problem)
    state = set(problem.initial)
    area_of = {"red-brick": 1, "yellow-brick": 2, "green-brick": 3, "white-brick": 4}
    for k, step in enumerate(plan, start=1):
        (act,) = step.actions
        area = area_of[act.args[0]]
        state.discard(Atom(f"area{area}-empty"))
        state.add(Atom(f"area{area}-contains", act.args))
        replan = make_plan(problem.with_initial(state))
        assert replan.steps == plan.steps[k:]


def test_errors_propagate() -> None:
    with pytest.raises(PddlError):
        plan_files(DATA / "bad" / "unclosed-domain.pddl", DATA / "gripper-4.pddl")
    with pytest.raises(UnsolvableError):
        plan_files(DATA / "pigeonhole-domain.pddl", DATA / "pigeonhole-3in2.pddl")
