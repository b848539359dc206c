"""Localisation in the twin: a robot drives the Brick Layering physical arena with the camera
pipeline at 5 Hz; position and heading RMSE of the estimate against the truth, next to the
odometry-only drift.

The route wanders between seeded waypoints at up to 0.25 m/s; the camera tower alternates 3 s
looking at the nearest wall tag (aimed from the robot's own estimate) and 2 s looking down at
the floor, as a collecting robot does (pgswarm.commands.perception.measure_localization).
Goals (issue #6, not asserted): position RMSE <= 3 cm, heading RMSE <= 2 deg.

    .venv/bin/python benchmarks/bench_localization.py [--seconds 120] [--seeds 0 1 2]
        [--resolution 320 240]
"""

from __future__ import annotations

import argparse
import math
import os
import time

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

from pgswarm.commands.perception import measure_localization


def _rmse(x: np.ndarray) -> float:
    return math.sqrt(float(np.mean(np.asarray(x) ** 2))) if len(x) else math.nan


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=120.0)
    parser.add_argument("--seeds", type=int, nargs="*", default=[0, 1, 2])
    parser.add_argument("--resolution", type=int, nargs=2, default=[320, 240])
    args = parser.parse_args(argv)
    res = (args.resolution[0], args.resolution[1])
    print(
        f"{args.seconds:g} s drives, camera {res[0]}x{res[1]} at 5 Hz; errors: RMSE (max) [cm, deg]"
    )
    print(
        f"{'seed':>4} {'pos_cm':>14} {'head_deg':>14} {'fix_cm':>7} {'fix_deg':>7} "
        f"{'fixes':>9} {'rej':>4} {'odo_pos_cm':>15} {'odo_head_deg':>14} {'wall_s':>7}"
    )
    totals: dict[str, list[np.ndarray]] = {"p": [], "y": [], "op": [], "oy": []}
    for seed in args.seeds:
        start = time.perf_counter()
        rec = measure_localization(args.seconds, seed, res)
        wall = time.perf_counter() - start
        p, y = rec.errors()
        op, oy = rec.errors("odometry")
        has = np.isfinite(rec.fix[:, 0])
        fp, fy = rec.errors("fix")
        for k, v in (("p", p), ("y", y), ("op", op), ("oy", oy)):
            totals[k].append(v)
        print(
            f"{seed:>4} {100 * _rmse(p):6.2f} ({100 * p.max():5.2f}) "
            f"{math.degrees(_rmse(y)):6.2f} ({math.degrees(np.abs(y).max()):5.2f}) "
            f"{100 * _rmse(fp[has]):7.2f} {math.degrees(_rmse(fy[has])):7.2f} "
            f"{int(has.sum()):>4}/{len(has):<4} {int(has.sum() - rec.accepted.sum()):>4} "
            f"{100 * _rmse(op):6.2f} ({100 * op.max():6.2f}) "
            f"{math.degrees(_rmse(oy)):5.2f} ({math.degrees(np.abs(oy).max()):5.2f}) "
            f"{wall:7.1f}"
        )
    p, y = np.concatenate(totals["p"]), np.concatenate(totals["y"])
    op, oy = np.concatenate(totals["op"]), np.concatenate(totals["oy"])
    print(
        f"all: position RMSE {100 * _rmse(p):.2f} cm (goal <= 3), heading RMSE "
        f"{math.degrees(_rmse(y)):.2f} deg (goal <= 2); odometry only: {100 * _rmse(op):.2f} cm, "
        f"{math.degrees(_rmse(oy)):.2f} deg"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
