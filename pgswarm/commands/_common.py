"""What every subcommand shares: one help formatter (defaults shown), the exit-code epilog,
and the common arguments (the scenario positional, ``--quiet``, ``--force``, seeds).

Light by construction: the CLI imports this module for ``--help``.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from pgswarm.errors import InputError
from pgswarm.exit_codes import exit_epilog

__all__ = [
    "SEED_MAX",
    "HelpFormatter",
    "add_force",
    "add_quiet",
    "add_scenario",
    "check_out_dir",
    "check_seed",
    "exit_epilog",
    "load_detector",
    "quiet_stdout_on_broken_pipe",
    "scenario_of",
    "silence_stdout",
]

SEED_MAX = 2**32 - 1
"""Largest seed every command accepts (seeds are 0..SEED_MAX)."""


class HelpFormatter(argparse.RawDescriptionHelpFormatter):
    """Keeps descriptions and epilogs as written and shows each option's default (unless its
    help already names it, or there is none to show)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        default = action.default
        if (
            "default" in text
            or default is None
            or default is False
            or default is argparse.SUPPRESS
            or default == []
            or not action.option_strings
        ):
            return text
        shown = " ".join(str(v) for v in default) if isinstance(default, tuple) else default
        return f"{text} (default: {shown})"


def add_scenario(
    parser: argparse.ArgumentParser, optional: str | None = None, alias: bool = False
) -> None:
    """The scenario positional: a shipped scenario's name (``pgswarm/assets/scenarios/``, see
    :func:`pgswarm.scenario.available_scenarios`), a scenario folder, or its scenario.yaml.

    optional: a default that makes it optional (``nargs='?'``). alias: also accept it as
    ``--scenario SCENARIO`` (read both with :func:`scenario_of`).
    """
    text = (
        "scenario: a shipped scenario's name (e.g. brick_layering), a scenario folder, or its "
        "scenario.yaml"
    )
    if optional is None:
        parser.add_argument("scenario", metavar="SCENARIO", help=text)
    else:
        parser.add_argument(
            "scenario",
            nargs="?",
            default=optional,
            metavar="SCENARIO",
            help=f"{text} (default: {optional})",
        )
    if alias:
        parser.add_argument(
            "--scenario",
            dest="scenario_option",
            default=None,
            metavar="SCENARIO",
            help="the scenario, as an option (same as SCENARIO)",
        )


def scenario_of(args: argparse.Namespace, default: str | None = None) -> str | None:
    """The scenario given as ``--scenario`` (when :func:`add_scenario` added it) or as the
    positional, else ``default``."""
    return getattr(args, "scenario_option", None) or getattr(args, "scenario", None) or default


def check_out_dir(
    folder: str | Path, names: Sequence[str], force: bool = False, flag: str = "--out"
) -> dict[str, Path]:
    """Validate an output folder and the files a command writes into it, before any work.

    ``folder`` must be a folder (or not exist yet); a name that looks like one of the files
    (same extension, e.g. ``--out model.yaml``) is refused with the names that go inside it.
    Each ``folder/name`` is checked as :func:`pgswarm.results.check_output` does (an existing
    file only with ``force``). Returns ``{name: folder/name}``.

    Raises:
        InputError: naming the flag, the path and what is wrong.
    """
    from pgswarm.results import check_output

    out = Path(folder)
    inside = ", ".join(names)
    if str(folder) == "":
        raise InputError(f"{flag}: expected a folder, got ''")
    if out.exists() and not out.is_dir():
        raise InputError(f"{flag}: expected a folder (it gets {inside}); this is a file", out)
    if not out.exists() and out.suffix.lower() in {Path(n).suffix.lower() for n in names}:
        raise InputError(
            f"{flag}: expected a folder, not a file name; {inside} are written inside it", out
        )
    return {name: check_output(out / name, flag, None, force) for name in names}


def add_quiet(parser: argparse.ArgumentParser) -> None:
    """``--quiet``: no progress bars or progress lines on stderr (results still print)."""
    parser.add_argument(
        "--quiet", action="store_true", help="no progress bar or progress lines on stderr"
    )


def add_record_options(group: argparse._ArgumentGroup) -> None:
    """What an MCAP recording holds (``run --record``, ``experiment --record``):
    --record-images, --image-rate, --no-record-depth, --state-rate."""
    group.add_argument(
        "--record-images",
        default="jpeg",
        choices=("jpeg", "raw", "none"),
        help="twin: camera images as CompressedImage JPEG, raw Image, or none",
    )
    group.add_argument(
        "--image-rate",
        type=float,
        default=2.0,
        metavar="HZ",
        help="twin: camera images per simulated second per robot",
    )
    group.add_argument(
        "--no-record-depth", action="store_true", help="twin: leave the aligned depth out"
    )
    group.add_argument(
        "--state-rate",
        type=float,
        default=None,
        metavar="HZ",
        help="odometry, poses, /tf, agent states per simulated second (default: 10 in the "
        "twin, 1 in the flat world)",
    )


def add_force(parser: argparse.ArgumentParser) -> None:
    """``--force``: replace existing output files (refused without it)."""
    parser.add_argument(
        "--force", action="store_true", help="replace output files that already exist"
    )


def check_seed(value: int, flag: str = "--seed") -> int:
    """A seed in 0..SEED_MAX, else InputError naming the flag and the range."""
    if isinstance(value, bool) or not 0 <= value <= SEED_MAX:
        raise InputError(f"{flag}: must be an integer in 0..{SEED_MAX}, got {value}")
    return value


def silence_stdout() -> None:
    """Point stdout at /dev/null (after a reader such as ``| head`` went away), so that
    later prints and the interpreter's final flush raise nothing."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, sys.stdout.fileno())
    except (OSError, ValueError, AttributeError):
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 (lives until exit)
    finally:
        os.close(devnull)


@contextlib.contextmanager
def quiet_stdout_on_broken_pipe() -> Iterator[None]:
    """Run a block of prints; if stdout's reader has gone (BrokenPipeError), stop printing
    quietly and carry on after the block."""
    try:
        yield
    except BrokenPipeError:
        silence_stdout()


def load_detector(path: str | Path, flag: str = "--weights") -> Any:
    """:meth:`BrickDetector.load <pgswarm.perception.detector.BrickDetector.load>` with every
    way a file can fail to be detector weights reported as one InputError naming the flag."""
    from pgswarm.errors import PgswarmError
    from pgswarm.results import check_input_size

    p = Path(path)
    if not p.is_file():
        raise InputError(f"{flag}: detector weights not found", p)
    check_input_size(p, 512 * 1024 * 1024)
    from pgswarm.perception.detector import BrickDetector

    try:
        return BrickDetector.load(p)
    except PgswarmError:
        raise
    except Exception as exc:  # torch.load raises many kinds (pickle, zip, key, runtime)
        first = (str(exc).strip().splitlines() or [""])[0][:160]
        raise InputError(
            f"{flag}: not brick detector weights (a .pt file written by 'pgswarm detector "
            f"train'): {type(exc).__name__}: {first}",
            p,
        ) from exc
