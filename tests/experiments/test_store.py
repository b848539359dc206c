"""runs.csv: rows appended as runs end, resumable, refusing a folder with other settings."""

from __future__ import annotations

from pathlib import Path

import pytest

from pgswarm.errors import InputError
from pgswarm.experiments.store import (
    COLUMNS,
    LEGACY_COLUMNS,
    RunStore,
    format_periods,
    parse_periods,
)

CONFIG = {"experiment": "scalability", "world": "flat", "max_ticks": 100}


def _row(treatment: str, seed: int, outcome: str = "completed") -> dict[str, object]:
    return {
        "experiment": "scalability",
        "world": "flat",
        "treatment": treatment,
        "seed": seed,
        "outcome": outcome,
        "completed": outcome == "completed",
        "ticks": 10,
        "sim_s": 2.0,
    }


def test_rows_are_appended_and_read_back(tmp_path: Path) -> None:
    store = RunStore(tmp_path / "exp")
    store.open(CONFIG)
    store.append(_row("4", 1))
    store.append(_row("8", 1, "tick_limit"))
    text = store.path.read_text().splitlines()
    assert text[0] == ",".join(COLUMNS) and len(text) == 3
    rows = store.rows()
    assert [r["treatment"] for r in rows] == ["4", "8"]
    assert rows[0]["completed"] == "true" and rows[1]["completed"] == "false"
    assert rows[0]["sim_s"] == "2" and rows[0]["message"] == ""
    assert store.done() == {("4", 1), ("8", 1)}


def test_resume_keeps_rows_and_retries_refused_ones(tmp_path: Path) -> None:
    store = RunStore(tmp_path)
    store.open(CONFIG)
    store.append(_row("4", 1))
    store.append(_row("4", 2, "refused"))
    again = RunStore(tmp_path)
    again.open(CONFIG)
    assert [(r["seed"], r["outcome"]) for r in again.rows()] == [("1", "completed")]
    assert again.done() == {("4", 1)}


def test_other_settings_are_refused_and_force_starts_afresh(tmp_path: Path) -> None:
    store = RunStore(tmp_path)
    store.open(CONFIG)
    store.append(_row("4", 1))
    with pytest.raises(InputError, match=r"other settings \(max_ticks 100 there, 200 now\)"):
        RunStore(tmp_path).open({**CONFIG, "max_ticks": 200})
    fresh = RunStore(tmp_path)
    fresh.open({**CONFIG, "max_ticks": 200}, force=True)
    assert fresh.rows() == []


def test_a_sweep_from_before_the_recording_column_resumes(tmp_path: Path) -> None:
    """A runs.csv without ``recording`` is read (the column empty) and rewritten with it."""
    import csv

    RunStore(tmp_path).open(CONFIG)  # experiment.json
    with (tmp_path / "runs.csv").open("w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=LEGACY_COLUMNS, extrasaction="ignore")
        writer.writeheader()
        writer.writerow({k: str(v) for k, v in _row("4", 1).items()})
        writer.writerow({k: str(v) for k, v in _row("8", 1, "error").items()})
    store = RunStore(tmp_path)
    store.open(CONFIG)
    assert store.path.read_text().splitlines()[0] == ",".join(COLUMNS)
    assert [(r["treatment"], r["recording"]) for r in store.rows()] == [("4", "")]
    store.append({**_row("8", 1), "recording": "/r/8_seed1.mcap"})
    assert [r["recording"] for r in RunStore(tmp_path).rows()] == ["", "/r/8_seed1.mcap"]
    (tmp_path / "runs.csv").write_text("seed,other\n1,2\n")
    with pytest.raises(InputError, match="not this version's"):
        RunStore(tmp_path).rows()


def test_a_file_is_not_a_folder(tmp_path: Path) -> None:
    f = tmp_path / "x"
    f.write_text("")
    with pytest.raises(InputError, match="expected a folder"):
        RunStore(f).open(CONFIG)


def test_periods_round_trip() -> None:
    periods = [
        {"start": 0, "end": 500, "agents": 16, "deliveries": 30},
        {"start": 500, "end": 500, "agents": 8, "deliveries": 0},  # empty: left out
        {"start": 500, "end": 740, "agents": 8, "deliveries": 7},
    ]
    text = format_periods(periods)
    assert text == "16:30:500;8:7:240"
    assert parse_periods(text) == [(16, 30, 500), (8, 7, 240)]
    assert parse_periods("") == []


def test_parquet_holds_every_row_typed_with_the_folder_settings(tmp_path: Path) -> None:
    import pyarrow.parquet as pq

    from pgswarm.experiments.store import PARQUET_EXTRA, read_parquet_rows

    store = RunStore(tmp_path / "exp")
    store.open({**CONFIG, "scenario": "brick_layering", "base_seed": 7})
    store.append({**_row("4", 11), "agents": 4, "wall_s": 0.25, "pgswarm_version": "0.1.0"})
    store.append({**_row("8", 12, "tick_limit"), "agents": 8, "world_goal": False})
    path = store.write_parquet()
    assert path == tmp_path / "exp" / "runs.parquet"
    table = pq.read_table(path)
    assert table.column_names == [*COLUMNS, *PARQUET_EXTRA]
    assert str(table.schema.field("seed").type) == "int64"
    assert str(table.schema.field("completed").type) == "bool"
    assert str(table.schema.field("wall_s").type) == "double"
    rows = read_parquet_rows(path)
    assert [(r["treatment"], r["seed"], r["agents"], r["completed"]) for r in rows] == [
        ("4", 11, 4, True),
        ("8", 12, 8, False),
    ]
    assert rows[0]["wall_s"] == 0.25 and rows[1]["wall_s"] is None
    assert rows[1]["world_goal"] is False and rows[0]["world_goal"] is None
    assert rows[0]["base_seed"] == 7 and rows[1]["scenario"] == "brick_layering"
    assert rows[0]["pgswarm_version"] == "0.1.0" and rows[0]["message"] is None
    assert b"experiment" in table.schema.metadata


def test_code_version_starts_with_the_package_version() -> None:
    from pgswarm import __version__
    from pgswarm.experiments.store import code_version

    version = code_version()
    assert version == __version__ or version.startswith(f"{__version__}+git.")
