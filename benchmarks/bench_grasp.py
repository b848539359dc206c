"""Grasp success in the twin: randomised approach-pick-lift-hold-place trials, oracle or camera perception.

Run: ``.venv/bin/python benchmarks/bench_grasp.py [--trials 200] [--seed 0]
[--write-baseline]``. Prints the success criteria, the success rate with its 95% Wilson
interval, the failure table and the median time per trial (simulated and wall). The goal
(>= 95% success over 200 oracle trials) is printed next to the figure, never asserted.
``--write-baseline`` stores the summary (no per-trial records, no commit id) in
benchmarks/baselines/grasp.json, which tests/grasp/test_regression.py checks against.
Same as ``pgswarm bench grasp``, which also writes every trial with ``--json``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import sys
import time
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
os.environ.setdefault("MUJOCO_GL", "egl")

from pgswarm.sim.grasp_trials import format_summary, run_batch  # noqa: E402

BASELINE = ROOT / "benchmarks" / "baselines" / "grasp.json"
GOAL = 0.95


def _versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for package in ("mujoco", "mink", "numpy"):
        try:
            out[package] = metadata.version(package)
        except metadata.PackageNotFoundError:
            out[package] = "not installed"
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=200)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--perception", choices=("oracle", "camera", "truth"), default="oracle")
    parser.add_argument("--write-baseline", action="store_true")
    args = parser.parse_args(argv)
    wall = time.perf_counter()
    result = run_batch(args.trials, args.seed, args.perception, progress=True)
    wall = time.perf_counter() - wall
    print(format_summary(result))
    verdict = "meets" if result.rate >= GOAL else "BELOW"
    print(
        f"goal           >= {GOAL:.0%} success ({verdict} the goal); batch wall time {wall:.0f} s"
    )
    if args.write_baseline:
        summary = result.as_dict(outcomes=False)
        summary["failed_trials"] = [
            {"index": o.index, "failure": o.failure, "detail": o.detail}
            for o in result.outcomes
            if not o.success
        ]
        summary["metadata"] = {
            "command": f"benchmarks/bench_grasp.py --trials {args.trials} --seed {args.seed}",
            "date": time.strftime("%Y-%m-%d", time.gmtime()),
            "machine": f"{platform.machine()}, {os.cpu_count()} CPUs (shared)",
            "batch_wall_time_s": round(wall, 1),
            "versions": _versions(),
        }
        BASELINE.write_text(json.dumps(summary, indent=2) + "\n")
        print(f"wrote {BASELINE.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
