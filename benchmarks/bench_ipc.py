"""The planner on the planning community's benchmarks: one small IPC problem per domain.

Run: ``.venv/bin/python benchmarks/bench_ipc.py [--timeout 60] [--json OUT] [--compare BEFORE]``.

The problems are the first instance of each domain in ``../shared/testdata/ipc_strips/`` (the
IPC numbering grows with size; see :data:`PROBLEMS`). Each one is parsed and planned in its own
subprocess with a wall-clock limit (default 60 s), one at a time, so a hang cannot stall the run.
For each problem the table reports: parsed (or the first words of the error), solved within the
limit, the time to parse + ground + plan [s], steps, actions, total cost (action-cost domains),
and whether the plan is valid under the independent checker of the tests
(``tests/planning/plan_check.py``, which shares no code with the planner).

To measure another checkout (e.g. the code before a change), put it first on the path:
``PYTHONPATH=/tmp/ipc_before .venv/bin/python benchmarks/bench_ipc.py --json before.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
IPC = ROOT.parent / "shared" / "testdata" / "ipc_strips"

PROBLEMS: tuple[tuple[str, str, str], ...] = (
    ("airport", "p01-domain.pddl", "p01-airport1-p1.pddl"),
    ("barman-opt11-strips", "domain.pddl", "pfile01-001.pddl"),
    ("blocks", "domain.pddl", "probBLOCKS-4-0.pddl"),
    ("depot", "domain.pddl", "p01.pddl"),
    ("driverlog", "domain.pddl", "p01.pddl"),
    ("elevators-opt08-strips", "domain.pddl", "p01.pddl"),
    ("floortile-opt11-strips", "domain.pddl", "opt-p01-001.pddl"),
    ("freecell", "domain.pddl", "p01.pddl"),
    ("grid", "domain.pddl", "prob01.pddl"),
    ("gripper", "domain.pddl", "prob01.pddl"),
    ("logistics00", "domain.pddl", "probLOGISTICS-4-0.pddl"),
    ("logistics98", "domain.pddl", "prob31.pddl"),
    ("miconic", "domain.pddl", "s1-0.pddl"),
    ("movie", "domain.pddl", "prob01.pddl"),
    ("mprime", "domain.pddl", "prob01.pddl"),
    ("mystery", "domain.pddl", "prob01.pddl"),
    ("nomystery-opt11-strips", "domain.pddl", "p01.pddl"),
    ("openstacks-opt08-strips", "p01-domain.pddl", "p01.pddl"),
    ("openstacks-strips", "domain_p01.pddl", "p01.pddl"),
    ("parcprinter-08-strips", "p01-domain.pddl", "p01.pddl"),
    ("parking-opt11-strips", "domain.pddl", "pfile03-011.pddl"),
    ("pathways", "domain_p01.pddl", "p01.pddl"),
    ("pegsol-08-strips", "domain.pddl", "p01.pddl"),
    ("pipesworld-notankage", "domain.pddl", "p01-net1-b6-g2.pddl"),
    ("pipesworld-tankage", "domain.pddl", "p01-net1-b6-g2-t50.pddl"),
    ("psr-small", "p01-domain.pddl", "p01-s2-n1-l2-f50.pddl"),
    ("rovers", "domain.pddl", "p01.pddl"),
    ("satellite", "domain.pddl", "p01-pfile1.pddl"),
    ("scanalyzer-08-strips", "domain.pddl", "p22.pddl"),
    ("sokoban-opt08-strips", "domain.pddl", "p02.pddl"),
    ("storage", "domain.pddl", "p01.pddl"),
    ("tidybot-opt11-strips", "domain.pddl", "p01.pddl"),
    ("tpp", "domain.pddl", "p01.pddl"),
    ("transport-opt08-strips", "domain.pddl", "p01.pddl"),
    ("trucks-strips", "domain_p01.pddl", "p01.pddl"),
    ("visitall-opt11-strips", "domain.pddl", "problem02-full.pddl"),
    ("woodworking-opt08-strips", "domain.pddl", "p11.pddl"),
    ("zenotravel", "domain.pddl", "p01.pddl"),
)
"""(domain folder, domain file, problem file): the first problem of each of the 38 domains."""


def _one(domain: str, problem: str) -> dict[str, Any]:
    """Parse and plan one problem in this process; a JSON-ready result."""
    # pgswarm from PYTHONPATH when given (a 'before' checkout), else this checkout.
    sys.path.append(str(ROOT))
    import pgswarm
    from pgswarm.planning import PddlError, UnsolvableError, load_problem, make_plan

    out: dict[str, Any] = {"pgswarm": str(Path(pgswarm.__file__).parent)}
    t0 = time.perf_counter()
    try:
        prob = load_problem(domain, problem)
    except PddlError as exc:
        out.update(parsed=False, error=str(exc).replace(str(IPC) + "/", ""))
        return out
    out["parsed"] = True
    print(json.dumps(out), flush=True)  # seen by the parent even if planning times out
    try:
        plan = make_plan(prob)
    except UnsolvableError as exc:
        out.update(solved=False, error=f"unsolvable: {exc.reason}", time_s=time.perf_counter() - t0)
        return out
    out.update(
        solved=True,
        time_s=time.perf_counter() - t0,
        steps=[[str(a) for a in s.actions] for s in plan.steps],
        length=len(plan),
        actions=len(plan.actions()),
        cost=plan.info.get("cost"),
        planner={k: v for k, v in plan.info.items() if k in ("nodes", "nogoods", "levels")},
    )
    return out


def _check(domain: Path, problem: Path, steps: list[list[str]]) -> tuple[bool, str, float]:
    sys.path.insert(0, str(ROOT / "tests" / "planning"))
    import plan_check

    try:
        cost = plan_check.check_plan(plan_check.load(domain, problem), steps)
    except AssertionError as exc:
        return False, str(exc), 0.0
    return True, "", cost


def every_problem() -> list[tuple[str, str, str]]:
    """Every (folder, domain file, problem file) of the collection (``--all``)."""
    out = []
    for folder in sorted(d.name for d in IPC.iterdir() if d.is_dir()):
        files = sorted(f.name for f in (IPC / folder).glob("*.pddl"))
        for pfile in (f for f in files if "domain" not in f):
            stem = pfile[: -len(".pddl")]
            own = [
                f"{stem}-domain.pddl",
                f"domain_{stem}.pddl",
                f"{stem.split('-')[0]}-domain.pddl",
            ]
            dfile = next((f for f in own if f in files), "domain.pddl")
            out.append((folder, dfile, pfile))
    return out


def run_all(timeout: float, problems: list[tuple[str, str, str]]) -> list[dict[str, Any]]:
    """Every problem given, one subprocess each; prints progress to stderr."""
    rows = []
    env = dict(os.environ)
    for folder, dfile, pfile in problems:
        d, p = IPC / folder / dfile, IPC / folder / pfile
        row: dict[str, Any] = {"domain": folder, "problem": pfile}
        t0 = time.perf_counter()
        try:
            proc = subprocess.run(
                [sys.executable, __file__, "--one", str(d), str(p)],
                capture_output=True,
                text=True,
                timeout=timeout,
                env=env,
            )
        except subprocess.TimeoutExpired as exc:
            partial = exc.stdout or ""
            if isinstance(partial, bytes):
                partial = partial.decode()
            row.update(parsed="parsed" in partial, solved=False, timed_out=True, time_s=timeout)
        else:
            lines = proc.stdout.strip().splitlines()
            if proc.returncode != 0 or not lines:
                row.update(parsed=None, solved=False, error=proc.stderr.strip()[-300:])
            else:
                row.update(json.loads(lines[-1]))
        row["wall_s"] = time.perf_counter() - t0
        if row.get("solved"):
            ok, why, cost = _check(d, p, row["steps"])
            row.update(valid=ok, invalid_reason=why, checked_cost=cost)
        row.pop("steps", None)
        rows.append(row)
        print(_line(row), file=sys.stderr, flush=True)
    return rows


def _status(row: dict[str, Any]) -> str:
    if row.get("timed_out"):
        return "timeout"
    if not row.get("parsed"):
        return "parse error"
    if not row.get("solved"):
        return "unsolved"
    return "valid" if row.get("valid") else "INVALID"


def _line(row: dict[str, Any]) -> str:
    t = f"{row['time_s']:.2f}" if "time_s" in row else "-"
    cost = row.get("checked_cost") if row.get("cost") is not None else None
    extra = ""
    if row.get("solved"):
        extra = f"{row['length']} steps, {row['actions']} actions"
        if cost is not None:
            extra += f", cost {cost:g}"
    elif row.get("error"):
        extra = row["error"][:90]
    return f"{row['domain']:<26} {_status(row):<12} {t:>7}  {extra}"


def table(rows: list[dict[str, Any]], before: list[dict[str, Any]] | None = None) -> str:
    """A markdown table; with ``before``, the before columns side by side."""
    old = {(r["domain"], r["problem"]): r for r in before or []}
    head = "| domain | problem | before | time before [s] | after | time after [s] | plan |"
    if before is None:
        head = "| domain | problem | result | time [s] | plan |"
    lines = [head, "|" + "|".join("---" for _ in range(head.count("|") - 1)) + "|"]
    for r in rows:
        t = f"{r['time_s']:.2f}" if r.get("solved") else ("> 60" if r.get("timed_out") else "-")
        plan = ""
        if r.get("solved"):
            plan = f"{r['length']} steps / {r['actions']} actions"
            if r.get("cost") is not None:
                plan += f" / cost {r['checked_cost']:g}"
        elif not r.get("parsed") and r.get("error"):
            plan = r["error"].split(": ", 1)[-1][:70]
        cells = [r["domain"], r["problem"]]
        if before is not None:
            b = old.get((r["domain"], r["problem"]), {})
            tb = (
                f"{b['time_s']:.2f}" if b.get("solved") else ("> 60" if b.get("timed_out") else "-")
            )
            cells += [_status(b) if b else "-", tb]
        cells += [_status(r), t, plan]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--timeout", type=float, default=60.0, help="limit per problem [s]")
    ap.add_argument("--json", default=None, help="write the rows as JSON to this path")
    ap.add_argument("--compare", default=None, help="a JSON of an earlier run (the 'before')")
    ap.add_argument("--all", action="store_true", help="every problem of the collection")
    ap.add_argument("--one", nargs=2, metavar=("DOMAIN", "PROBLEM"), help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.one:
        print(json.dumps(_one(*args.one)))
        return
    rows = run_all(args.timeout, every_problem() if args.all else list(PROBLEMS))
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1))
    before = json.loads(Path(args.compare).read_text()) if args.compare else None
    print(table(rows, before))
    n = len(rows)
    parsed = sum(bool(r.get("parsed")) for r in rows)
    solved = sum(bool(r.get("solved")) for r in rows)
    valid = sum(bool(r.get("valid")) for r in rows)
    timed = sum(bool(r.get("timed_out")) for r in rows)
    print(
        f"\n{n} problems: {parsed} parsed, {solved} solved within {args.timeout:g} s, "
        f"{valid} valid, {timed} timed out"
    )


if __name__ == "__main__":
    main()
