"""``pgswarm detector``: the dataset -> train -> eval chain on a tiny budget, and bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pgswarm.cli import main
from pgswarm.perception.detector import BrickDetector


def test_dataset_train_eval_chain(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    train, held, weights, report = (tmp_path / n for n in ("t.npz", "h.npz", "w.pt", "r.json"))
    assert main(["detector", "dataset", "--count", "6", "--seed", "1", "--out", str(train)]) == 0
    assert main(["detector", "dataset", "--count", "3", "--seed", "2", "--out", str(held)]) == 0
    args = ["detector", "train", "--data", str(train), "--epochs", "1", "--width", "8"]
    assert main([*args, "--out", str(weights), "--quiet"]) == 0
    assert BrickDetector.load(weights).metadata["seed"] == 0
    args = ["detector", "eval", "--data", str(held), "--weights", str(weights)]
    assert main([*args, "--json", str(report)]) == 0
    result = json.loads(report.read_text())
    assert set(result["ap50"]) == {"red", "yellow", "green", "white"}
    assert result["images"] == 3
    assert "mAP@0.5" in capsys.readouterr().out


def test_bad_input_names_the_problem(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["detector", "dataset", "--size", "100x75", "--out", str(tmp_path / "x.npz")])
    assert "multiples of 16" in capsys.readouterr().err
    assert (
        main(
            [
                "detector",
                "eval",
                "--data",
                str(tmp_path / "none.npz"),
                "--weights",
                str(tmp_path / "w.pt"),
            ]
        )
        == 1
    )
    assert "not found" in capsys.readouterr().err


def test_a_bad_weights_file_is_one_line_exit_1(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from pgswarm.cli import main

    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"\x00garbage")
    code = main(["detector", "eval", "--data", str(bad), "--weights", str(bad)])
    assert code == 1
    err = capsys.readouterr().err
    assert "--weights: not brick detector weights" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert main(["detector", "eval", "--data", str(bad), "--weights", str(tmp_path / "no.pt")]) == 1
    assert "detector weights not found" in capsys.readouterr().err


def test_train_refuses_the_shipped_weights_without_force(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from pgswarm.cli import main
    from pgswarm.perception.detector.shipped import SHIPPED_WEIGHTS

    code = main(
        ["detector", "train", "--data", str(tmp_path / "d.npz"), "--out", str(SHIPPED_WEIGHTS)]
    )
    assert code == 1
    assert "shipped weights; pass --force" in capsys.readouterr().err
