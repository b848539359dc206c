"""Recording a sweep: one MCAP per run, only the failed runs' files kept (or all), each
readable, named in runs.csv and runs.parquet, with worker processes and on resume."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from pgswarm.cli import main
from pgswarm.errors import ConfigError
from pgswarm.experiments.recording import SweepRecording
from pgswarm.experiments.store import read_parquet_rows
from pgswarm.telemetry.reader import Scan, read_messages
from pgswarm.telemetry.recorder import RecordOptions

# 2 and 3 agents on the physical layout finish in ~330-480 ticks: at 400 some runs hit the
# tick limit (not completed) and some complete (asserted below, not assumed).
SWEEP = [
    "experiment",
    "scalability",
    "--layout",
    "physical",
    "--agents",
    "2",
    "3",
    "--runs",
    "2",
    "--max-ticks",
    "400",
    "--quiet",
]


def _rows(out: Path) -> list[dict[str, str]]:
    with (out / "runs.csv").open(newline="") as f:
        return list(csv.DictReader(f))


def _end(path: Path) -> tuple[dict[str, str], dict[str, str], set[str]]:
    """(pgswarm.run metadata, pgswarm.run_end metadata, topics) of a whole recording."""
    info = Scan()
    topics = {r.topic for r in read_messages(path, scan_info=info)}
    assert not info.truncated, f"{path} is torn: {info.error}"
    return info.metadata["pgswarm.run"], info.metadata["pgswarm.run_end"], topics


def test_file_names_and_what_is_kept() -> None:
    rec = SweepRecording(Path("/tmp/rec"), RecordOptions())
    assert rec.path_for("4", 17) == Path("/tmp/rec/4_seed17.mcap")
    assert (
        rec.path_for("churn:500:4-64:x2 from 16", 3).name == "churn-500-4-64-x2-from-16_seed3.mcap"
    )
    assert rec.path_for("n4 step2", 3).name == "n4-step2_seed3.mcap"
    assert rec.keeps("tick_limit") and rec.keeps("error") and not rec.keeps("completed")
    everything = SweepRecording(Path("/tmp/rec"), RecordOptions(), only="all")
    assert everything.keeps("completed") and everything.keeps("tick_limit")


def test_bad_recording_options_are_refused(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="valid: 'all', 'failed'"):
        SweepRecording(tmp_path, RecordOptions(), only="some").check()
    with pytest.raises(ConfigError, match="--image-rate"):
        SweepRecording(tmp_path, RecordOptions(image_rate=-1.0)).check()
    (tmp_path / "f").write_text("x")
    with pytest.raises(ConfigError, match="is a file"):
        SweepRecording(tmp_path / "f", RecordOptions()).check()
    assert main([*SWEEP, "--out", str(tmp_path / "o"), "--record-only", "all"]) == 1


def test_only_the_failed_runs_keep_their_recordings(tmp_path: Path) -> None:
    out, rec = tmp_path / "exp", tmp_path / "rec"
    assert main([*SWEEP, "--out", str(out), "--record", str(rec)]) == 0
    rows = _rows(out)
    failed = [r for r in rows if r["completed"] == "false"]
    completed = [r for r in rows if r["completed"] == "true"]
    assert failed and completed, "the sweep must have both outcomes to test anything"
    assert {r["outcome"] for r in failed} == {"tick_limit"}
    assert all(r["recording"] == "" for r in completed)
    kept = sorted(rec.iterdir())
    assert kept == sorted(Path(r["recording"]) for r in failed)
    for r in failed:
        path = Path(r["recording"])
        assert path.name == f"{r['treatment']}_seed{r['seed']}.mcap"
        run, end, topics = _end(path)
        assert json.loads(run["treatment"]) == r["treatment"]
        assert json.loads(run["options"])["seed"] == int(r["seed"])
        assert json.loads(end["outcome"]) == "tick_limit"
        assert json.loads(end["ticks"]) == int(r["ticks"]) == 400
        assert {"/swarm/events", "/swarm/agents", "/truth/poses"} <= topics
    parquet = {
        (p["treatment"], p["seed"]): p["recording"] for p in read_parquet_rows(out / "runs.parquet")
    }
    assert parquet == {(r["treatment"], int(r["seed"])): r["recording"] or None for r in rows}
    # resuming runs nothing and leaves the files as they are
    before = {p: p.stat().st_mtime_ns for p in kept}
    assert main([*SWEEP, "--out", str(out), "--record", str(rec)]) == 0
    assert _rows(out) == rows
    assert {p: p.stat().st_mtime_ns for p in sorted(rec.iterdir())} == before


def test_all_recordings_are_kept_with_worker_processes(tmp_path: Path) -> None:
    out, rec = tmp_path / "exp", tmp_path / "rec"
    args = [*SWEEP, "--out", str(out), "--record", str(rec), "--record-only", "all"]
    assert main([*args, "--jobs", "2"]) == 0
    rows = _rows(out)
    assert len(rows) == 4 and len({r["completed"] for r in rows}) == 2
    assert sorted(rec.iterdir()) == sorted(Path(r["recording"]) for r in rows)
    for r in rows:
        _, end, _ = _end(Path(r["recording"]))
        assert json.loads(end["outcome"]) == r["outcome"]
        assert json.loads(end["deliveries"]) == int(r["bricks"])
