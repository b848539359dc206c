"""validate_plan: accepts real plans, names the step, action and reason of bad ones."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from pgswarm.planning import (
    InvalidPlanError,
    ParallelPlan,
    PlanningProblem,
    ground,
    make_plan,
    parse_action,
    validate_plan,
)

from .conftest import data_problem, scenario_problem


def plan_of(*steps: list[str]) -> ParallelPlan:
    return ParallelPlan.of([[parse_action(t) for t in s] for s in steps])


FILLS = [
    ["(fill-area1 red-brick)"],
    ["(fill-area2 yellow-brick)"],
    ["(fill-area3 green-brick)"],
    ["(fill-area4 white-brick)"],
]


@pytest.mark.parametrize("use_task", [False, True])
def test_valid_plan_passes(use_task: bool) -> None:
    p = scenario_problem("brick_layering")
    validate_plan(ground(p) if use_task else p, plan_of(*FILLS))


@pytest.mark.parametrize("use_task", [False, True])
def test_inapplicable_action_is_named(use_task: bool) -> None:
    p = scenario_problem("brick_layering")
    bad = plan_of(FILLS[0], FILLS[2], FILLS[1], FILLS[3])  # area3 filled before area2
    with pytest.raises(InvalidPlanError) as info:
        validate_plan(ground(p) if use_task else p, bad)
    err = info.value
    assert err.step == 2  # 0-based: the third step
    assert err.action == "(fill-area2 yellow-brick)"
    assert "precondition (area3-empty) is false" in str(err)
    assert str(err).startswith("plan step 3 action (fill-area2 yellow-brick)")


def test_interfering_actions_in_one_step() -> None:
    p = scenario_problem("brick_layering")
    with pytest.raises(InvalidPlanError, match=r"interfere.*deletes \(area2-empty\)") as info:
        validate_plan(p, plan_of(["(fill-area2 yellow-brick)", "(fill-area1 red-brick)"]))
    assert info.value.step == 0


def test_negative_precondition_interference() -> None:
    p = data_problem("pigeonhole-domain", "pigeonhole-2in2")
    with pytest.raises(InvalidPlanError, match="needs false"):
        validate_plan(p, plan_of(["(place p1 h1)", "(place p2 h1)"]))
    with pytest.raises(InvalidPlanError, match=r"negative precondition \(not \(occupied h1\)\)"):
        validate_plan(p, plan_of(["(place p1 h1)"], ["(place p2 h1)"]))


def test_goal_not_reached() -> None:
    p = scenario_problem("brick_layering")
    with pytest.raises(
        InvalidPlanError, match="goal \\(area4-contains white-brick\\) is false"
    ) as info:
        validate_plan(p, plan_of(*FILLS[:3]))
    assert info.value.step is None


def test_unknown_actions(gripper: Callable[[int], PlanningProblem]) -> None:
    p = gripper(2)
    with pytest.raises(InvalidPlanError, match="unknown action 'fly'"):
        validate_plan(p, plan_of(["(fly rooma)"]))
    with pytest.raises(InvalidPlanError, match="wrong arity"):
        validate_plan(p, plan_of(["(move rooma)"]))
    with pytest.raises(InvalidPlanError, match="equality"):
        validate_plan(p, plan_of(["(move rooma rooma)"]))
    with pytest.raises(InvalidPlanError, match="not a reachable ground action"):
        validate_plan(ground(p), plan_of(["(move rooma rooma)"]))


def test_validator_is_independent_of_the_planner(gripper: Callable[[int], PlanningProblem]) -> None:
    """Dropping any one action from a real plan must make it invalid."""
    p = gripper(2)
    plan = make_plan(p)
    validate_plan(p, plan)
    for i, step in enumerate(plan):
        for act in step:
            steps = [list(s.actions) for s in plan]
            steps[i].remove(act)
            with pytest.raises(InvalidPlanError):
                validate_plan(p, ParallelPlan.of(steps))
