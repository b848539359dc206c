"""Recording a sweep's runs: one MCAP per run, kept for every run or only for the failed ones.

A sweep of thousands of runs cannot keep every recording, so :class:`SweepRecording` says
where each run's file goes (``FOLDER/<treatment>_seed<seed>.mcap``, :meth:`SweepRecording.path_for`)
and which files stay: ``only='all'`` keeps every run's, ``only='failed'`` (the default) only
those of runs that did not complete (outcome other than 'completed': the tick limit, goal not
held, a replanning storm, no agents left, or an error); a completed run's file is deleted as
soon as its run ends. :func:`run_recorded` runs one run with its
:class:`~pgswarm.telemetry.recorder.Recorder` (the same recorder as ``pgswarm run --record``,
in the process that runs the run, so worker processes and Ray tasks each record their own).

A run interrupted (Ctrl-C, a killed worker) leaves its file behind without a row in runs.csv;
the rerun that resumes the sweep runs it again and overwrites the file. A run the runner
refuses (a ConfigError while building it) writes no file.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pgswarm.errors import ConfigError, choices

if TYPE_CHECKING:
    from pgswarm.runner import ProgressInfo, RunOptions, RunResult
    from pgswarm.telemetry.recorder import RecordOptions

__all__ = ["RECORD_ONLY", "SweepRecording", "run_recorded"]

RECORD_ONLY: tuple[str, ...] = ("all", "failed")
"""Which runs' recordings a sweep keeps: every run's, or only those that did not complete."""

_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


@dataclass(frozen=True)
class SweepRecording:
    """Where a sweep's recordings go and which stay.

    folder: the folder of the files (made when the first run records); only: one of
    :data:`RECORD_ONLY`; options: what each recording holds (images, rates: as ``pgswarm run
    --record``). Picklable, so a job carries it to a worker process or a Ray task.
    """

    folder: Path
    options: RecordOptions
    only: str = "failed"

    def check(self) -> None:
        """Raises ConfigError naming the option and its valid values."""
        if self.only not in RECORD_ONLY:
            raise ConfigError(
                f"unknown choice '{self.only}'; valid: {choices(RECORD_ONLY)}", key="--record-only"
            )
        if self.folder.exists() and not self.folder.is_dir():
            raise ConfigError(f"expected a folder, {self.folder} is a file", key="--record")
        self.options.check()

    def path_for(self, treatment: str, seed: int) -> Path:
        """``folder/<treatment>_seed<seed>.mcap``; characters of the treatment label other than
        letters, digits, '.', '_' and '-' become '-' (e.g. robustness's
        ``churn:500:4-64:x2 from 16`` is ``churn-500-4-64-x2-from-16``)."""
        name = _UNSAFE.sub("-", treatment).strip("-") or "run"
        return self.folder / f"{name}_seed{seed}.mcap"

    def keeps(self, outcome: str) -> bool:
        """Whether a run that ended as ``outcome`` keeps its file."""
        return self.only == "all" or outcome != "completed"


def run_recorded(
    opts: RunOptions,
    path: Path,
    options: RecordOptions,
    meta: Mapping[str, Any] | None = None,
    progress: Callable[[ProgressInfo], None] | None = None,
) -> RunResult:
    """:func:`pgswarm.runner.run` with the run recorded to ``path`` (overwritten; its folder is
    made). meta: extra information for the file's ``pgswarm.run`` metadata (e.g. the sweep's
    experiment, treatment and run index). The file is finished with the run's outcome; after
    an exception in the loop it is finished with ``complete: false`` and the exception goes on.

    Raises:
        ConfigError: the runner refused the options (no file is written).
    """
    from pgswarm.runner import build, loop, summarise
    from pgswarm.telemetry.session import TelemetryRequest, TelemetrySession

    built = build(opts)
    session = TelemetrySession(
        built, TelemetryRequest(record=path, options=options), dict(meta or {})
    )
    try:
        outcome, ticks = loop(built, progress)
        result = summarise(built, outcome, ticks)
    except BaseException as exc:
        session.abort(type(exc).__name__)
        raise
    session.close(outcome, ticks, deliveries=result.deliveries_total)
    return result
