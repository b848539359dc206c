"""The ``pgswarm`` command line: ``pgswarm --help`` lists the subcommands."""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from pgswarm import __version__
from pgswarm.errors import PgswarmError

# Subcommand modules under pgswarm/commands/, in the order --help lists them.
COMMANDS: tuple[str, ...] = ("bench", "demo", "detector", "perception", "plan", "run", "view")

EXIT_BAD_INPUT = 1


def build_parser() -> argparse.ArgumentParser:
    """The argument parser with every subcommand registered."""
    parser = argparse.ArgumentParser(
        prog="pgswarm",
        description=(
            "Planner-guided robot swarms: a shared PDDL/GraphPlan planner and decentralized "
            "executive on a MuJoCo digital twin of a LoCoBot PX100 swarm, a fast 2D world, "
            "and real robots."
        ),
    )
    parser.add_argument("--version", action="version", version=f"pgswarm {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMANDS:
        module = importlib.import_module(f"pgswarm.commands.{name}")
        module.register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the process exit code."""
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return EXIT_BAD_INPUT
    try:
        code: int = args.func(args)
    except PgswarmError as exc:
        print(f"pgswarm {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    return code


if __name__ == "__main__":
    sys.exit(main())
