"""Plan validation by simulation, independent of the planner.

From the initial state, each step is checked: every action applicable in the state before the
step, no two actions of the step interfering (one deleting what the other needs or adds, or
adding what the other needs false; an atom deleted and re-added counts as deleted, the
standard parallel semantics), then all effects applied. The goal must hold at the end.
"""

from __future__ import annotations

from pgswarm.planning.atoms import Action
from pgswarm.planning.errors import InvalidPlanError, PddlError
from pgswarm.planning.grounding import GroundAction, Task, instantiate
from pgswarm.planning.plan import ParallelPlan
from pgswarm.planning.problem import PlanningProblem

__all__ = ["interferes", "validate_plan"]


def interferes(a: GroundAction, b: GroundAction) -> str | None:
    """Why ``a`` and ``b`` cannot share a step (None when they can)."""
    for x, y in ((a, b), (b, a)):
        clash = x.deletes_all & (y.pre_pos | y.add)
        if clash:
            return f"{x.action} deletes {min(clash)}, which {y.action} needs or adds"
        clash = x.add & y.pre_neg
        if clash:
            return f"{x.action} adds {min(clash)}, which {y.action} needs false"
    return None


def _lookup(source: PlanningProblem | Task, action: Action, step: int) -> GroundAction:
    if isinstance(source, Task):
        ga = source.action(action)
        if ga is None:
            raise InvalidPlanError("not a reachable ground action of the task", step, str(action))
        return ga
    try:
        found = instantiate(source, action)
    except PddlError as exc:
        raise InvalidPlanError(exc.detail, step, str(action)) from None
    if found is None:
        raise InvalidPlanError(
            "arguments violate the action's equality constraints", step, str(action)
        )
    return found


def validate_plan(problem_or_task: PlanningProblem | Task, plan: ParallelPlan) -> None:
    """Raise InvalidPlanError (naming the step, the action and why) unless ``plan`` solves it."""
    state = frozenset(problem_or_task.initial)
    for i, step in enumerate(plan.steps):
        grounded = [_lookup(problem_or_task, a, i) for a in step.actions]
        if len({g.action for g in grounded}) != len(grounded):
            raise InvalidPlanError("the step lists an action twice", i)
        for ga in grounded:
            missing = ga.pre_pos - state
            if missing:
                raise InvalidPlanError(f"precondition {min(missing)} is false", i, str(ga.action))
            wrong = ga.pre_neg & state
            if wrong:
                raise InvalidPlanError(
                    f"negative precondition (not {min(wrong)}) is false", i, str(ga.action)
                )
        for j, a in enumerate(grounded):
            for b in grounded[j + 1 :]:
                why = interferes(a, b)
                if why is not None:
                    raise InvalidPlanError(f"actions interfere: {why}", i)
        deleted = frozenset().union(*(g.delete for g in grounded))
        added = frozenset().union(*(g.add for g in grounded))
        state = (state - deleted) | added
    missing = problem_or_task.goal_pos - state
    if missing:
        raise InvalidPlanError(f"goal {min(missing)} is false at the end")
    wrong = problem_or_task.goal_neg & state
    if wrong:
        raise InvalidPlanError(f"goal (not {min(wrong)}) is false at the end")
