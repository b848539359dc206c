"""`pgswarm inspect`: a recorded run summarised as text, JSON and a plot; bad files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pgswarm.cli import main


@pytest.fixture(scope="module")
def recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("inspect")
    path = folder / "run.mcap"
    code = main(
        [
            "run",
            "brick_layering",
            "--layout",
            "physical",
            "--agents",
            "3",
            "--seed",
            "1",
            "--record",
            str(path),
            "--json",
            str(folder / "run.json"),
            "--quiet",
        ]
    )
    assert code == 0
    return path


def test_text_summary(recording: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["inspect", str(recording)]) == 0
    out = capsys.readouterr().out
    assert "world flat, agents 3, seed 1" in out
    assert "state: finished, complete, outcome completed" in out
    for topic in ("/swarm/deliveries", "/swarm/agents", "/truth/poses", "/scene"):
        assert topic in out


def test_json_summary_and_plot(
    recording: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    result = json.loads((recording.parent / "run.json").read_text())
    png = tmp_path / "p.png"
    assert main(["inspect", str(recording), "--json", "--plot", str(png)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["topics"]["/swarm/deliveries"]["count"] == result["deliveries_total"]
    assert data["run"]["options"]["agents"] == 3 and data["run_end"]["outcome"] == "completed"
    assert data["duration"] == pytest.approx(result["ticks"] * result["dt"])
    assert png.stat().st_size > 10_000


def test_not_an_mcap_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "x.mcap"
    bad.write_text("hello")
    assert main(["inspect", str(bad)]) == 1
    assert "not an MCAP file" in capsys.readouterr().err
    assert main(["inspect", str(tmp_path / "missing.mcap")]) == 1
