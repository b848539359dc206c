"""``pgswarm replay RUN.mcap``: recorded camera, depth and odometry through the perception again.

A twin recording made at ``--perception camera`` is replayed tick by tick through the same
pipeline (AprilTag localisation, EKF, brick detector, brick localisation) and compared with the
estimates in the file: the exit code is 0 when every estimate is reproduced exactly, 8
(:data:`~pgswarm.exit_codes.EXIT_REPLAY_MISMATCH`) when one differs (the first difference is printed). Any other bag
(rosbag2-style MCAP with the LoCoBot's topic names from the hardware topic map, or a twin
recording at perception oracle or truth) is replayed through the same pipeline from its
odometry, joint states, colour, depth and camera info. Both
write the replayed estimates to ``--estimates PATH.mcap`` (default: ``RUN.estimates.mcap``
beside the file).
"""

from __future__ import annotations

import argparse
import sys

from pgswarm.commands._common import (
    HelpFormatter,
    add_force,
    add_quiet,
    exit_epilog,
    quiet_stdout_on_broken_pipe,
)
from pgswarm.errors import ConfigError
from pgswarm.exit_codes import EXIT_OK, EXIT_REPLAY_MISMATCH

__all__ = ["EXIT_MISMATCH", "register", "replay_command"]

EXIT_MISMATCH = EXIT_REPLAY_MISMATCH
"""``replay``: a replayed estimate differs from the recorded one (the exit code's short name
here; :data:`pgswarm.exit_codes.EXIT_REPLAY_MISMATCH`)."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``replay`` subcommand."""
    p = subparsers.add_parser(
        "replay",
        help="replay a recording's camera, depth and odometry through the perception pipeline",
        description=(
            "Replay a recording through the perception pipeline. A twin recording made with "
            "--perception camera is compared estimate by estimate (exit 0: all equal, "
            f"{EXIT_MISMATCH}: one differs); a ROS 2 bag from a LoCoBot (topic names from the "
            "hardware topic map) is replayed and its estimates written beside it."
        ),
        epilog=exit_epilog(),
        formatter_class=HelpFormatter,
    )
    p.add_argument("recording", metavar="RUN.mcap", help="the MCAP file")
    p.add_argument(
        "--estimates",
        default=None,
        metavar="PATH.mcap",
        help="write the replayed estimates here (default: RUN.estimates.mcap beside the recording)",
    )
    p.add_argument(
        "--scenario",
        default=None,
        metavar="SCENARIO",
        help="the arena's scenario, for its tag map, given the same as SCENARIO elsewhere (a "
        "name, a folder or its scenario.yaml; default: the run's; brick_layering for a foreign "
        "bag)",
    )
    p.add_argument("--layout", default=None, help="the scenario's layout (default: the run's)")
    p.add_argument(
        "--namespace",
        action="append",
        default=[],
        metavar="NS",
        help="foreign bag: the robot namespace(s) to replay (default: all found)",
    )
    p.add_argument(
        "--initial-pose",
        default=None,
        metavar="X,Y,YAW",
        help="foreign bag: where the robot starts [m, m, rad] (default: unknown, found from "
        "the tags)",
    )
    p.add_argument(
        "--frame-period",
        type=float,
        default=0.2,
        metavar="S",
        help="foreign bag: least time between processed frames [s]",
    )
    p.add_argument("--topic-map", default=None, metavar="YAML", help="a lab's own topic map")
    p.add_argument(
        "--variant",
        action="append",
        default=[],
        metavar="NAME",
        help="topic map variants, e.g. kobuki, realsense_nested",
    )
    add_force(p)
    add_quiet(p)
    p.set_defaults(func=replay_command)


def replay_command(args: argparse.Namespace) -> int:
    """Replay and report; exit 0, or EXIT_MISMATCH when a twin estimate differs."""
    from pgswarm.results import check_output
    from pgswarm.telemetry.replay import default_output, replay_bag, replay_twin, twin_recording

    out = check_output(
        args.estimates if args.estimates is not None else default_output(args.recording),
        "--estimates",
        (".mcap",),
        bool(args.force),
    )
    pose = None
    if args.initial_pose is not None:
        try:
            pose = [float(v) for v in args.initial_pose.split(",")]
        except ValueError:
            pose = []
        if len(pose) != 3:
            raise ConfigError(
                f"expected X,Y,YAW (three numbers), got {args.initial_pose!r}", key="--initial-pose"
            )
    out.parent.mkdir(parents=True, exist_ok=True)  # check_output: missing folders are made
    if twin_recording(args.recording):
        rep = replay_twin(args.recording, out, scenario=args.scenario, layout=args.layout)
        with quiet_stdout_on_broken_pipe():
            for ns, r in sorted(rep.robots.items()):
                state = "identical" if r.mismatches == 0 else f"{r.mismatches} ticks DIFFER"
                print(
                    f"{ns}: {r.ticks} pipeline ticks, {r.frames} frames, {r.fixes} tag fixes, "
                    f"{r.bricks} brick sightings: {state}"
                )
                if r.first_mismatch:
                    print(f"  first difference: {r.first_mismatch}")
            verdict = "reproduced exactly" if rep.identical else "NOT reproduced"
            print(f"replay of {args.recording}: estimates {verdict}; replayed: {out}")
            sys.stdout.flush()
        return EXIT_OK if rep.identical else EXIT_MISMATCH
    bag = replay_bag(
        args.recording,
        out,
        scenario=args.scenario,
        layout=args.layout,
        namespaces=args.namespace or None,
        initial_pose=pose,
        frame_period=args.frame_period,
        topic_map=args.topic_map,
        variants=args.variant,
    )
    with quiet_stdout_on_broken_pipe():
        for ns, r in sorted(bag.robots.items()):
            final = ", ".join(f"{v:.3f}" for v in r.final_pose)
            print(
                f"{ns}: {r.ticks} pipeline ticks, {r.frames} frames, {r.fixes} tag fixes, "
                f"{r.bricks} brick sightings; final pose ({final})"
            )
        print(f"estimates: {bag.output}")
        sys.stdout.flush()
    return EXIT_OK
