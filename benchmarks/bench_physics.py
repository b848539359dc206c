"""Real-time factor of the composed Brick Layering twin: 1, 4, 16 and 64 robots driving randomly.

Each case builds the scene with pgswarm.sim.scene.build_scene (the `physical` layout up to 4
robots, `large` beyond), then steps it for a few simulated seconds with random wheel speeds (and,
in the "arms" rows, random arm, gripper and pan/tilt targets) drawn every 50 ms through the Python
layer (babble + Scene.step). The "bare" column replays the very same control sequence on the same
model with mujoco.rollout (MuJoCo's C loop over mj_step, no Python per step): the physical limit
of MuJoCo itself on this model. ratio = scene RTF / bare RTF. RTF = simulated s / CPU s of this
process (single-threaded; CPU time keeps the figure fair on a shared machine; wall RTF also shown),
best of --repeats runs.

Goals (issue #4): 4 full robots with 16 bricks >= 10x real time; 64 robots with 256 bricks >= 1x.

Run: .venv/bin/python benchmarks/bench_physics.py [--seconds S] [--no-sleep] [--quick]
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass

import mujoco
import numpy as np
from mujoco import rollout

from pgswarm.scenario import load_scenario
from pgswarm.sim.babble import babble
from pgswarm.sim.scene import SceneOptions, build_scene

CONTROL_PERIOD = 0.05  # [s]


@dataclass(frozen=True)
class Case:
    """One row: robots, layout, bricks per colour, simulated seconds, goal RTF (None: no goal)."""

    robots: int
    layout: str
    per_color: int
    seconds: float
    goal: float | None = None


CASES = [
    Case(1, "physical", 16, 2.0),
    Case(4, "physical", 4, 2.0, goal=10.0),
    Case(4, "physical", 16, 2.0),
    Case(16, "large", 64, 1.0),
    Case(64, "large", 64, 1.0, goal=1.0),
]


def run_case(
    case: Case, arms: bool, sleep: bool, repeats: int = 3, seed: int = 0
) -> dict[str, float]:
    """Time one case through the Python layer and bare, ``repeats`` times each (alternating, best
    kept, against other load on a shared machine); returns the figures of its row."""
    layout = load_scenario("brick_layering").layout(case.layout)
    bricks = {c: case.per_color for c in ("red", "yellow", "green", "white")}
    scene = build_scene(layout, robots=case.robots, bricks=bricks, seed=seed,
                        options=SceneOptions(sleep=sleep))  # fmt: skip
    model = scene.model
    steps_per_control = round(CONTROL_PERIOD / scene.dt)
    periods = round(case.seconds / CONTROL_PERIOD)
    spec = mujoco.mjtState.mjSTATE_FULLPHYSICS
    initial = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, scene.data, initial, spec)

    controls = np.empty((periods, model.nu))
    data = mujoco.MjData(model)
    cpu = wall = bare = np.inf
    warnings = 0
    for _ in range(repeats):
        scene.reset()
        rng = np.random.default_rng(seed)
        cpu0, wall0 = time.process_time(), time.perf_counter()
        for k in range(periods):
            babble(scene, rng, wheel_speed=10.0, arms=arms)
            controls[k] = scene.data.ctrl
            scene.step(steps_per_control)
        cpu = min(cpu, time.process_time() - cpu0)
        wall = min(wall, time.perf_counter() - wall0)
        warnings = max(warnings, sum(scene.warnings().values()))
        # Bare: the same controls, held for each period, stepped by MuJoCo's C loop.
        sequence = np.repeat(controls, steps_per_control, axis=0)[None]
        bare0 = time.process_time()
        rollout.rollout(model, data, initial[None], sequence)
        bare = min(bare, time.process_time() - bare0)
    simulated = periods * steps_per_control * scene.dt
    return {
        "bricks": float(len(scene.bricks)),
        "steps_per_s": periods * steps_per_control / cpu,
        "rtf": simulated / cpu,
        "rtf_wall": simulated / wall,
        "bare_rtf": simulated / bare,
        "warnings": float(warnings),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seconds", type=float, default=None, help="override simulated s/case")
    parser.add_argument("--no-sleep", action="store_true", help="disable island sleeping")
    parser.add_argument("--quick", action="store_true", help="only the two goal cases")
    parser.add_argument("--repeats", type=int, default=3, help="timed repeats per row (best kept)")
    args = parser.parse_args()
    cases = [c for c in CASES if c.goal is not None] if args.quick else CASES
    sleep = not args.no_sleep
    print(f"brick_layering twin, dt 2 ms, implicitfast, island sleeping {'on' if sleep else 'off'}")
    header = (
        f"{'robots':>6} {'layout':>8} {'bricks':>6} {'arms':>5} {'steps/s':>8} {'RTF':>7} "
        f"{'RTF wall':>8} {'bare RTF':>8} {'ratio':>6} {'goal':>10} {'warn':>4}"
    )
    print(header)
    print("-" * len(header))
    for case in cases:
        for arms in (False, True):
            seconds = case.seconds if args.seconds is None else args.seconds
            row = run_case(
                Case(case.robots, case.layout, case.per_color, seconds), arms, sleep, args.repeats
            )
            goal = ""
            if case.goal is not None and arms:
                goal = f">={case.goal:g}x {'ok' if row['rtf'] >= case.goal else 'MISS'}"
            print(
                f"{case.robots:>6} {case.layout:>8} {int(row['bricks']):>6} "
                f"{'yes' if arms else 'no':>5} {row['steps_per_s']:>8.0f} {row['rtf']:>7.2f} "
                f"{row['rtf_wall']:>8.2f} {row['bare_rtf']:>8.2f} "
                f"{row['rtf'] / row['bare_rtf']:>6.2f} {goal:>10} {int(row['warnings']):>4}",
                flush=True,
            )


if __name__ == "__main__":
    main()
