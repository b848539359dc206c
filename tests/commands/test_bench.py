"""``pgswarm bench grasp``: report text, JSON file, input errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pgswarm.cli import main


def test_grasp_bench_prints_and_writes_json(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "grasp.json"
    code = main(
        ["bench", "grasp", "--trials", "2", "--seed", "7", "--json", str(out), "--no-progress"]
    )
    text = capsys.readouterr().out
    assert code == 0
    assert "success criteria" in text and "95% Wilson interval" in text
    assert "failure mode" in text and "median time" in text
    data = json.loads(out.read_text())
    assert data["trials"] == 2 and data["seed"] == 7 and data["perception"] == "oracle"
    assert data["successes"] + sum(data["failures"].values()) == 2
    assert f"({data['successes']}/2;" in text
    assert len(data["outcomes"]) == 2


def test_camera_perception_names_missing_weights(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from pgswarm.perception.detector import model

    monkeypatch.setattr(model, "SHIPPED_WEIGHTS", tmp_path / "gone.pt")
    code = main(["bench", "grasp", "--trials", "1", "--perception", "camera", "--no-progress"])
    assert code == 1
    err = capsys.readouterr().err
    assert "detector weights" in err and "gone.pt" in err


def test_bad_input(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "grasp", "--trials", "0"]) == 1
    assert "--trials" in capsys.readouterr().err
    (tmp_path / "file").write_text("x")
    under_a_file = tmp_path / "file" / "out.json"
    assert main(["bench", "grasp", "--trials", "1", "--json", str(under_a_file)]) == 1
    assert "is not a folder" in capsys.readouterr().err
    assert main(["bench", "grasp", "--trials", "1", "--json", str(tmp_path)]) == 1
    assert "is a folder" in capsys.readouterr().err
    assert main(["bench", "grasp", "--seed", "-1"]) == 1
    assert "0..4294967295" in capsys.readouterr().err
    assert main(["bench", "grasp", "--oracle-noise", "-1", "0"]) == 1
    assert "--oracle-noise" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        main(["bench", "walk"])
