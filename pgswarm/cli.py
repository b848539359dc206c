"""The ``pgswarm`` command line: ``pgswarm --help`` lists the subcommands."""

from __future__ import annotations

import argparse
import importlib
import sys
from collections.abc import Sequence

from pgswarm import __version__
from pgswarm.errors import PgswarmError
from pgswarm.exit_codes import EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_OK

# Subcommand modules under pgswarm/commands/, in the order --help lists them.
COMMANDS: tuple[str, ...] = (
    "agent",
    "arena",
    "bench",
    "demo",
    "detector",
    "experiment",
    "inspect",
    "perception",
    "plan",
    "replay",
    "report",
    "run",
    "twin",
    "view",
)


def _epilog() -> str:
    from pgswarm.exit_codes import exit_epilog

    return exit_epilog(outcomes=True)


def build_parser(commands: Sequence[str] = COMMANDS) -> argparse.ArgumentParser:
    """The argument parser with the subcommands ``commands`` (default: all) registered.

    Registering imports each subcommand module; those import only light modules at import time
    (heavy ones such as torch and mujoco inside ``func``).
    """
    parser = argparse.ArgumentParser(
        prog="pgswarm",
        description=(
            "Planner-guided robot swarms: a shared PDDL/GraphPlan planner and decentralized "
            "executive on a MuJoCo digital twin of a LoCoBot PX100 swarm, a fast 2D world, "
            "and real robots."
        ),
        epilog=_epilog(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    parser.add_argument("--version", action="version", version=f"pgswarm {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in commands:
        module = importlib.import_module(f"pgswarm.commands.{name}")
        module.register(subparsers)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the process exit code."""
    args_list = sys.argv[1:] if argv is None else list(argv)
    if args_list[:1] == ["--version"]:
        # argparse acts on a leading --version before anything after it, so the subcommands
        # are not needed: print the version and exit without importing them.
        build_parser(commands=()).parse_args(args_list)
    # `pgswarm COMMAND ...` parses the same with only COMMAND registered (its usage, help and
    # errors are its own subparser's), so the other subcommand modules are not imported.
    commands = args_list[:1] if args_list[:1] and args_list[0] in COMMANDS else COMMANDS
    parser = build_parser(commands)
    args = parser.parse_args(args_list)
    if args.command is None:
        parser.print_help()
        return EXIT_BAD_INPUT
    try:
        code: int = args.func(args)
    except PgswarmError as exc:
        print(f"pgswarm {args.command}: error: {_one_line(str(exc))}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except KeyboardInterrupt:
        print(f"pgswarm {args.command}: interrupted", file=sys.stderr)
        return EXIT_INTERRUPTED
    except BrokenPipeError:
        # The reader of stdout went away (`| head`): stop quietly, as a filter does.
        from pgswarm.commands._common import silence_stdout

        silence_stdout()
        return EXIT_OK
    except OSError as exc:  # a file that vanished or a full disk while writing
        print(f"pgswarm {args.command}: error: {_one_line(str(exc))}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except MemoryError:
        print(
            f"pgswarm {args.command}: error: out of memory; the input is too large "
            "(fewer agents, bricks or a smaller file)",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    return code


def _one_line(text: str) -> str:
    """An error message on one line (multi-line details joined with '; ')."""
    return "; ".join(part.strip() for part in text.splitlines() if part.strip())


if __name__ == "__main__":
    sys.exit(main())
