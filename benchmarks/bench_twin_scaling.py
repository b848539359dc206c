"""The paper's physical scalability run in the twin: Brick Layering, 16 bricks, 1-4 LoCoBots.

Each (robots, seed) is one ``pgswarm run brick_layering --world twin`` (physical layout,
oracle perception, physics grasping) in its own process. Printed per robot count: runs
completed, median simulated time to completion [s], the speedup over one robot (median over
median), bricks per minute, and the wall time per run. The paper's real robots: two robots
1.87x faster than one, three 2.5x, four 2.75x; 0.53 (one robot) to 1.26 (four) bricks per
minute. Nothing is asserted; wall times carry this machine's load.

    MUJOCO_GL=egl .venv/bin/python benchmarks/bench_twin_scaling.py --robots 1 2 3 4 --seeds 0 1
"""

from __future__ import annotations

import argparse
import statistics
import time
from multiprocessing import Pool
from typing import Any

PAPER_SPEEDUP = {1: 1.0, 2: 1.87, 3: 2.5, 4: 2.75}


def one(job: tuple[int, int, int]) -> dict[str, Any]:
    """Run (robots, seed, max ticks); the outcome as a dict."""
    from pgswarm.runner import RunOptions, run

    robots, seed, max_ticks = job
    start = time.perf_counter()
    result = run(
        RunOptions("brick_layering", world="twin", agents=robots, seed=seed, max_ticks=max_ticks)
    )
    return {
        "robots": robots,
        "seed": seed,
        "completed": bool(result.completed and result.world_goal),
        "sim": result.ticks * result.dt,
        "bricks": result.deliveries_total,
        "wall": time.perf_counter() - start,
    }


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; returns 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--max-ticks", type=int, default=60_000, help="per run (50 ms ticks)")
    parser.add_argument("--jobs", type=int, default=2, help="processes (default 2)")
    args = parser.parse_args(argv)
    jobs = [(n, s, args.max_ticks) for n in args.robots for s in args.seeds]
    with Pool(args.jobs) as pool:
        results = pool.map(one, jobs)
    base = None
    print("robots  completed  sim s (median)  speedup  paper  bricks/min  wall s/run")
    for n in args.robots:
        rows = [r for r in results if r["robots"] == n]
        done = [r["sim"] for r in rows if r["completed"]]
        med = statistics.median(done) if done else float("nan")
        if n == 1 and done:
            base = med
        speed = base / med if base and done else float("nan")
        rate = statistics.median(r["bricks"] / (r["sim"] / 60) for r in rows)
        wall = statistics.median(r["wall"] for r in rows)
        paper = PAPER_SPEEDUP.get(n, float("nan"))
        print(
            f"{n:6d}  {len(done):4d}/{len(rows):<4d}  {med:14.0f}  {speed:7.2f}  {paper:5.2f}"
            f"  {rate:10.2f}  {wall:10.1f}"
        )
        for r in rows:
            if not r["completed"]:
                print(f"        seed {r['seed']}: not completed, {r['bricks']} bricks")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
