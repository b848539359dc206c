"""One twin robot's collect(red, field, area1) with CAMERA perception, over seeds.

The paper's physical layout (``load_scenario("brick_layering").layout("physical")``: 16 bricks,
4 red scattered in the field), one robot, physics grasping. The robot's skills are rebuilt over
:func:`pgswarm.perception.camera_sources.camera_sources` (pose from wheel odometry + AprilTag fixes,
bricks from the shipped detector + depth, grasp poses from the camera estimator): the robot does
not know where it starts (the tags fix it) and never sees ground truth. Ground truth is used
here only to score: every 1 s of simulated time the pose estimate is compared with the true
pose.

Each seed runs until 4 bricks are delivered into area1 or ``--budget`` simulated seconds.
Printed per seed: bricks delivered (the skills' count, and the world sensor's count of red in
area1), simulated and wall time, wall seconds per simulated second, pose error (median, 90th
percentile, max; after the first tag fix), frames, tag fixes accepted, grasp sessions, and the
non-success events of the skills' log. Wall times are this machine's and carry its load;
nothing is asserted.

    MUJOCO_GL=egl .venv/bin/python benchmarks/bench_camera_collect.py [--seeds 0-4]
        [--budget 400] [--jobs 1]
"""

from __future__ import annotations

import argparse
import math
import os
import time
from collections import Counter
from multiprocessing import Pool
from typing import Any

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("OMP_NUM_THREADS", "1")


def one(job: tuple[int, float, int]) -> dict[str, Any]:
    """Run one (seed, budget [s], bricks wanted); the outcome as a dict."""
    import numpy as np
    import torch

    from pgswarm.behaviors.collect import Collect
    from pgswarm.core.status import Status
    from pgswarm.scenario import load_scenario
    from pgswarm.sim.twin_world import TwinWorld

    torch.set_num_threads(1)
    seed, budget, wanted = job
    layout = load_scenario("brick_layering").layout("physical")
    world = TwinWorld(layout, robots=1, seed=seed, perception="camera")
    skills = world.robot("r0")
    camera = skills.poses.camera  # type: ignore[attr-defined]
    collect = Collect(skills, "red", "field", "area1", np.random.default_rng(seed))
    delivered = 0
    errors: list[tuple[float, float]] = []
    every = round(1.0 / world.dt)
    wall = time.perf_counter()
    while world.time < budget and delivered < wanted:
        if collect.tick() is Status.SUCCESS:
            delivered += 1
        world.step()
        if world.tick % every == 0 and camera.fixes > 0:
            tx, ty, tyaw = world.pose_of("r0")
            ex, ey, eyaw = camera.pipeline.pose
            dyaw = abs((tyaw - eyaw + math.pi) % (2 * math.pi) - math.pi)
            errors.append((math.hypot(tx - ex, ty - ey), dyaw))
    wall = time.perf_counter() - wall
    world.robots["r0"].close()
    events = Counter(
        e.kind for e in skills.events if e.kind not in ("picked", "placed", "put_down")
    )
    err = np.array(errors).reshape(-1, 2)
    return {
        "seed": seed,
        "delivered": delivered,
        "wanted": wanted,
        "sensed": world.area_counts()[("area1", "red")],
        "sim": world.time,
        "wall": wall,
        "pos": err[:, 0].tolist(),
        "yaw": err[:, 1].tolist(),
        "frames": camera.frames,
        "fixes": camera.fixes,
        "sessions": camera.sessions,
        "events": dict(events),
    }


def _seeds(text: str) -> list[int]:
    if "-" in text:
        lo, hi = text.split("-", 1)
        return list(range(int(lo), int(hi) + 1))
    return [int(s) for s in text.split(",")]


def _stats(values: list[float], scale: float) -> str:
    import numpy as np

    if not values:
        return "-"
    v = np.asarray(values) * scale
    return f"{np.median(v):5.2f} {np.percentile(v, 90):5.2f} {v.max():5.2f}"


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; returns 0."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", default="0-4", help="seeds: A-B or a,b,c (default 0-4)")
    parser.add_argument("--budget", type=float, default=400.0, help="simulated s per run")
    parser.add_argument("--bricks", type=int, default=4, help="deliveries to wait for")
    parser.add_argument("--jobs", type=int, default=1, help="processes (default 1)")
    args = parser.parse_args(argv)
    jobs = [(seed, args.budget, args.bricks) for seed in _seeds(args.seeds)]
    if args.jobs > 1:
        with Pool(args.jobs) as pool:
            results = pool.map(one, jobs)
    else:
        results = [one(job) for job in jobs]
    print(
        f"collect(red, field, area1), 1 robot, camera perception, budget {args.budget:.0f} s; "
        "pose error median / p90 / max [cm] [deg]"
    )
    print(
        f"{'seed':>4} {'done':>5} {'sensor':>6} {'sim_s':>6} {'wall_s':>7} {'wall/sim':>8} "
        f"{'pos_cm':>17} {'yaw_deg':>17} {'frames':>6} {'fixes':>5} {'grasps':>6}  events"
    )
    pos: list[float] = []
    yaw: list[float] = []
    for r in results:
        pos += r["pos"]
        yaw += r["yaw"]
        print(
            f"{r['seed']:>4} {r['delivered']:>2}/{r['wanted']:<2} {r['sensed']:>6} "
            f"{r['sim']:6.1f} {r['wall']:7.1f} {r['wall'] / r['sim']:8.3f} "
            f"{_stats(r['pos'], 100):>17} {_stats(r['yaw'], 180 / math.pi):>17} "
            f"{r['frames']:>6} {r['fixes']:>5} {r['sessions']:>6}  {r['events'] or '-'}"
        )
    done = sum(r["delivered"] >= r["wanted"] for r in results)
    sim = sum(r["sim"] for r in results)
    wall = sum(r["wall"] for r in results)
    print(
        f"all: {done}/{len(results)} runs delivered {args.bricks}; bricks "
        f"{sum(r['delivered'] for r in results)}/{sum(r['wanted'] for r in results)}; "
        f"pose error {_stats(pos, 100)} cm, {_stats(yaw, 180 / math.pi)} deg; "
        f"{wall / sim:.3f} wall s per simulated s"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
