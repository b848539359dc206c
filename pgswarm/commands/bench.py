"""``pgswarm bench grasp --trials N --seed S [--perception oracle|camera|truth] [--json out.json]``.

Runs the grasp-success benchmark of :mod:`pgswarm.sim.grasp_trials` in the twin (physics grasps: mink
IK, actuated fingers, friction holds the brick): randomised trials, each a full approach, pick,
lift, 2 s hold and place. Prints the success criteria, the success rate with its 95% Wilson
interval, the failure modes counted and the median time per trial (simulated and wall), with a
tqdm progress bar on stderr; ``--json`` also writes the full result (every trial) to a file.
``--perception camera`` estimates the brick from the robot's RGB-D camera and odometry
(:mod:`pgswarm.perception.grasp_estimate`, the committed detector weights; says so when they are
missing); the output and the JSON name the perception that ran.
``--oracle-noise POS_M YAW_DEG`` adds Gaussian noise to the oracle's or truth's brick estimates
(``oracle`` already carries the fitted noise model's brick error; ``truth`` none).

Exit codes: 0 when the run completed, 1 for bad input.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from pgswarm.commands._common import HelpFormatter, add_force, add_quiet, check_seed, exit_epilog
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
        epilog=exit_epilog(),
        formatter_class=HelpFormatter,
    )
    p.add_argument("benchmark", choices=BENCHMARKS, help="which benchmark")
    p.add_argument("--trials", type=int, default=200, help="number of trials")
    p.add_argument("--seed", type=int, default=0, help="batch seed")
    p.add_argument(
        "--perception",
        choices=("oracle", "camera", "truth"),
        default="oracle",
        help=(
            "brick pose source: oracle (ground truth + the fitted noise model), camera "
            "(detector + depth + odometry) or truth (noise-free ground truth)"
        ),
    )
    p.add_argument(
        "--oracle-noise",
        type=float,
        nargs=2,
        default=(0.0, 0.0),
        metavar=("POS_M", "YAW_DEG"),
        help="standard deviations of the oracle's brick position [m] and yaw [deg]",
    )
    p.add_argument("--json", type=Path, default=None, metavar="PATH", help="write results here")
    add_force(p)
    add_quiet(p)
    p.add_argument("--no-progress", action="store_true", help="the same as --quiet")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the benchmark named by ``args``; returns the exit code."""
    import time

    from pgswarm.results import check_output, metadata, utc_now, write_json

    started_utc, start = utc_now(), time.perf_counter()
    if not 1 <= args.trials <= 100_000:
        raise InputError(f"--trials must be 1..100000, got {args.trials}")
    check_seed(args.seed)
    out = None if args.json is None else check_output(args.json, "--json", None, args.force)
    position, yaw = args.oracle_noise
    if not (math.isfinite(position) and math.isfinite(yaw) and position >= 0 and yaw >= 0):
        raise InputError(f"--oracle-noise must be two finite numbers >= 0, got {position} {yaw}")
    from pgswarm.sim.grasp_trials import TrialOptions, format_summary, run_batch

    options = TrialOptions(oracle_noise=(position, math.radians(yaw)))
    quiet = args.quiet or args.no_progress
    result = run_batch(args.trials, args.seed, args.perception, options, progress=not quiet)
    if out is not None:
        extra = _identities(args.perception)
        meta = {**metadata(started_utc, time.perf_counter() - start), **extra}
        write_json(out, {**result.as_dict(), "meta": meta})
    print(format_summary(result))
    if out is not None:
        print(f"wrote {out}")
    return 0


def _identities(perception: str) -> dict[str, object]:
    """The noise model or detector weights a grasp benchmark used."""
    from pgswarm.results import file_identity

    if perception == "oracle":
        from pgswarm.perception.oracle import NOISE_MODEL_PATH

        return {"noise_model": file_identity(NOISE_MODEL_PATH)}
    if perception == "camera":
        from pgswarm.perception.detector.shipped import SHIPPED_WEIGHTS

        return {"detector_weights": file_identity(SHIPPED_WEIGHTS)}
    return {}
