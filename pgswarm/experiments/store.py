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
import functools
import json
import os
import subprocess
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

from pgswarm.errors import InputError

__all__ = [
    "COLUMNS",
    "LEGACY_COLUMNS",
    "PARQUET_TYPES",
    "RETRIED",
    "RunStore",
    "code_version",
    "format_periods",
    "parse_periods",
    "read_parquet_rows",
    "write_parquet",
]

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
    "recording",
    "message",
)
"""runs.csv's columns. bricks: deliveries (bricks put down at a destination, removals back
into the field included); bricks_per_min: bricks per simulated minute; periods: for churn runs,
``agents:deliveries:ticks`` of each period, ';'-separated; run: the run's index under the base
seed; seed: the run's own seed; pgswarm_version: the code that ran it (:func:`code_version`);
recording: the run's MCAP file when the sweep recorded it and kept it (``--record``,
``--record-only``), else empty; message: why a run was refused or failed."""
LEGACY_COLUMNS: tuple[str, ...] = tuple(c for c in COLUMNS if c != "recording")
"""runs.csv's columns before ``recording``: such a file is read (the column empty) and rewritten
with :data:`COLUMNS` when its sweep resumes."""
RETRIED: tuple[str, ...] = ("refused", "error")
"""Outcomes a rerun retries (their rows are dropped first)."""


PARQUET_TYPES: dict[str, str] = {
    "agents": "int64",
    "run": "int64",
    "seed": "int64",
    "ticks": "int64",
    "bricks": "int64",
    "agents_final": "int64",
    "replans": "int64",
    "bricks_per_area": "int64",
    "max_ticks": "int64",
    "base_seed": "int64",
    "sim_s": "float64",
    "wall_s": "float64",
    "bricks_per_min": "float64",
    "completed": "bool",
    "world_goal": "bool",
    "agents_done": "bool",
}
"""runs.parquet's typed columns (the others are strings; an empty CSV cell is null)."""
PARQUET_EXTRA: tuple[str, ...] = ("scenario", "base_seed")
"""Columns runs.parquet adds from experiment.json (what every row of the folder shares)."""


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """``pgswarm.__version__``, plus ``+git.<git describe --always --dirty>`` of the source
    tree when it is a git checkout (e.g. ``0.1.0+git.8137228-dirty``); once per process."""
    from pgswarm import __version__

    try:
        described = subprocess.run(
            ["git", "describe", "--always", "--dirty", "--tags"],
            cwd=Path(__file__).resolve().parent,
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        described = ""
    return f"{__version__}+git.{described}" if described else __version__


def _typed(column: str, text: str | None) -> Any:
    """A runs.csv cell as its runs.parquet value (None for an empty cell)."""
    if text is None or text == "":
        return None
    kind = PARQUET_TYPES.get(column)
    if kind == "int64":
        return int(float(text))
    if kind == "float64":
        return float(text)
    if kind == "bool":
        return text.lower() == "true"
    return text


def write_parquet(
    path: str | Path, rows: Iterable[Mapping[str, str]], config: Mapping[str, Any]
) -> Path:
    """``runs.parquet`` (atomically) from runs.csv rows: every column of :data:`COLUMNS`
    typed as :data:`PARQUET_TYPES` says, plus :data:`PARQUET_EXTRA` from ``config`` (the
    folder's experiment.json). pandas (``read_parquet``), polars and pyarrow open it directly.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    from pgswarm.results import atomic_path

    rows = list(rows)
    names = [*COLUMNS, *PARQUET_EXTRA]
    arrays = []
    for name in names:
        if name in PARQUET_EXTRA:
            value = config.get(name)
            cells = [None if value is None else str(value) for _ in rows]
        else:
            cells = [r.get(name) for r in rows]
        values = [_typed(name, c) for c in cells]
        kind = PARQUET_TYPES.get(name, "string")
        arrow = {"int64": pa.int64, "float64": pa.float64, "bool": pa.bool_}.get(kind, pa.string)
        arrays.append(pa.array(values, type=arrow()))
    table = pa.Table.from_arrays(arrays, names=names)
    table = table.replace_schema_metadata(
        {"pgswarm": code_version(), "experiment": json.dumps(dict(config), sort_keys=True)}
    )
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp)
    return Path(path)


def read_parquet_rows(path: str | Path) -> list[dict[str, Any]]:
    """runs.parquet's rows as dicts of typed values (None for nulls)."""
    import pyarrow.parquet as pq

    return pq.read_table(path).to_pylist()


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
            if len(keep) != len(rows) or self._header() != list(COLUMNS):
                self._rewrite(keep)
        from pgswarm.results import atomic_write_text

        atomic_write_text(self.config_path, json.dumps(dict(config), indent=1) + "\n")

    def _config(self) -> dict[str, Any]:
        try:
            data = json.loads(self.config_path.read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return {}
        return data if isinstance(data, dict) else {}

    def config(self) -> dict[str, Any]:
        """What experiment.json records (empty when there is none)."""
        return self._config()

    def write_parquet(self) -> Path:
        """``runs.parquet`` beside runs.csv, from its rows (rewritten each time)."""
        return write_parquet(self.folder / "runs.parquet", self.rows(), self._config())

    def rows(self) -> list[dict[str, str]]:
        """Every row of runs.csv (none when it does not exist), as strings by column."""
        if not self.path.exists():
            return []
        with self.path.open(newline="", encoding="utf-8") as f:
            reader = csv.DictReader(f)
            names = None if reader.fieldnames is None else list(reader.fieldnames)
            if names is not None and names not in (list(COLUMNS), list(LEGACY_COLUMNS)):
                raise InputError(
                    f"runs.csv: columns {reader.fieldnames} are not this version's "
                    f"({', '.join(COLUMNS)}); use another --out or --force",
                    self.path,
                )
            return [{c: r.get(c) or "" for c in COLUMNS} for r in reader if r.get("seed")]

    def _header(self) -> list[str]:
        """runs.csv's columns as its first line names them ([] for an empty file)."""
        with self.path.open(newline="", encoding="utf-8") as f:
            return next(csv.reader(f), [])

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
