"""`pgswarm report DIR`: one sweep folder or a folder of them, and what is not a sweep."""

from __future__ import annotations

from pathlib import Path

import pytest

from pgswarm.cli import main
from pgswarm.experiments.report import OUTPUTS

SMALL = ["--layout", "physical", "--agents", "2", "3", "--runs", "2", "--quiet"]


def test_report_of_a_sweep_and_of_its_parent(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "sweeps" / "scal"
    assert main(["experiment", "scalability", *SMALL, "--out", str(out)]) == 0
    written = capsys.readouterr().out
    for name in OUTPUTS:
        (out / name).unlink()  # the report rewrites every one of them from runs.csv
    assert main(["report", str(out)]) == 0
    text = capsys.readouterr().out
    assert all((out / name).is_file() for name in OUTPUTS)
    assert "95% CI of the mean" in text and "Welch two-tailed t-tests" in text
    assert "steps(4) / steps(64)" in text and "paper 6.461" in text
    # the experiment printed the same report (without the report's wall time)
    assert text.splitlines()[:8] == written.splitlines()[:8]
    assert main(["report", str(tmp_path / "sweeps")]) == 0
    assert "Scalability in the flat world" in capsys.readouterr().out


def test_a_folder_without_sweeps_exits_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["report", str(tmp_path)]) == 1
    assert "no runs.csv" in capsys.readouterr().err
    assert main(["report", str(tmp_path / "missing")]) == 1
