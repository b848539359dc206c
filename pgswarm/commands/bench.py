"""``pgswarm bench grasp --trials N --seed S [--perception oracle|camera] [--json out.json]``.

Runs the grasp-success benchmark of :mod:`pgswarm.sim.grasp_trials` in the twin (physics grasps: mink
IK, actuated fingers, friction holds the brick): randomised trials, each a full approach, pick,
lift, 2 s hold and place. Prints the success criteria, the success rate with its 95% Wilson
interval, the failure modes counted and the median time per trial (simulated and wall), with a
tqdm progress bar on stderr; ``--json`` also writes the full result (every trial) to a file.
``--perception camera`` estimates the brick from the robot's RGB-D camera and odometry
(:mod:`pgswarm.grasp.camera_estimate`, the committed detector weights; says so when they are
missing); the output and the JSON name the perception that ran.
``--oracle-noise POS_M YAW_DEG`` adds Gaussian noise to the oracle's brick estimates.

Exit codes: 0 when the run completed, 1 for bad input.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from pgswarm.errors import InputError

__all__ = ["BENCHMARKS", "register", "run"]

BENCHMARKS: tuple[str, ...] = ("grasp",)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``bench`` subcommand."""
    p = subparsers.add_parser(
        "bench",
        help="run a twin benchmark (grasp: pick-and-place success rate)",
        description=(
            "Run a benchmark in the MuJoCo twin. grasp: randomised approach-pick-lift-hold-"
            "place trials (brick colour, position and yaw, lighting, neighbouring bricks); "
            "prints the success rate with a 95% Wilson interval and the failure modes."
        ),
    )
    p.add_argument("benchmark", choices=BENCHMARKS, help="which benchmark")
    p.add_argument("--trials", type=int, default=200, help="number of trials (default 200)")
    p.add_argument("--seed", type=int, default=0, help="batch seed (default 0)")
    p.add_argument(
        "--perception",
        choices=("oracle", "camera"),
        default="oracle",
        help="brick pose source: oracle (ground truth) or camera (detector + depth + odometry)",
    )
    p.add_argument(
        "--oracle-noise",
        type=float,
        nargs=2,
        default=(0.0, 0.0),
        metavar=("POS_M", "YAW_DEG"),
        help="standard deviations of the oracle's brick position [m] and yaw [deg] (default 0 0)",
    )
    p.add_argument("--json", type=Path, default=None, metavar="OUT", help="write results here")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the benchmark named by ``args``; returns the exit code."""
    if args.trials < 1:
        raise InputError(f"--trials must be at least 1, got {args.trials}")
    if args.json is not None and not args.json.parent.is_dir():
        raise InputError(f"--json {args.json}: folder {args.json.parent} does not exist")
    position, yaw = args.oracle_noise
    if not (math.isfinite(position) and math.isfinite(yaw) and position >= 0 and yaw >= 0):
        raise InputError(f"--oracle-noise must be two finite numbers >= 0, got {position} {yaw}")
    from pgswarm.sim.grasp_trials import TrialOptions, format_summary, run_batch

    options = TrialOptions(oracle_noise=(position, math.radians(yaw)))
    result = run_batch(
        args.trials, args.seed, args.perception, options, progress=not args.no_progress
    )
    print(format_summary(result))
    if args.json is not None:
        args.json.write_text(json.dumps(result.as_dict(), indent=2) + "\n")
        print(f"wrote {args.json}")
    return 0
