"""One twin LoCoBot runs collect(red, field, area1) in physics and prints the timeline.

The paper's physical layout (brick_layering, 'physical': 16 bricks, 4 red), one robot, oracle
perception, physics grasping (friction only, nothing attached). The behaviour is the same
Collect the flat world runs. Prints each phase change and each pick/place event with its
simulated time, then the totals: bricks delivered, sensor count of red in area1, simulated and
wall time.

    MUJOCO_GL=egl .venv/bin/python examples/collect_one_robot.py --bricks 4 --time 400

Exit status 0 when ``--bricks`` bricks were delivered within ``--time`` simulated seconds.
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np

from pgswarm.behaviors.collect import Collect
from pgswarm.core.status import Status
from pgswarm.scenario import load_scenario
from pgswarm.sim.twin_world import TwinWorld


def main(argv: list[str] | None = None) -> int:
    """Run the example; returns the exit status."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--bricks", type=int, default=4, help="deliveries to wait for")
    parser.add_argument("--time", type=float, default=400.0, help="simulated budget [s]")
    parser.add_argument("--seed", type=int, default=2, help="scene and behaviour seed")
    parser.add_argument("--red", type=int, default=4, help="red bricks in the field")
    args = parser.parse_args(argv)

    layout = load_scenario("brick_layering").layout("physical")
    counts = dict(layout.bricks)
    counts["red"] = args.red
    world = TwinWorld(layout, robots=1, bricks=counts, seed=args.seed, perception="oracle")
    skills = world.robot("r0")
    collect = Collect(skills, "red", "field", "area1", np.random.default_rng(args.seed))
    print(
        f"collect(red, field, area1): 1 robot, {sum(counts.values())} bricks, seed {args.seed}, "
        f"perception {world.perception}, grasp {world.grasp_level}, "
        f"control period {world.dt * 1e3:.0f} ms"
    )
    wall0 = time.perf_counter()
    delivered = 0
    phase = None
    logged = 0
    while world.time < args.time and delivered < args.bricks:
        if collect.tick() is Status.SUCCESS:
            delivered += 1
        world.step()
        for e in skills.events[logged:]:
            where = f"{e.area}[{e.slot}]" if e.slot is not None else (e.area or "")
            print(f"{e.time:8.2f} s  {e.kind:<12} {e.colour or ''} {where} {e.detail}")
        logged = len(skills.events)
        if collect.phase is not phase:
            phase = collect.phase
            x, y, _ = world.pose_of("r0")
            print(f"{world.time:8.2f} s  phase {phase.value:<6} at ({x:+.2f}, {y:+.2f}) m")
    wall = time.perf_counter() - wall0
    sensed = world.area_counts()[("area1", "red")]
    print(
        f"delivered {delivered}/{args.bricks}; sensor: {sensed} red in area1; "
        f"{world.time:.1f} s simulated, {wall:.1f} s wall ({world.time / wall:.1f}x real time)"
    )
    return 0 if delivered >= args.bricks else 1


if __name__ == "__main__":
    sys.exit(main())
