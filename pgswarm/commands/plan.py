"""``pgswarm plan DOMAIN PROBLEM [--json]``: plan a PDDL problem with GraphPlan and print it.

Text output: one line per step, parallel actions side by side; a summary goes to stderr.
``--json``: ``{"steps": [["(fill-area1 red-brick)"], ...], "length": 4, "planner": ...}``.
``--scenario NAME [PROBLEM]``: the scenario's domain and problem, or one of its other problem
files (a path, or a name under ``scenarios/NAME/problems/`` such as ``after_step2``).

Exit codes: 0 with a plan, 2 for an unsolvable problem, 1 for bad input.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from pgswarm.errors import InputError

__all__ = ["EXIT_UNSOLVABLE", "register", "resolve_files", "run"]

EXIT_UNSOLVABLE = 2


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``plan`` subcommand."""
    p = subparsers.add_parser(
        "plan",
        help="plan a PDDL domain + problem with GraphPlan (step-optimal parallel plan)",
        description=(
            "Parse a PDDL domain and problem (STRIPS, typing, negative preconditions, "
            "equality), ground them and run GraphPlan. Prints one line per step with the "
            "step's parallel actions side by side, or JSON with --json. Exit code 0 with a "
            "plan, 2 when the problem is unsolvable, 1 on bad input."
        ),
    )
    p.add_argument(
        "files",
        nargs="*",
        metavar="FILE",
        help="DOMAIN PROBLEM; with --scenario, an optional PROBLEM (path or problems/ name)",
    )
    p.add_argument("--scenario", default=None, help="use scenarios/<name>'s PDDL files")
    p.add_argument("--json", action="store_true", help="print the plan as JSON")
    p.add_argument(
        "--no-symmetry",
        action="store_true",
        help="do not use object symmetry in the search (same plan, slower on symmetric tasks)",
    )
    p.set_defaults(func=run)


def resolve_files(scenario: str | None, files: list[str]) -> tuple[Path, Path]:
    """The (domain, problem) paths for the command's arguments. Raises InputError."""
    if scenario is None:
        if len(files) != 2:
            raise InputError(
                f"expected DOMAIN PROBLEM (two PDDL files), got {len(files)} file argument(s); "
                "or use --scenario NAME"
            )
        return Path(files[0]), Path(files[1])
    from pgswarm.scenario import load_scenario

    sc = load_scenario(scenario)
    if not files:
        return sc.domain_path, sc.problem_path
    if len(files) > 1:
        raise InputError(f"with --scenario give at most one PROBLEM, got {len(files)} files")
    candidate = Path(files[0])
    if candidate.is_file():
        return sc.domain_path, candidate
    problems = sc.directory / "problems"
    named = problems / (files[0] if files[0].endswith(".pddl") else files[0] + ".pddl")
    if named.is_file():
        return sc.domain_path, named
    known = sorted(p.stem for p in problems.glob("*.pddl")) if problems.is_dir() else []
    raise InputError(
        f"no problem '{files[0]}' in scenario '{sc.name}'; problems: "
        f"{', '.join(known) if known else 'none'} (or give a file path)",
        problems,
    )


def run(args: argparse.Namespace) -> int:
    """Plan and print; returns the exit code."""
    from pgswarm.planning import UnsolvableError, load_problem, make_plan

    domain, problem_path = resolve_files(args.scenario, list(args.files))
    problem = load_problem(domain, problem_path)
    try:
        plan = make_plan(problem, symmetry=not args.no_symmetry)
    except UnsolvableError as exc:
        if args.json:
            out = {
                "steps": None,
                "solvable": False,
                "problem": problem.name,
                "domain": problem.domain_name,
                "reason": exc.reason,
                "planner": "graphplan",
            }
            print(json.dumps(out))
        print(f"pgswarm plan: {exc}", file=sys.stderr)
        return EXIT_UNSOLVABLE
    if args.json:
        data = plan.to_json()
        data["solvable"] = True
        print(json.dumps(data))
        return 0
    if len(plan) == 0:
        print("; the goal already holds: empty plan")
    else:
        print(plan.format())
    print(
        f"; {problem.name} ({problem.domain_name}): {len(plan)} steps, "
        f"{len(plan.actions())} actions, planned in {plan.info['time_s'] * 1e3:.1f} ms",
        file=sys.stderr,
    )
    return 0
