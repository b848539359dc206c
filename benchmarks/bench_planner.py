"""Planner speed: plan time for the scenarios and classic instances, median of several runs.

Run: ``.venv/bin/python benchmarks/bench_planner.py [--repeat 5] [--big]``. Prints a table; the
goals (Brick Layering under 5 ms, gripper with 10 balls under 10 s on one core) are printed
next to the figures, never asserted. ``--big`` adds larger gripper instances and GraphPlan
without the symmetry-aware nogoods on gripper 8.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from pgswarm.planning import (  # noqa: E402
    Atom,
    ParallelPlan,
    PlanningProblem,
    UnsolvableError,
    ground,
    load_domain,
    load_problem,
    make_plan,
    parse_problem,
)

DATA = ROOT / "tests" / "planning" / "data"
SCEN = ROOT / "pgswarm" / "assets" / "scenarios"


def gripper(n: int) -> PlanningProblem:
    """Gripper with n balls from rooma to roomb."""
    balls = " ".join(f"ball{i}" for i in range(1, n + 1))
    init = " ".join(f"(at ball{i} rooma)" for i in range(1, n + 1))
    goal = " ".join(f"(at ball{i} roomb)" for i in range(1, n + 1))
    text = (
        f"(define (problem gripper-{n}) (:domain gripper)"
        f" (:objects rooma roomb - room {balls} - ball left right - gripper)"
        f" (:init (at-robby rooma) (free left) (free right) {init}) (:goal (and {goal})))"
    )
    return parse_problem(text, load_domain(DATA / "gripper-domain.pddl"))


def timed(
    fn: Callable[[], ParallelPlan | None], repeat: int
) -> tuple[list[float], ParallelPlan | None]:
    times, result = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        result = fn()
        times.append(time.perf_counter() - t0)
    return times, result


def solve(problem: PlanningProblem, symmetry: bool = True) -> Callable[[], ParallelPlan | None]:
    def run() -> ParallelPlan | None:
        try:
            return make_plan(problem, symmetry=symmetry)
        except UnsolvableError:
            return None

    return run


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5, help="runs per instance (median reported)")
    ap.add_argument("--big", action="store_true", help="add larger and no-symmetry instances")
    args = ap.parse_args()

    brick = load_problem(SCEN / "brick_layering/domain.pddl", SCEN / "brick_layering/problem.pddl")
    observed = frozenset(
        {Atom("area1-empty"), Atom("area2-contains", ("yellow-brick",))}
        | {Atom("area3-empty"), Atom("area4-empty")}
    )
    cases: list[tuple[str, Callable[[], ParallelPlan | None], str]] = [
        ("brick_layering (empty)", solve(brick), "< 5 ms"),
        (
            "brick_layering replan: with_initial + plan",
            lambda: make_plan(brick.with_initial(observed)),
            "< 5 ms",
        ),
    ]
    for k in (2, 3, 4):
        p = load_problem(
            SCEN / "brick_layering/domain.pddl",
            SCEN / f"brick_layering/problems/after_step{k}.pddl",
        )
        cases.append((f"brick_layering after_step{k}", solve(p), "< 5 ms"))
    cases.append(
        (
            "two_walls",
            solve(load_problem(SCEN / "two_walls/domain.pddl", SCEN / "two_walls/problem.pddl")),
            "",
        )
    )
    for d, name in [
        ("blocksworld-domain", "blocksworld-sussman"),
        ("blocksworld-domain", "blocksworld-reverse4"),
        ("logistics-domain", "logistics-2cities"),
        ("pigeonhole-domain", "pigeonhole-3in2"),
    ]:
        cases.append((name, solve(load_problem(DATA / f"{d}.pddl", DATA / f"{name}.pddl")), ""))
    sizes = [4, 6, 8, 10] + ([12, 16, 20] if args.big else [])
    for n in sizes:
        cases.append((f"gripper-{n}", solve(gripper(n)), "< 10 s" if n == 10 else ""))
    cases.append(("gripper-6 without symmetry", solve(gripper(6), symmetry=False), ""))
    if args.big:
        cases.append(("gripper-8 without symmetry", solve(gripper(8), symmetry=False), ""))

    print(f"planner benchmark: median of {args.repeat} runs, one process, perf_counter")
    header = f"{'instance':<44} {'steps':>5} {'acts':>5} {'levels':>6} {'nodes':>7} {'median':>10} {'min':>10}  goal"
    print(header)
    print("-" * len(header))
    for name, fn, goal in cases:
        slow = name in ("gripper-16", "gripper-20", "gripper-8 without symmetry")
        times, plan = timed(fn, min(args.repeat, 3) if slow else args.repeat)
        med, low = statistics.median(times), min(times)
        steps = "unsol" if plan is None else str(len(plan))
        acts = "-" if plan is None else str(len(plan.actions()))
        nodes = "-" if plan is None else str(plan.info.get("nodes", "-"))
        levels = "-" if plan is None else str(plan.info.get("levels", "-"))
        print(
            f"{name:<44} {steps:>5} {acts:>5} {levels:>6} {nodes:>7} "
            f"{fmt(med):>10} {fmt(low):>10}  {goal}"
        )
    t0 = time.perf_counter()
    task = ground(gripper(10))
    print(
        f"\n(grounding gripper-10 alone: {fmt(time.perf_counter() - t0)}, {len(task.actions)} actions)"
    )
    return 0


def fmt(seconds: float) -> str:
    return f"{seconds * 1e3:.2f} ms" if seconds < 1 else f"{seconds:.2f} s"


if __name__ == "__main__":
    sys.exit(main())
