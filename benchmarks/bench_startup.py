"""CLI start-up: ``pgswarm --help``, ``--version`` and ``plan`` against ``import numpy, yaml``.

Run: ``.venv/bin/python benchmarks/bench_startup.py [--repeats 15]`` (``make startup``). Each
command runs in a fresh process; the commands take turns (round-robin, one run of each per
round) so that load on a shared machine hits them alike, and the median wall time of each is
reported with its ratio to the baseline ``python -c "import numpy, yaml"``. The goal (each
command within 2x the baseline) is printed next to the figures, never asserted; the test that
the CLI imports nothing heavy is ``tests/test_cli.py``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
GOAL_RATIO = 2.0


def pgswarm_command() -> list[str]:
    """The installed ``pgswarm`` script beside this Python, else ``python -m pgswarm.cli``."""
    script = Path(sys.executable).with_name("pgswarm")
    if script.is_file() and os.access(script, os.X_OK):
        return [str(script)]
    return [sys.executable, "-m", "pgswarm.cli"]


def run_once(argv: list[str], env: dict[str, str]) -> float:
    """Wall time [s] of one run of argv; raises if it fails."""
    t0 = time.perf_counter()
    subprocess.run(argv, cwd=ROOT, env=env, check=True, capture_output=True)
    return time.perf_counter() - t0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=15, help="runs per command (median reported)")
    args = ap.parse_args()
    if args.repeats < 1:
        ap.error(f"--repeats must be >= 1, got {args.repeats}")

    env = dict(os.environ, OMP_NUM_THREADS=os.environ.get("OMP_NUM_THREADS", "1"))
    cli = pgswarm_command()
    cases: list[tuple[str, list[str]]] = [
        ('python -c "import numpy, yaml"', [sys.executable, "-c", "import numpy, yaml"]),
        ("pgswarm --help", [*cli, "--help"]),
        ("pgswarm --version", [*cli, "--version"]),
        ("pgswarm plan --scenario brick_layering", [*cli, "plan", "--scenario", "brick_layering"]),
    ]
    for _, argv in cases:  # warm the file cache and catch a failing command before timing
        run_once(argv, env)
    times: dict[str, list[float]] = {name: [] for name, _ in cases}
    for _ in range(args.repeats):
        for name, argv in cases:
            times[name].append(run_once(argv, env))

    print(
        f"start-up benchmark: median of {args.repeats} runs each, interleaved, fresh processes, "
        f"wall time; pgswarm = {' '.join(cli)}"
    )
    header = f"{'command':<40} {'median':>10} {'min':>10} {'ratio':>7}  goal (<= {GOAL_RATIO:g}x)"
    print(header)
    print("-" * len(header))
    base = statistics.median(times[cases[0][0]])
    all_ok = True
    for i, (name, _) in enumerate(cases):
        med = statistics.median(times[name])
        ratio = med / base
        if i == 0:
            verdict = "baseline"
        else:
            ok = ratio <= GOAL_RATIO
            all_ok &= ok
            verdict = "ok" if ok else "MISSED"
        print(f"{name:<40} {fmt(med):>10} {fmt(min(times[name])):>10} {ratio:>6.2f}x  {verdict}")
    print(f"\ngoal {'holds' if all_ok else 'MISSED'}: every command within {GOAL_RATIO:g}x")
    return 0


def fmt(seconds: float) -> str:
    return f"{seconds * 1e3:.1f} ms"


if __name__ == "__main__":
    sys.exit(main())
