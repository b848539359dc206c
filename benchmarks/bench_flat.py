"""Flat-world speed and scaling: wall time and ticks to completion of full Brick Layering runs.

256 bricks (64 per area, the `large` layout) with 4, 8, 16, 32 and 64 agents, one process on one
core. Prints a table (mean over seeds) and the ratio ticks(4 agents) / ticks(64 agents) next to
the paper's 23,537 / 3,643 = 6.5. Goals (not asserted): the 64-agent run under 5 s and the
4-agent run under 20 s, so that 1000 runs per treatment are practical.

    .venv/bin/python benchmarks/bench_flat.py [--seeds 3] [--agents 4 64] [--profile 64]

--profile N prints the top of a cProfile of one N-agent run instead of the table.
"""

from __future__ import annotations

import argparse
import cProfile
import os
import pstats
import statistics
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")

from pgswarm.runner import RunOptions, run

PAPER_TICKS = {4: 23537, 64: 3643}


def one(agents: int, seed: int) -> tuple[float, int, bool, int]:
    """(wall [s], ticks, completed, replans) of one full run."""
    start = time.perf_counter()
    result = run(RunOptions("brick_layering", layout="large", agents=agents, seed=seed))
    return time.perf_counter() - start, result.ticks, result.completed, result.replans


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=1, help="runs per agent count")
    parser.add_argument("--agents", type=int, nargs="*", default=[4, 8, 16, 32, 64])
    parser.add_argument("--profile", type=int, default=None, metavar="N")
    args = parser.parse_args(argv)
    if args.profile is not None:
        prof = cProfile.Profile()
        prof.runcall(one, args.profile, 0)
        pstats.Stats(prof).sort_stats("tottime").print_stats(25)
        return 0
    print(f"{'agents':>6} {'ticks':>8} {'wall_s':>8} {'ticks/s':>8} {'done':>5} {'replans':>7}")
    mean_ticks: dict[int, float] = {}
    for n in args.agents:
        rows = [one(n, seed) for seed in range(args.seeds)]
        wall = statistics.mean(r[0] for r in rows)
        ticks = statistics.mean(r[1] for r in rows)
        done = sum(r[2] for r in rows)
        replans = statistics.mean(r[3] for r in rows)
        mean_ticks[n] = ticks
        print(
            f"{n:>6} {ticks:>8.0f} {wall:>8.2f} {ticks / wall:>8.0f} "
            f"{done:>2}/{len(rows):<2} {replans:>7.0f}",
            flush=True,
        )
    if 4 in mean_ticks and 64 in mean_ticks:
        ratio = mean_ticks[4] / mean_ticks[64]
        paper = PAPER_TICKS[4] / PAPER_TICKS[64]
        print(f"ticks(4)/ticks(64) = {ratio:.2f}   (paper: 23537/3643 = {paper:.2f})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
