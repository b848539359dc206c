"""The planner entry points: a PlanningProblem (or PDDL files) -> a ParallelPlan."""

from __future__ import annotations

import time
from pathlib import Path

from pgswarm.planning.graphplan import graphplan
from pgswarm.planning.grounding import ground
from pgswarm.planning.pddl import load_problem
from pgswarm.planning.plan import ParallelPlan
from pgswarm.planning.problem import PlanningProblem

__all__ = ["make_plan", "plan_files"]


def make_plan(problem: PlanningProblem, *, symmetry: bool = True) -> ParallelPlan:
    """Ground ``problem`` and run GraphPlan: a step-optimal parallel plan.

    Raises UnsolvableError when no plan exists. ``plan.info["time_s"]`` is the whole time,
    grounding included [s]; with action costs ``plan.info["cost"]`` is the plan's total cost
    (step-optimal, cheaper achievers preferred, not cost-optimal: see :func:`graphplan`).
    """
    t0 = time.perf_counter()
    task = ground(problem)
    plan = graphplan(task, symmetry=symmetry)
    info = dict(plan.info)
    info["time_s"] = time.perf_counter() - t0
    info["problem"] = problem.name
    info["domain"] = problem.domain_name
    return ParallelPlan(plan.steps, info)


def plan_files(
    domain_path: str | Path, problem_path: str | Path, *, strict: bool = False
) -> ParallelPlan:
    """Load two PDDL files and plan. Raises PddlError or UnsolvableError.

    strict: the pedantic PDDL reading (see :func:`~pgswarm.planning.pddl.parse_domain`).
    """
    return make_plan(load_problem(domain_path, problem_path, strict=strict))
