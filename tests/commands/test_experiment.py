"""`pgswarm experiment`: a small flat sweep end to end, resuming, Ctrl-C, and bad input."""

from __future__ import annotations

import csv
import statistics
from pathlib import Path
from typing import Any

import pytest
from PIL import Image

import pgswarm.experiments.sweep as sweep_mod
from pgswarm.cli import main
from pgswarm.experiments.store import COLUMNS
from pgswarm.experiments.sweep import run_seeds

SMALL = ["--layout", "physical", "--agents", "2", "3", "--runs", "2", "--quiet"]


def _csv(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as f:
        return list(csv.DictReader(f))


def test_a_small_sweep_writes_rows_summary_and_figure(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "exp"
    assert main(["experiment", "scalability", *SMALL, "--seed", "5", "--out", str(out)]) == 0
    rows = _csv(out / "runs.csv")
    assert list(rows[0]) == list(COLUMNS)
    seeds = run_seeds(5, 2)
    assert sorted((r["treatment"], int(r["seed"])) for r in rows) == sorted(
        (t, s) for t in ("2", "3") for s in seeds
    )
    assert all(r["outcome"] == "completed" and r["completed"] == "true" for r in rows)
    assert {r["experiment"] for r in rows} == {"scalability"} and rows[0]["world"] == "flat"
    # the summary is the rows' statistics
    summary = {r["group"]: r for r in _csv(out / "summary.csv")}
    for label in ("2", "3"):
        ticks = [float(r["ticks"]) for r in rows if r["treatment"] == label]
        assert float(summary[label]["mean"]) == pytest.approx(statistics.fmean(ticks), rel=1e-5)
        assert float(summary[label]["median"]) == pytest.approx(statistics.median(ticks))
        assert float(summary[label]["std"]) == pytest.approx(statistics.stdev(ticks), rel=1e-5)
        assert summary[label]["runs"] == "2" and summary[label]["completed"] == "2"
    assert Image.open(out / "figure.png").format == "PNG"
    assert (out / "figure.svg").is_file() and (out / "runs.parquet").is_file()
    text = capsys.readouterr().out
    assert "Scalability in the flat world" in text and "paper: section 4.1" in text


def test_a_rerun_resumes_and_does_nothing_more(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "exp"
    args = [
        "experiment",
        "adaptability",
        "--layout",
        "physical",
        "--agents",
        "2",
        "--runs",
        "1",
        "--out",
        str(out),
    ]
    assert main(args) == 0
    first = (out / "runs.csv").read_text()
    assert len(_csv(out / "runs.csv")) == 3  # steps 2, 3, 4
    calls: list[Any] = []
    monkeypatch.setattr(sweep_mod, "run_job", lambda *a, **k: calls.append(a))
    capsys.readouterr()
    assert main(args) == 0
    assert calls == [] and (out / "runs.csv").read_text() == first  # no duplicate rows
    assert "3 already in" in capsys.readouterr().err
    # other settings in the same folder are refused, --force starts afresh
    assert main([*args, "--max-ticks", "5000"]) == 1
    assert "other settings (max_ticks 100000 there, 5000 now)" in capsys.readouterr().err


def test_ctrl_c_keeps_finished_rows_and_a_rerun_finishes(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    out = tmp_path / "exp"
    real = sweep_mod.run_job
    calls = []

    def interrupted_third(job: Any, progress: Any = None) -> dict[str, Any]:
        calls.append(job.key)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return real(job, progress)

    monkeypatch.setattr(sweep_mod, "run_job", interrupted_third)
    args = ["experiment", "scalability", *SMALL, "--out", str(out)]
    assert main(args) == 130
    assert len(_csv(out / "runs.csv")) == 2
    assert "rerun the same command to resume" in capsys.readouterr().err
    monkeypatch.setattr(sweep_mod, "run_job", real)
    assert main(args) == 0
    keys = [(r["treatment"], r["seed"]) for r in _csv(out / "runs.csv")]
    assert len(keys) == 4 and len(set(keys)) == 4


def test_two_jobs_give_the_rows_of_one(tmp_path: Path) -> None:
    args = ["experiment", "scalability", *SMALL]
    assert main([*args, "--out", str(tmp_path / "a")]) == 0
    assert main([*args, "--jobs", "2", "--out", str(tmp_path / "b")]) == 0
    keep = ("treatment", "seed", "outcome", "ticks", "bricks", "replans")

    def rows(d: str) -> list[tuple[str, ...]]:
        return sorted(tuple(r[k] for k in keep) for r in _csv(tmp_path / d / "runs.csv"))

    assert rows("a") == rows("b")


def test_refused_runs_are_rows_and_exit_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import pgswarm.runner
    from pgswarm.errors import ConfigError

    def refuse(opts: Any, progress: Any = None) -> Any:
        raise ConfigError("the twin world cannot add agents during a run", key="--events")

    monkeypatch.setattr(pgswarm.runner, "run", refuse)
    out = tmp_path / "exp"
    code = main(
        [
            "experiment",
            "robustness",
            "--layout",
            "physical",
            "--agents",
            "1",
            "2",
            "3",
            "--runs",
            "1",
            "--quiet",
            "--out",
            str(out),
        ]
    )
    assert code == 1
    (row,) = _csv(out / "runs.csv")
    assert row["outcome"] == "refused" and "cannot add agents" in row["message"]
    assert "1 run(s) refused" in capsys.readouterr().err
    assert (out / "summary.csv").exists() and (out / "figure.png").exists()


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (
            ["speed"],
            "invalid choice: 'speed' (choose from 'scalability', 'robustness', 'adaptability')",
        ),
        (["scalability", "--world", "mars"], "invalid choice: 'mars' (choose from 'flat', 'twin')"),
        (["scalability", "--agents", "4,x"], "expected integers like 4,8,16"),
    ],
)
def test_usage_errors_exit_2_with_the_choices(
    args: list[str], message: str, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as info:
        main(["experiment", *args])
    assert info.value.code == 2
    assert message in capsys.readouterr().err


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--runs", "0"], "--runs: must be >= 1"),
        (["--jobs", "0"], "--jobs: must be >= 1"),
        (["--seed", "-1"], "--seed: must be an integer in 0..4294967295"),
        (["--layout", "tiny"], "layouts: 'large', 'physical'"),
        (["--agents", "0"], "agent counts must be >= 1"),
        (["--address", "auto"], "--address: needs --engine ray"),
    ],
)
def test_bad_values_exit_1(
    args: list[str], message: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["experiment", "scalability", "--out", str(tmp_path / "e"), *args]) == 1
    assert message in capsys.readouterr().err
    assert not (tmp_path / "e" / "runs.csv").exists()


def test_help_names_the_experiments_and_the_paper(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["experiment", "--help"])
    out = capsys.readouterr().out
    for word in (
        "scalability",
        "robustness",
        "adaptability",
        "--runs",
        "--jobs",
        "--engine",
        "--address",
        "23,537",
        "0.53",
        "runs.csv",
        "runs.parquet",
    ):
        assert word in out
