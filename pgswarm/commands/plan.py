"""``pgswarm plan DOMAIN PROBLEM | SCENARIO [PROBLEM] [--json [PATH]]``: plan with GraphPlan.

Text output: one line per step, parallel actions side by side; a summary goes to stderr
(not with ``--quiet``).
``--json``: ``{"steps": [["(fill-area1 red-brick)"], ...], "length": 4, "planner": ...}`` on
stdout, or with ``--json PATH`` written atomically to PATH with its ``meta``.
``SCENARIO [PROBLEM]`` (or ``--scenario NAME``): the scenario's domain and problem, or one of
its other problem files (a path, or a name in the scenario's ``problems/`` folder such as
``after_step2``). A scenario is a shipped scenario's name (``pgswarm/assets/scenarios/``), a
scenario folder or its scenario.yaml.

``--strict``: the pedantic PDDL reading (a type declared twice, a repeated parameter name in a
predicate, ``(aircraft?a)``, an undeclared ``(total-cost)`` are errors). ``--features``: the
table of supported PDDL features, then exit.

Exit codes: 0 with a plan, 3 (:data:`~pgswarm.exit_codes.EXIT_UNSOLVABLE`) for an unsolvable
problem, 1 for bad input, 2 for a command-line usage error.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Mapping
from pathlib import Path

from pgswarm.commands._common import HelpFormatter, add_force, add_quiet, exit_epilog
from pgswarm.errors import InputError
from pgswarm.exit_codes import EXIT_UNSOLVABLE

__all__ = ["EXIT_UNSOLVABLE", "features_table", "register", "resolve_files", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``plan`` subcommand."""
    p = subparsers.add_parser(
        "plan",
        help="plan a PDDL domain + problem with GraphPlan (step-optimal parallel plan)",
        description=(
            "Parse a PDDL domain and problem (STRIPS, typing, negative preconditions, "
            "equality, constants, action costs; see --features), ground them and run "
            "GraphPlan. Prints one line per step with the "
            "step's parallel actions side by side, or JSON with --json. Exit code 0 with a "
            f"plan, {EXIT_UNSOLVABLE} when the problem is unsolvable, 1 on bad input."
        ),
        epilog=exit_epilog(),
        formatter_class=HelpFormatter,
    )
    p.add_argument(
        "files",
        nargs="*",
        metavar="FILE",
        help="DOMAIN PROBLEM (two PDDL files), or SCENARIO [PROBLEM]: a scenario (a shipped "
        "scenario's name such as brick_layering, a folder, or its scenario.yaml) and optionally "
        "one of its problems (path or problems/ name)",
    )
    p.add_argument("--scenario", default=None, help="the scenario, as an option (same as SCENARIO)")
    p.add_argument(
        "--json",
        nargs="?",
        const="-",
        default=None,
        metavar="PATH",
        help="the plan as JSON: to stdout, or written to PATH",
    )
    add_force(p)
    add_quiet(p)
    p.add_argument(
        "--strict",
        action="store_true",
        help="pedantic PDDL reading: refuse what other planners accept (a type declared twice, "
        "a repeated parameter name in a predicate, '(aircraft?a)', an undeclared total-cost)",
    )
    p.add_argument(
        "--features",
        action="store_true",
        help="print the supported PDDL features (requirements) and exit",
    )
    p.add_argument(
        "--no-symmetry",
        action="store_true",
        help="do not use object symmetry in the search (same plan, slower on symmetric tasks)",
    )
    p.set_defaults(func=run)


def resolve_files(scenario: str | None, files: list[str]) -> tuple[Path, Path]:
    """The (domain, problem) paths for the command's arguments. Raises InputError.

    Without ``scenario``, a first argument that is not a PDDL file names the scenario.
    """
    if scenario is None and files:
        first = Path(files[0])
        if not first.is_file() or first.suffix in (".yaml", ".yml"):
            scenario, files = files[0], files[1:]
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
    import time

    from pgswarm.planning import UnsolvableError, load_problem, make_plan
    from pgswarm.results import check_input_size, check_output, metadata, utc_now, write_json

    if getattr(args, "features", False):
        print(features_table())
        return 0
    started_utc, start = utc_now(), time.perf_counter()
    files = list(args.files)
    if args.json is not None and args.json.endswith(".pddl"):
        # `plan --json DOMAIN PROBLEM`: --json took a PDDL file; it meant stdout.
        files.insert(0, args.json)
        args.json = "-"
    out = None
    if args.json not in (None, "-"):
        out = check_output(args.json, "--json", None, bool(getattr(args, "force", False)))
    domain, problem_path = resolve_files(args.scenario, files)
    for path in (domain, problem_path):
        if path.is_file():
            check_input_size(path)
    problem = load_problem(domain, problem_path, strict=bool(getattr(args, "strict", False)))

    def emit(data: Mapping[str, object]) -> None:
        if out is None:
            print(json.dumps(data))
            return
        meta = metadata(started_utc, time.perf_counter() - start)
        meta["domain"], meta["problem"] = _identity(domain), _identity(problem_path)
        write_json(out, {**data, "meta": meta})
        print(f"wrote {out}", file=sys.stderr)

    try:
        plan = make_plan(problem, symmetry=not args.no_symmetry)
    except UnsolvableError as exc:
        if args.json:
            result = {
                "steps": None,
                "solvable": False,
                "problem": problem.name,
                "domain": problem.domain_name,
                "reason": exc.reason,
                "planner": "graphplan",
            }
            emit(result)
        print(f"pgswarm plan: {exc}", file=sys.stderr)
        return EXIT_UNSOLVABLE
    if args.json:
        data = plan.to_json()
        data["solvable"] = True
        emit(data)
        return 0
    if len(plan) == 0:
        print("; the goal already holds: empty plan")
    else:
        print(plan.format())
    if getattr(args, "quiet", False):
        return 0
    cost = f", total cost {plan.info['cost']:g}" if "cost" in plan.info else ""
    print(
        f"; {problem.name} ({problem.domain_name}): {len(plan)} steps, "
        f"{len(plan.actions())} actions{cost}, planned in {plan.info['time_s'] * 1e3:.1f} ms",
        file=sys.stderr,
    )
    return 0


def features_table() -> str:
    """The supported PDDL features as an aligned text table (``--features``)."""
    from pgswarm.planning.pddl import FEATURES

    rows = [("feature", "supported", "notes"), *FEATURES]
    w0 = max(len(r[0]) for r in rows)
    w1 = max(len(r[1]) for r in rows)
    lines = [f"{a:<{w0}}  {b:<{w1}}  {c}" for a, b, c in rows]
    lines.insert(1, f"{'-' * w0}  {'-' * w1}  {'-' * 5}")
    lines.append(
        "Plans are step-optimal (fewest parallel steps; actions in a step never interfere, "
        "a deleted-and-re-added atom counts as deleted). With action costs the total cost is "
        "reported and cheaper achievers are preferred among step-optimal plans, without a "
        "cost-optimality guarantee."
    )
    return "\n".join(lines)


def _identity(path: Path) -> object:
    from pgswarm.results import file_identity

    return file_identity(path)
