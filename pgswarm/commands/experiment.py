"""``pgswarm experiment NAME``: one of the paper's experiments as a sweep of runs.

Example: ``pgswarm experiment scalability --world twin --runs 3 --out out/exp_scal``.

Every run's row is appended to ``DIR/runs.csv`` as the run ends (so Ctrl-C or a kill loses no
finished run), a rerun of the same command skips the (treatment, seed) pairs already there,
``--record REC`` records every run to ``REC/<treatment>_seed<seed>.mcap`` and keeps the files
of the runs that did not complete (``--record-only failed``, the default) or all of them,
and at the end the report of ``pgswarm report DIR`` (:mod:`pgswarm.experiments.report`:
summary.csv, tests.csv, figure.png and .svg, runs.parquet, report.txt) is written from the
rows (all derived, so they are rewritten each time) and printed. ``--engine ray`` runs the
runs as Ray tasks (``--address`` of a cluster, or a local instance).
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any

from pgswarm.commands._common import (
    HelpFormatter,
    add_quiet,
    add_record_options,
    check_seed,
    exit_epilog,
    quiet_stdout_on_broken_pipe,
)
from pgswarm.errors import InputError

__all__ = ["experiment_command", "register"]

NAMES = ("scalability", "robustness", "adaptability")  # pgswarm.experiments.specs.NAMES
_EPILOG = f"""\
experiments (the paper's parameters; --agents overrides the counts):
  scalability   flat: 256 bricks, 4 8 16 32 64 agents, ticks to completion (paper: 23,537 for
                4 down to 3,643 for 64); twin: 16 bricks, 1-4 robots, time to completion and
                the speedup over one robot (paper: 1.87x, 2.5x, 2.75x)
  robustness    flat: from 16 agents, doubled or halved every 500 ticks among 4..64,
                deliveries per period by agent count (paper: 8.5 for 4 up to 33.7 for 64);
                twin: from 3 robots, one in or out every 2 simulated minutes among 1..4, bricks
                per minute by robot count (paper: 0.53 for one, 1.26 for four)
  adaptability  the red row moved back to the field after plan step 2, 3 or 4 and the
                external sensor notifies the robots; flat: 32 agents, 256 bricks (paper:
                5,491 / 6,569 / 7,494 steps); twin: 2 robots, 8 bricks
outputs (in --out DIR): runs.csv (a row per run, appended as it ends), experiment.json (the
settings a rerun must share), then as `pgswarm report DIR` writes them: summary.csv (mean, sd,
95 % CI), tests.csv (two-tailed Welch t-tests between groups, Bonferroni-corrected as in the
paper), figure.png and figure.svg, runs.parquet, report.txt (with the ratios against the
paper). A run counts as completed only when its outcome is 'completed' (every agent done and
the world holds the goal).
recordings (--record REC): REC/<treatment>_seed<seed>.mcap per run, recorded in the process
that runs it (--jobs, Ray tasks: REC must be a folder every worker writes to); with
--record-only failed (default) a completed run's file is deleted when the run ends; the row's
'recording' column names each file kept.

examples:
  pgswarm experiment scalability --runs 20 --jobs 2
  pgswarm experiment adaptability --world twin --runs 1 --out out/exp_adapt
  pgswarm experiment robustness --world flat --agents 4,8,16 --runs 5
  pgswarm experiment scalability --runs 1000 --engine ray --address auto
  pgswarm experiment scalability --runs 100 --max-ticks 8000 --record out/failed_runs

exit: 0 the sweep ran (whatever its runs' outcomes); 1 bad input, or some runs were refused
or failed (their rows say why; a rerun retries them); 2 usage; 130 interrupted (finished rows
kept: rerun the same command to resume).
{exit_epilog()}
"""


def _counts(text: str) -> list[int]:
    """'4,8,16' or '4' -> [4, 8, 16] (argparse type for --agents)."""
    try:
        out = [int(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected integers like 4,8,16, got {text!r}") from None
    if not out:
        raise argparse.ArgumentTypeError(f"expected integers like 4,8,16, got {text!r}")
    return out


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``experiment`` subcommand."""
    p = subparsers.add_parser(
        "experiment",
        help="run one of the paper's experiments (many runs): CSV, summary and figure",
        description=(
            "Run one of the paper's three experiments (section 4) as a sweep: K seeded runs "
            "per treatment in the flat world or the MuJoCo twin, each run's row appended to "
            "DIR/runs.csv as it ends (resumable), then DIR/summary.csv, DIR/figure.png and a "
            "table beside the paper's numbers."
        ),
        epilog=_EPILOG,
        formatter_class=HelpFormatter,
    )
    p.add_argument("name", metavar="NAME", choices=NAMES, help=f"one of {', '.join(NAMES)}")
    p.add_argument("--world", default="flat", choices=("flat", "twin"), help="world backend")
    p.add_argument("--runs", type=int, default=10, metavar="K", help="runs per treatment")
    p.add_argument(
        "--seed",
        type=int,
        default=0,
        metavar="BASE",
        help="base seed; run i's seed is numpy SeedSequence([BASE, i])'s first word (recorded)",
    )
    p.add_argument(
        "--agents",
        type=_counts,
        nargs="+",
        default=None,
        metavar="N",
        help="agent counts instead of the paper's (e.g. 1 2 or 4,8,16): scalability's "
        "treatments, robustness's churn range, adaptability's agents",
    )
    p.add_argument(
        "--jobs",
        type=int,
        default=1,
        metavar="N",
        help="worker processes (local engine), or the CPUs of a local Ray instance (ray engine "
        "without --address)",
    )
    p.add_argument(
        "--engine",
        default="local",
        choices=("local", "ray"),
        help="where the runs run: 'local' (this machine's processes) or 'ray' (Ray tasks; "
        "pip install pgswarm[ray]); the rows are the same",
    )
    p.add_argument(
        "--address",
        default=None,
        metavar="auto|HOST:PORT",
        help="with --engine ray: the cluster to submit to ('auto': the one this machine "
        "belongs to; HOST:PORT of its head, or ray://HOST:10001 for Ray Client); default: "
        "start a local Ray instance with --jobs CPUs",
    )
    p.add_argument(
        "--max-ticks",
        type=int,
        default=None,
        help="tick limit per run (default: 100,000 in the flat world, 60,000 = 3,000 s in the "
        "twin)",
    )
    p.add_argument(
        "--layout",
        default=None,
        help="layout instead of the experiment's (default: large in the flat world, physical "
        "in the twin)",
    )
    p.add_argument(
        "--bricks-per-area",
        type=int,
        default=None,
        metavar="K",
        help="area size K (K slots per area, K bricks a colour) instead of the experiment's",
    )
    p.add_argument(
        "--out",
        default=None,
        metavar="DIR",
        help="results folder (default: out/experiments/<name>_<world>)",
    )
    p.add_argument(
        "--force",
        action="store_true",
        help="start afresh: drop the rows already in DIR/runs.csv (else they are kept and "
        "skipped, and a folder with other settings is refused)",
    )
    _add_recording(p)
    add_quiet(p)
    p.set_defaults(func=experiment_command)


def _add_recording(p: argparse.ArgumentParser) -> None:
    """--record DIR, --record-only and the recording options of ``pgswarm run``."""
    g = p.add_argument_group("recording (one MCAP per run, docs/telemetry.md)")
    g.add_argument(
        "--record",
        default=None,
        metavar="DIR",
        help="record each run to DIR/<treatment>_seed<seed>.mcap (the runs.csv row's "
        "'recording' names the file kept)",
    )
    g.add_argument(
        "--record-only",
        default=None,
        choices=("all", "failed"),
        help="with --record: keep every run's file, or only those of runs that did not "
        "complete (default: failed; a completed run's file is deleted when it ends)",
    )
    add_record_options(g)


def _recording(args: argparse.Namespace) -> Any:
    """The sweep's :class:`~pgswarm.experiments.recording.SweepRecording` (None without
    --record), checked; its folder absolute (worker processes and Ray tasks write there)."""
    from pathlib import Path

    if args.record is None:
        if args.record_only is not None:
            raise InputError("--record-only: needs --record DIR")
        return None
    from pgswarm.experiments.recording import SweepRecording
    from pgswarm.telemetry.recorder import RecordOptions

    record = SweepRecording(
        folder=Path(args.record).expanduser().resolve(),
        options=RecordOptions(
            image_rate=args.image_rate,
            image_format=args.record_images,
            depth=not args.no_record_depth,
            state_rate=args.state_rate,
        ),
        only=args.record_only or "failed",
    )
    record.check()
    return record


def experiment_command(args: argparse.Namespace) -> int:
    """Check the options, run the runs not yet stored, write summary and figure, print."""
    from pathlib import Path

    from pgswarm.commands._common import check_out_dir
    from pgswarm.exit_codes import EXIT_BAD_INPUT, EXIT_INTERRUPTED, EXIT_OK
    from pgswarm.experiments.specs import spec as make_spec

    if args.runs < 1:
        raise InputError(f"--runs: must be >= 1, got {args.runs}")
    if args.jobs < 1:
        raise InputError(f"--jobs: must be >= 1, got {args.jobs}")
    if args.address is not None and args.engine != "ray":
        raise InputError("--address: needs --engine ray")
    base_seed = check_seed(args.seed)
    record = _recording(args)
    agents = None if args.agents is None else [n for part in args.agents for n in part]
    spec = make_spec(
        args.name,
        args.world,
        agents,
        layout=args.layout,
        bricks_per_area=args.bricks_per_area,
        max_ticks=args.max_ticks,
    )
    from pgswarm.experiments.sweep import check_spec

    check_spec(spec)  # scenario, layout, sizes and events: refused now, not once per run
    out = Path(args.out or Path("out") / "experiments" / f"{spec.name}_{spec.world}")
    from pgswarm.experiments.report import OUTPUTS

    paths = check_out_dir(out, ["runs.csv", *OUTPUTS], force=True)

    from pgswarm.experiments.store import RunStore
    from pgswarm.experiments.sweep import jobs_for, run_seeds, sweep

    store = RunStore(out)
    store.open({**spec.config(), "base_seed": base_seed}, force=args.force)
    seeds = run_seeds(base_seed, args.runs)
    total = len(seeds) * len(spec.treatments)
    jobs = jobs_for(spec, seeds, store.done(), record)
    done_before = total - len(jobs)
    if not args.quiet:
        print(
            f"pgswarm experiment {spec.name} ({spec.world} world): {len(spec.treatments)} "
            f"treatment(s) x {args.runs} run(s); {done_before} already in {paths['runs.csv']}, "
            f"{len(jobs)} to run",
            file=sys.stderr,
        )
    bar, progress, on_row = _progress(args, spec, total, done_before)
    failed: list[dict[str, Any]] = []

    def row_done(row: dict[str, Any]) -> None:
        if row["outcome"] in ("refused", "error"):
            failed.append(row)
        on_row(row)

    interrupted = False
    start = time.perf_counter()
    try:
        sweep(
            jobs,
            store,
            workers=args.jobs,
            on_row=row_done,
            progress=progress,
            engine=args.engine,
            address=args.address,
        )
    except KeyboardInterrupt:
        interrupted = True
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - start

    from pgswarm.experiments.report import write_report

    report = write_report(out, spec, wall_s=wall)
    with quiet_stdout_on_broken_pipe():
        print(report.text)
        sys.stdout.flush()
    if interrupted:
        print(
            f"pgswarm experiment: interrupted; finished runs are in {paths['runs.csv']} "
            "(rerun the same command to resume)",
            file=sys.stderr,
        )
        return EXIT_INTERRUPTED
    if failed:
        first = failed[0]
        print(
            f"pgswarm experiment: {len(failed)} run(s) {first['outcome']}: {first['message']} "
            "(a rerun retries them)",
            file=sys.stderr,
        )
        return EXIT_BAD_INPUT
    return EXIT_OK


def _progress(
    args: argparse.Namespace, spec: Any, total: int, initial: int
) -> tuple[Any, Any, Any]:
    """(bar, per-tick progress callback, per-row callback): a tqdm bar over runs with ETA on
    a terminal (the running run's tick and bricks in its postfix), one line per run on other
    stderr streams, nothing with --quiet."""
    if args.quiet:
        return None, None, lambda row: None
    count = [initial]

    def line(row: dict[str, Any]) -> str:
        ticks = row.get("ticks")
        what = row["outcome"] if ticks in (None, "") else f"{row['outcome']} at tick {ticks}"
        return f"{row['treatment']} seed {row['seed']}: {what}"

    if not sys.stderr.isatty():

        def on_line(row: dict[str, Any]) -> None:
            count[0] += 1
            print(f"[{count[0]}/{total}] {line(row)}", file=sys.stderr, flush=True)

        return None, None, on_line
    from tqdm import tqdm

    bar = tqdm(
        total=total,
        initial=initial,
        unit="run",
        desc=spec.name,
        file=sys.stderr,
        dynamic_ncols=True,
    )

    def on_row(row: dict[str, Any]) -> None:
        bar.update(1)
        bar.set_postfix_str(line(row), refresh=True)

    def progress(info: Any) -> None:
        bar.set_postfix_str(
            f"tick {info.tick}/{info.max_ticks}, bricks {info.bricks_laid}/{info.bricks_goal}, "
            f"{info.agents} agents",
            refresh=False,
        )
        bar.refresh()

    return bar, (progress if args.jobs == 1 and args.engine == "local" else None), on_row
