"""``pgswarm demo``: the main job, headless, on the default scenario (Brick Layering).

1. The shared plan every robot computes, then the paper's adaptability experiment: after plan
   step 2, 3 or 4 the red layer is taken out of area1 and each robot replans from the observed
   state, prepending the actions that clear the rows in front.
2. The mission run to completion by a 16-agent swarm in the flat world (summary, JSON, PNG).
3. The same executive in the MuJoCo twin: two LoCoBots lay one brick per row with physics
   grasping (a short run: the full 16 bricks take 4 robots ~20 simulated minutes, ~1.5 min
   here), then the twin rendered from above and from robot r0's camera. The twin swarm does
   not finish every seed yet: a twin run that ends without completing is reported as such
   (and in twin_run.json) and the demo goes on; errors and Ctrl-C stop it.

Usage: ``pgswarm demo [SCENARIO] [--plan-only] [--agents N] [--seed S] [--out DIR] [--force]
[--quiet]`` (SCENARIO: a shipped scenario's name, a folder or its scenario.yaml; default
brick_layering). Everything written goes into ``--out DIR`` (default out/demo/): flat.png,
flat.json, twin_run.png, twin_run.json, twin.png, twin_r0.png; files already there are refused
before anything runs unless ``--force``. ``--plan-only`` stops after 1. Each part starts with ``[k/4]`` and ends with the time it took; on a terminal the runs show a progress bar
(bricks laid toward the goal, the plan step most agents are on, agents, tick).
"""

from __future__ import annotations

import argparse
from collections.abc import Iterable
from typing import TYPE_CHECKING

from pgswarm.commands._common import (
    HelpFormatter,
    add_force,
    add_quiet,
    add_scenario,
    check_out_dir,
    check_seed,
    exit_epilog,
    scenario_of,
)
from pgswarm.exit_codes import OUTCOME_EXIT

if TYPE_CHECKING:
    from pgswarm.planning import Atom, ParallelPlan, PlanningProblem

__all__ = ["adaptability_state", "register", "run_demo"]

DEFAULT_SCENARIO = "brick_layering"
REMOVAL_STEPS = (2, 3, 4)
_OUTPUTS = ("flat.png", "flat.json", "twin_run.png", "twin_run.json", "twin.png", "twin_r0.png")
"""The files the demo writes into --out."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``demo`` subcommand."""
    p = subparsers.add_parser(
        "demo",
        help="plan Brick Layering and show the paper's adaptability replans",
        description=(
            "Plan a scenario with the shared GraphPlan planner and print the plan step by step "
            "(one swarm group per parallel action); for Brick Layering also replan after the "
            "red layer is removed following step 2, 3 or 4 (the paper's experiment 3)."
        ),
        epilog=exit_epilog(outcomes=True),
        formatter_class=HelpFormatter,
    )
    add_scenario(p, optional=DEFAULT_SCENARIO, alias=True)
    p.add_argument("--plan-only", action="store_true", help="print the plans, run no world")
    p.add_argument("--agents", type=int, default=16, help="flat-world swarm size")
    p.add_argument("--seed", type=int, default=0, help="seed of the runs")
    p.add_argument(
        "--out",
        default="out/demo",
        metavar="DIR",
        help=f"output folder: {', '.join(_OUTPUTS)} are written into it",
    )
    add_force(p)
    add_quiet(p)
    p.set_defaults(func=run_demo)


def _lines(steps: Iterable[Iterable[object]], indent: str = "  ") -> list[str]:
    out = []
    for i, step in enumerate(steps):
        acts = [str(a) for a in step]
        groups = f"   [{len(acts)} groups]" if len(acts) > 1 else ""
        out.append(f"{indent}step {i + 1}: " + "  ".join(acts) + groups)
    return out


def adaptability_state(
    problem: PlanningProblem, plan: ParallelPlan, after_step: int
) -> frozenset[Atom]:
    """The Brick Layering state after ``after_step`` steps of ``plan`` with area1 cleared.

    The plan's effects are applied from the initial state, then every (area1-contains X) is
    made false and (area1-empty) true, as when the red bricks go back to the field.
    """
    from pgswarm.planning import Atom, instantiate

    state = frozenset(problem.initial)
    for step in plan.steps[:after_step]:
        grounded = [instantiate(problem, a) for a in step.actions]
        deleted = frozenset().union(*(g.delete for g in grounded if g is not None))
        added = frozenset().union(*(g.add for g in grounded if g is not None))
        state = (state - deleted) | added
    kept = frozenset(a for a in state if a.predicate != "area1-contains")
    return kept | {Atom("area1-empty")}


