"""``pgswarm report DIR``: the report of an experiment's sweep folder, from its runs.csv.

Example: ``pgswarm report out/experiments/scalability_flat``.

DIR is a folder written by ``pgswarm experiment`` (runs.csv and experiment.json), or a folder
holding such folders (each gets its report). Written into each, from the rows only (so a
report of a sweep still running, or interrupted, is a report of its finished runs):
summary.csv (mean, sd, 95 % CI per treatment), tests.csv (pairwise two-tailed Welch t-tests,
Bonferroni-corrected), figure.png and figure.svg (matplotlib), runs.parquet and report.txt;
the text is printed, with the ratios against the paper (see
:mod:`pgswarm.experiments.report`).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pgswarm.commands._common import (
    HelpFormatter,
    add_quiet,
    exit_epilog,
    quiet_stdout_on_broken_pipe,
)
from pgswarm.errors import InputError

__all__ = ["register", "report_command", "sweep_folders"]

_EPILOG = f"""\
outputs (in each sweep folder): summary.csv, tests.csv, figure.png, figure.svg, runs.parquet
(every row, typed, with the folder's settings: pandas.read_parquet / polars.read_parquet open
it), report.txt (what is printed).

ratios against the paper (flat world): steps(4)/steps(64) vs 6.46 (scalability); deliveries
per period at 64 vs 4 agents vs 3.96 (robustness); steps after notice at step 3 / step 2 vs
1.196 and step 4 / step 2 vs 1.365 (adaptability).

examples:
  pgswarm report out/experiments/scalability_flat
  pgswarm report out/experiments

{exit_epilog()}
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``report`` subcommand."""
    p = subparsers.add_parser(
        "report",
        help="summary, t-tests, figures and ratios against the paper of experiment sweeps",
        description=(
            "Report on the sweep folder(s) of `pgswarm experiment`: summary table with 95 % "
            "confidence intervals, pairwise two-tailed t-tests with the Bonferroni correction, "
            "figures in the style of the paper's (PNG and SVG), runs.parquet and the ratios "
            "against the paper's numbers."
        ),
        epilog=_EPILOG,
        formatter_class=HelpFormatter,
    )
    p.add_argument("folder", metavar="DIR", help="a sweep folder, or a folder of sweep folders")
    add_quiet(p)
    p.set_defaults(func=report_command)


def sweep_folders(folder: Path) -> list[Path]:
    """``folder`` itself when it holds runs.csv, else its sub-folders that do (sorted).

    Raises:
        InputError: not a folder, or no sweep folder in it.
    """
    if not folder.is_dir():
        raise InputError("expected a folder written by `pgswarm experiment`", folder)
    if (folder / "runs.csv").exists():
        return [folder]
    found = sorted(p for p in folder.iterdir() if (p / "runs.csv").is_file())
    if not found:
        raise InputError(
            "no runs.csv here or in its sub-folders (run `pgswarm experiment NAME --out DIR`)",
            folder,
        )
    return found


def report_command(args: argparse.Namespace) -> int:
    """Write and print the report of each sweep folder."""
    from pgswarm.exit_codes import EXIT_OK
    from pgswarm.experiments.report import write_report

    texts = [write_report(f).text for f in sweep_folders(Path(args.folder))]
    with quiet_stdout_on_broken_pipe():
        print("\n\n".join(texts))
        sys.stdout.flush()
    return EXIT_OK
