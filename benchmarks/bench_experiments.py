"""The paper's three flat-world experiments at their sizes: runs per hour and the speedup from
1 to 2 worker processes, and the hours the full sweep (1000 runs per treatment, about 9,000
runs) would take on 2 workers, extrapolated from a small sweep of each.

For each experiment, the same K runs per treatment (seeds from base seed 0, as `pgswarm
experiment` derives them) are run twice with the local engine, with 1 and with 2 worker
processes, into temporary folders; the rows of the two must agree (wall times aside). Prints
one line per experiment with both timings side by side, then the extrapolated total.

    .venv/bin/python benchmarks/bench_experiments.py [--runs 20] [--only scalability ...]

On a machine shared with other work the wall times are noisy: the load average at the start
and at the end is printed with them, and the CPU time per run (of this process and of the
pool's workers, which the load changes far less) gives a second extrapolation: the full sweep
on two workers that each get a core. The goal (issue 15): the whole 9,000-run sweep in one hour or
less on 2 workers of a 2-core machine.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

from pgswarm.experiments.specs import NAMES, spec
from pgswarm.experiments.store import RunStore
from pgswarm.experiments.sweep import jobs_for, run_seeds, sweep

FULL_RUNS = 1000
"""Runs per treatment of the paper's sweep."""
GOAL_HOURS = 1.0


def _cpu() -> float:
    """CPU time [s] of this process and its finished children (the pool's workers)."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


def timed_sweep(
    name: str, runs: int, workers: int, folder: Path
) -> tuple[float, float, list[tuple]]:
    """(wall [s], CPU [s], the rows without wall times) of ``runs`` runs per treatment of
    ``name``."""
    sp = spec(name, "flat")
    store = RunStore(folder)
    store.open({**sp.config(), "base_seed": 0}, force=True)
    jobs = jobs_for(sp, run_seeds(0, runs))
    start, cpu = time.perf_counter(), _cpu()
    sweep(jobs, store, workers=workers)
    wall, cpu = time.perf_counter() - start, _cpu() - cpu
    rows = sorted(
        tuple(sorted((k, v) for k, v in r.items() if k != "wall_s")) for r in store.rows()
    )
    return wall, cpu, rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20, help="runs per treatment (default 20)")
    parser.add_argument("--only", nargs="*", choices=NAMES, default=list(NAMES))
    args = parser.parse_args(argv)
    print(f"load average at start: {os.getloadavg()[0]:.2f} (cores: {os.cpu_count()})")
    print(
        f"{'experiment':<13} {'runs':>5} {'wall 1 [s]':>10} {'wall 2 [s]':>10} "
        f"{'runs/h 1':>9} {'runs/h 2':>9} {'speedup':>7} {'cpu/run':>7} {'full runs':>9} "
        f"{'full h (2)':>10} {'cpu h / 2':>9}  rows"
    )
    total_hours = total_cpu_hours = 0.0
    with tempfile.TemporaryDirectory(prefix="bench_experiments_") as tmp:
        for name in args.only:
            treatments = len(spec(name, "flat").treatments)
            n = args.runs * treatments
            w1, c1, rows1 = timed_sweep(name, args.runs, 1, Path(tmp) / f"{name}_1")
            w2, c2, rows2 = timed_sweep(name, args.runs, 2, Path(tmp) / f"{name}_2")
            full = FULL_RUNS * treatments
            hours = full / (n / w2 * 3600)
            cpu_run = (c1 + c2) / (2 * n)
            cpu_hours = full * cpu_run / 2 / 3600  # two workers that get a core each
            total_hours += hours
            total_cpu_hours += cpu_hours
            same = "same" if rows1 == rows2 else "DIFFER"
            print(
                f"{name:<13} {n:>5} {w1:>10.1f} {w2:>10.1f} {n / w1 * 3600:>9.0f} "
                f"{n / w2 * 3600:>9.0f} {w1 / w2:>7.2f} {cpu_run:>7.2f} {full:>9} "
                f"{hours:>10.2f} {cpu_hours:>9.2f}  {same}",
                flush=True,
            )
    print(f"load average at end: {os.getloadavg()[0]:.2f}")
    verdict = "meets" if total_hours <= GOAL_HOURS else "misses"
    print(
        f"extrapolated full sweep ({FULL_RUNS} runs per treatment) on 2 workers: "
        f"{total_hours:.2f} h from the wall times ({verdict} the {GOAL_HOURS:g} h goal); "
        f"{total_cpu_hours:.2f} h from the CPU time per run with a free core per worker"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
