"""One twin robot's collect() in physics, over seeds: how often it finishes, and how fast.

Two tasks on the paper's physical layout (16 bricks, oracle perception by default, physics
grasping):

- ``fill``: collect(red, field, area1): the 4 red bricks lie scattered in the field among
  the 12 others (seeded placement); done when all 4 are delivered into area1.
- ``empty``: collect(red, area1, field): the 4 red bricks lie in area1's slots as a place
  leaves them (long side toward the wall); done when all 4 are back in the field.

Each seed runs until done or ``--budget`` simulated seconds. Printed per task: runs finished,
bricks moved in all, median / max simulated time of the finished runs, every non-success
event of the skills' log counted by kind (pick_failed, release_failed, ...), and how many of
the 12 other bricks the robot pushed more than 5 cm (the base shoves bricks it drives into)
and how many it shoved more than 15 cm out of the field (toward the rows). Wall times are
this machine's and carry its load; nothing is asserted.

    MUJOCO_GL=egl .venv/bin/python benchmarks/bench_collect.py --seeds 0-9 [--task fill empty]
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections import Counter
from multiprocessing import Pool
from typing import Any

TASKS = ("fill", "empty")


def one(job: tuple[str, int, float, str]) -> dict[str, Any]:
    """Run one (task, seed, budget [s], perception); the outcome as a dict."""
    import numpy as np

    from pgswarm.behaviors.collect import Collect
    from pgswarm.core.status import Status
    from pgswarm.scenario import load_scenario
    from pgswarm.sim.twin_world import TwinWorld

    task, seed, budget, perception = job
    layout = load_scenario("brick_layering").layout("physical")
    world = TwinWorld(layout, robots=1, seed=seed, perception=perception)
    red = world.brick_handles("red")
    if task == "empty":
        for handle, (x, y) in zip(red, layout.areas["area1"].slots(), strict=True):
            world.set_brick(handle, float(x), float(y), 0.0)
        source, destination = "area1", "field"
    else:
        source, destination = "field", "area1"
    others = [h for h in world.brick_handles() if h not in red]
    start = {h: world.scene.brick_pose(world._brick_names[h])[:2].copy() for h in others}
    skills = world.robot("r0")
    collect = Collect(skills, "red", source, destination, np.random.default_rng(seed))
    moved = 0
    wall = time.perf_counter()
    while world.time < budget and moved < len(red):
        if collect.tick() is Status.SUCCESS:
            moved += 1
        world.step()
    end = {h: world.scene.brick_pose(world._brick_names[h])[:2] for h in others}
    pushed = sum(float(np.hypot(*(end[h] - start[h]))) > 0.05 for h in others)
    grown = (layout.field.low - 0.15, layout.field.high + 0.15)
    strayed = sum(not bool(np.all((grown[0] <= end[h]) & (end[h] <= grown[1]))) for h in others)
    events = Counter(
        e.kind for e in skills.events if e.kind not in ("picked", "placed", "put_down")
    )
    return {
        "task": task,
        "seed": seed,
        "moved": moved,
        "of": len(red),
        "sim": world.time,
        "wall": time.perf_counter() - wall,
        "events": dict(events),
        "pushed": pushed,
        "strayed": strayed,
        "warnings": world.scene.warnings(),
    }


def _seeds(text: str) -> list[int]:
    if "-" in text:
        lo, hi = text.split("-", 1)
        return list(range(int(lo), int(hi) + 1))
    return [int(s) for s in text.split(",")]


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; returns 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0-9", help="seeds: A-B or a,b,c (default 0-9)")
    parser.add_argument("--task", nargs="+", choices=TASKS, default=list(TASKS))
    parser.add_argument("--budget", type=float, default=300.0, help="simulated s per run")
    parser.add_argument("--jobs", type=int, default=2, help="processes (default 2)")
    parser.add_argument(
        "--perception",
        choices=("oracle", "truth"),
        default="oracle",
        help="oracle (default: ground truth + the fitted noise model) or truth (noise-free)",
    )

    args = parser.parse_args(argv)
    jobs = [
        (task, seed, args.budget, args.perception)
        for task in args.task
        for seed in _seeds(args.seeds)
    ]
    with Pool(args.jobs) as pool:
        results = pool.map(one, jobs)
    print(f"perception {args.perception}")
    for task in args.task:
        rows = [r for r in results if r["task"] == task]
        done = [r for r in rows if r["moved"] == r["of"]]
        times = [r["sim"] for r in done]
        events: Counter[str] = Counter()
        for r in rows:
            events.update(r["events"])
        warned = [r["seed"] for r in rows if r["warnings"]]
        print(
            f"{task}: {len(done)}/{len(rows)} runs finished within {args.budget:.0f} s; "
            f"bricks {sum(r['moved'] for r in rows)}/{sum(r['of'] for r in rows)}; "
            + (
                f"simulated s median {statistics.median(times):.0f}, max {max(times):.0f}; "
                if times
                else ""
            )
            + f"wall s median {statistics.median(r['wall'] for r in rows):.1f}"
        )
        pushed = [r["pushed"] for r in rows]
        strayed = [r["strayed"] for r in rows]
        print(
            f"  other bricks pushed > 5 cm: {sum(pushed)} in all, {max(pushed)} at most in a "
            f"run; shoved > 15 cm out of the field: {sum(strayed)}, {max(strayed)} at most"
        )
        print(f"  events: {dict(sorted(events.items())) or 'none'}")
        unfinished = [(r["seed"], r["moved"]) for r in rows if r["moved"] < r["of"]]
        if unfinished:
            print(f"  unfinished (seed, bricks): {unfinished}")
        if warned:
            print(f"  MuJoCo warnings in seeds {warned}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
