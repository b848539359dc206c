"""``pgswarm inspect RUN.mcap``: what a recording holds.

Prints the file's size, message count, duration, the run's version and options (the
``pgswarm.run`` metadata), whether the run finished (``pgswarm.run_end``: complete, outcome)
and a table of topics with their types, counts, rates and sizes. Reads torn files (a killed
run) and bags of other writers (rosbag2, ``rosbags``). ``--plot PNG`` draws the deliveries over
time and the robot tracks; ``--json`` prints the summary as JSON instead of text.
"""

from __future__ import annotations

import argparse
import json
import sys

from pgswarm.commands._common import (
    HelpFormatter,
    add_force,
    add_quiet,
    exit_epilog,
    quiet_stdout_on_broken_pipe,
)
from pgswarm.exit_codes import EXIT_OK

__all__ = ["inspect_command", "register"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``inspect`` subcommand."""
    p = subparsers.add_parser(
        "inspect",
        help="summarise an MCAP recording: topics, counts, rates, duration, run options",
        description=(
            "Summarise an MCAP recording (pgswarm run --record, or a ROS 2 bag): topics with "
            "types, message counts, rates and sizes, the duration, the run's version and "
            "options, and whether it finished. Torn files (a killed run) are read up to their "
            "last complete chunk."
        ),
        epilog=exit_epilog(),
        formatter_class=HelpFormatter,
    )
    p.add_argument("recording", metavar="RUN.mcap", help="the MCAP file")
    p.add_argument(
        "--plot", default=None, metavar="PNG", help="draw deliveries over time and robot tracks"
    )
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    add_force(p)
    add_quiet(p)
    p.set_defaults(func=inspect_command)


def inspect_command(args: argparse.Namespace) -> int:
    """Summarise (and plot) the recording; exit code 0 (1 for an unreadable file)."""
    from pgswarm.results import IMAGE_SUFFIXES, check_output
    from pgswarm.telemetry.inspect import format_summary, plot, summarise

    png = None
    if args.plot is not None:
        png = check_output(args.plot, "--plot", IMAGE_SUFFIXES, bool(args.force))
    summary = summarise(args.recording)
    if png is not None:
        plot(args.recording, png)
    with quiet_stdout_on_broken_pipe():
        if args.json:
            print(json.dumps(summary.to_dict(), indent=1, sort_keys=True))
        else:
            print(format_summary(summary))
            if png is not None:
                print(f"plot: {png}")
        sys.stdout.flush()
    return EXIT_OK