def run_demo(args: argparse.Namespace) -> int:
    """Print the scenario's plan and, for Brick Layering, the adaptability replans."""
    from pgswarm.planning import load_problem, make_plan
    from pgswarm.scenario import load_scenario

    scenario = load_scenario(scenario_of(args, DEFAULT_SCENARIO) or DEFAULT_SCENARIO)
    if not getattr(args, "plan_only", True):
        _check_outputs(args)
    problem = load_problem(scenario.domain_path, scenario.problem_path)
    plan = make_plan(problem)
    parts = 1 if getattr(args, "plan_only", True) else 4
    print(f"[1/{parts}] The plan. Scenario {scenario.name}: {scenario.summary}")
    print(
        f"\nEvery robot plans {problem.name} independently and gets the same {len(plan)}-step "
        f"plan ({plan.info['time_s'] * 1e3:.1f} ms, GraphPlan, step-optimal):"
    )
    print("\n".join(_lines(plan.steps)))
    if "area1-contains" in problem.domain.predicates:
        _print_adaptability(problem, plan)
    if getattr(args, "plan_only", True):
        return 0
    return _run_worlds(scenario.name, args)


def _check_outputs(args: argparse.Namespace) -> None:
    """Refuse, before anything runs, a bad --out or files of an earlier demo (without --force)."""
    check_seed(args.seed)
    check_out_dir(args.out, _OUTPUTS, bool(getattr(args, "force", False)))


def _run_worlds(scenario: str, args: argparse.Namespace) -> int:
    """Run the flat-world mission and render the twin through the CLI's own commands."""
    from pathlib import Path

    from pgswarm.cli import main as cli

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    clock = _Clock()
    extra = [*(["--force"] if getattr(args, "force", False) else [])]
    extra += ["--quiet"] if getattr(args, "quiet", False) else []
    print(f"\n[2/4] The swarm at work: {args.agents} agents in the flat world (paper's sizes)")
    code = cli(
        [
            "run",
            scenario,
            "--world",
            "flat",
            "--agents",
            str(args.agents),
            "--seed",
            str(args.seed),
            "--png",
            str(out / "flat.png"),
            "--json",
            str(out / "flat.json"),
            *extra,
        ]
    )
    clock.done(2)
    if code != 0:
        return code
    print("\n[3/4] The same executive in the MuJoCo twin: 2 LoCoBots, one brick per row, physics")
    code = cli(
        [
            *("run", scenario, "--world", "twin", "--agents", "2", "--bricks-per-area", "1"),
            *("--seed", str(args.seed), "--png", str(out / "twin_run.png")),
            *("--json", str(out / "twin_run.json")),
            *extra,
        ]
    )
    clock.done(3)
    outcomes = {c: name for name, c in OUTCOME_EXIT.items()}
    if code in outcomes and code not in (0, OUTCOME_EXIT["interrupted"]):
        # An honest outcome, not an error: the twin swarm does not finish every seed yet (the
        # README's figures say how often). The demo goes on; the result file records it.
        print(
            f"  (the twin run ended '{outcomes[code]}' (exit {code}); the demo goes on: see "
            f"{out / 'twin_run.json'})"
        )
    elif code != 0:
        return code
    print("\n[4/4] The MuJoCo twin (rendered headless):")
    code = cli(["view", scenario, "--seed", str(args.seed), "--png", str(out / "twin.png"), *extra])
    clock.done(4)
    return code


class _Clock:
    """Prints how long each part of the demo took and the total so far."""

    def __init__(self) -> None:
        import time

        self._now = time.perf_counter
        self.start = self.last = self._now()

    def done(self, part: int) -> None:
        now = self._now()
        print(
            f"[{part}/4] done in {now - self.last:.1f} s ({now - self.start:.1f} s of the demo "
            "so far)",
            flush=True,
        )
        self.last = now


def _print_adaptability(problem: PlanningProblem, plan: ParallelPlan) -> None:
    """The paper's experiment 3: replans after the red layer is removed after step 2, 3, 4."""
    from pgswarm.planning import make_plan

    print(
        "\nAdaptability (paper, experiment 3): the red layer is removed from area1 after a "
        "step;\nthe sensor tells the robots, and each replans from what it now knows:"
    )
    for k in REMOVAL_STEPS:
        state = adaptability_state(problem, plan, k)
        replan = make_plan(problem.with_initial(state))
        tail = replan.steps[len(replan) - len(plan) :] if len(replan) >= len(plan) else ()
        prefix = replan.steps[: len(replan) - len(plan)]
        keeps = tuple(tail) == plan.steps
        print(
            f"\n after step {k}: {len(replan)} steps ({replan.info['time_s'] * 1e3:.1f} ms); "
            + (
                f"prepends {' '.join(str(s) for s in prefix)} to the original plan"
                if keeps
                else "a different plan"
            )
        )
        print("\n".join(_lines(replan.steps, "    ")))
