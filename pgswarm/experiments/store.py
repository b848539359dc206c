"""The results store of a sweep: one folder, ``runs.csv`` with a row per finished run.

A row is appended (and flushed to disk) as each run ends, so an interrupted sweep (Ctrl-C,
kill) loses no finished run; a rerun reads the rows and skips every (treatment, seed) it
holds. ``experiment.json`` records what every row shares (experiment, world, scenario, layout,
bricks per area, tick limit): a rerun with other settings is refused rather than mixed in.
Rows whose run was ``refused`` (the runner rejected its options, e.g. churn in a world that
cannot add robots yet) or ended in an ``error`` are not finished: a rerun drops and retries
them.
"""

from __future__ import annotations

import csv
import json
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from pgswarm.errors import InputError

__all__ = ["COLUMNS", "RETRIED", "RunStore", "format_periods", "parse_periods"]

COLUMNS: tuple[str, ...] = (
    "experiment",
    "world",
    "treatment",
    "agents",
    "events",
    "run",
    "seed",
    "outcome",
    "completed",
    "world_goal",
    "agents_done",
    "ticks",
    "sim_s",
    "wall_s",
    "bricks",
    "bricks_per_min",
    "agents_final",
    "replans",
    "periods",
    "layout",
    "bricks_per_area",
    "max_ticks",
    "fidelity",
    "pgswarm_version",
    "message",
)
"""runs.csv's columns. bricks: deliveries (bricks put down at a destination, removals back
into the field included); bricks_per_min: bricks per simulated minute; periods: for churn runs,
``agents:deliveries:ticks`` of each period, ';'-separated; run: the run's index under the base
seed; seed: the run's own seed; message: why a run was refused or failed."""
RETRIED: tuple[str, ...] = ("refused", "error")
"""Outcomes a rerun retries (their rows are dropped first)."""


def format_periods(periods: Iterable[Mapping[str, int]]) -> str:
    """``agents:deliveries:ticks`` per period, ';'-separated (periods of 0 ticks left out)."""
    return ";".join(
        f"{p['agents']}:{p['deliveries']}:{p['end'] - p['start']}"
        for p in periods
        if p["end"] > p["start"]
    )


def parse_periods(text: str) -> list[tuple[int, int, int]]:
    """(agents, deliveries, ticks) of each period in a runs.csv ``periods`` cell."""
    out = []
    for part in (text or "").split(";"):
        if part:
            a, d, t = part.split(":")
            out.append((int(a), int(d), int(t)))
    return out


class RunStore:
    """The rows of one sweep folder (``folder/runs.csv``, ``folder/experiment.json``)."""

    def __init__(self, folder: str | Path):
        self.folder = Path(folder)
        self.path = self.folder / "runs.csv"
        self.config_path = self.folder / "experiment.json"

    def open(self, config: Mapping[str, Any], force: bool = False) -> None:
        """Start or resume the sweep described by ``config``.

        A folder without runs.csv (or with ``force``) starts afresh; one whose experiment.json
        agrees with ``config`` resumes (refused and failed rows are dropped for a retry).

        Raises:
            InputError: the folder is a file, or holds a sweep with other settings (naming
            them) and not ``force``.
        """
        if self.folder.exists() and not self.folder.is_dir():
            raise InputError(
                "--out: expected a folder (it gets runs.csv, summary.csv, "
                "figure.png); this is a file",
                self.folder,
            )
        self.folder.mkdir(parents=True, exist_ok=True)
        if force:
            self.path.unlink(missing_ok=True)
        if self.path.exists():
            old = self._config()
            diff = {k: (old.get(k), v) for k, v in config.items() if old.get(k) != v}
            if diff:
                said = ", ".join(f"{k} {a!r} there, {b!r} now" for k, (a, b) in diff.items())
                raise InputError(
                    f"--out: holds a sweep with other settings ({said}); give another --out, "
                    "or --force to start it afresh",
                    self.folder,
                )
            rows = self.rows()
            keep = [r for r in rows if r["outcome"] not in RETRIED]
            if len(keep) != len(rows):
                self._rewrite(keep)
        from pgswarm.results import atomic_write_text

        atomic_write_text(self.config_path, json.dumps(dict(config), indent=1) + "\n")

    def _config(self) -> dict[str, Any]:
        try:
            data = json.loads(self.config_path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return {}
        return data if isinstance(data, dict) else {}

    def rows(self) -> list[dict[str, str]]:
        """Every row of runs.csv (none when it does not exist), as strings by column."""
        if not self.path.exists():
            return []
        with self.path.open(newline="", encoding="utf-8") as f:
            reader = csv.DictReader(f)
            if reader.fieldnames is not None and list(reader.fieldnames) != list(COLUMNS):
                raise InputError(
                    f"runs.csv: columns {reader.fieldnames} are not this version's "
                    f"({', '.join(COLUMNS)}); use another --out or --force",
                    self.path,
                )
            return [dict(r) for r in reader if r.get("seed")]

    def done(self) -> set[tuple[str, int]]:
        """(treatment, seed) of every finished run."""
        return {
            (r["treatment"], int(r["seed"])) for r in self.rows() if r["outcome"] not in RETRIED
        }

    def append(self, row: Mapping[str, Any]) -> None:
        """Append one run's row and flush it to disk (the header first in a new file)."""
        new = not self.path.exists() or self.path.stat().st_size == 0
        with self.path.open("a", newline="", encoding="utf-8") as f:
            writer = csv.DictWriter(f, fieldnames=COLUMNS, extrasaction="raise")
            if new:
                writer.writeheader()
            writer.writerow({c: _cell(row.get(c)) for c in COLUMNS})
            f.flush()
            os.fsync(f.fileno())

    def _rewrite(self, rows: list[dict[str, str]]) -> None:
        from pgswarm.results import atomic_path

        with atomic_path(self.path) as tmp, tmp.open("w", newline="", encoding="utf-8") as f:
            writer = csv.DictWriter(f, fieldnames=COLUMNS)
            writer.writeheader()
            writer.writerows(rows)


def _cell(value: Any) -> str:
    """A CSV cell: '' for None, floats to 6 significant digits, the rest as str."""
    if value is None:
        return ""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)
