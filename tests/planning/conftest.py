"""Shared fixtures of the planning tests: data paths, generated problems, a brute-force planner."""

from __future__ import annotations

import itertools
from collections.abc import Callable
from pathlib import Path

import pytest

from pgswarm.planning import (
    GroundAction,
    PlanningProblem,
    Task,
    load_domain,
    load_problem,
    parse_problem,
)
from pgswarm.planning.validate import interferes

DATA = Path(__file__).resolve().parent / "data"
SCENARIOS = Path(__file__).resolve().parents[2] / "pgswarm" / "assets" / "scenarios"


def gripper_text(n: int) -> str:
    """Gripper with n balls in rooma, all wanted in roomb."""
    balls = " ".join(f"ball{i}" for i in range(1, n + 1))
    init = " ".join(f"(at ball{i} rooma)" for i in range(1, n + 1))
    goal = " ".join(f"(at ball{i} roomb)" for i in range(1, n + 1))
    return (
        f"(define (problem gripper-{n}) (:domain gripper)\n"
        f"  (:objects rooma roomb - room {balls} - ball left right - gripper)\n"
        f"  (:init (at-robby rooma) (free left) (free right) {init})\n"
        f"  (:goal (and {goal})))\n"
    )


@pytest.fixture(scope="session")
def gripper() -> Callable[[int], PlanningProblem]:
    """A factory: n -> the gripper problem with n balls."""
    domain = load_domain(DATA / "gripper-domain.pddl")
    return lambda n: parse_problem(gripper_text(n), domain)


def data_problem(domain: str, problem: str) -> PlanningProblem:
    """Load tests/planning/data/<domain>.pddl and <problem>.pddl."""
    return load_problem(DATA / f"{domain}.pddl", DATA / f"{problem}.pddl")


def scenario_problem(name: str, problem: str = "problem.pddl") -> PlanningProblem:
    """Load a scenario's domain with one of its problem files."""
    return load_problem(SCENARIOS / name / "domain.pddl", SCENARIOS / name / problem)


def _compatible_sets(actions: list[GroundAction]) -> list[tuple[GroundAction, ...]]:
    """Every non-empty set of pairwise non-interfering actions."""
    out: list[tuple[GroundAction, ...]] = []

    def rec(start: int, chosen: tuple[GroundAction, ...]) -> None:
        for i in range(start, len(actions)):
            a = actions[i]
            if all(interferes(a, b) is None for b in chosen):
                out.append((*chosen, a))
                rec(i + 1, (*chosen, a))

    rec(0, ())
    return out


def brute_force_steps(task: Task, limit: int = 30) -> int | None:
    """Fewest parallel steps to the goal by breadth-first search over states (None: none).

    Independent of GraphPlan: a step is any non-empty set of applicable, pairwise
    non-interfering actions.
    """
    frontier = {task.initial}
    seen = set(frontier)
    for depth in itertools.count():
        if any(task.goal_reached(s) for s in frontier):
            return depth
        if depth >= limit or not frontier:
            return None
        nxt = set()
        for state in frontier:
            applicable = [ga for ga in task.actions if ga.applicable(state)]
            for group in _compatible_sets(applicable):
                deleted = frozenset().union(*(g.delete for g in group))
                added = frozenset().union(*(g.add for g in group))
                new = (state - deleted) | added
                if new not in seen:
                    seen.add(new)
                    nxt.add(new)
        frontier = nxt
    return None


@pytest.fixture(autouse=True)
def every_plan_checked(request: pytest.FixtureRequest, monkeypatch: pytest.MonkeyPatch) -> list:
    """Every plan the planner returns in these tests passes the independent plan checker."""
    from .plan_check import install

    return install(monkeypatch, request.module)
