"""``pgswarm detector``: the dataset -> train -> eval chain on a tiny budget, and bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pgswarm.cli import main
from pgswarm.perception.detector import BrickDetector


def test_dataset_train_eval_chain(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The scenario positional as a name, a folder and a scenario.yaml; ``--out DIR`` gets
    DIR/dataset.npz and DIR/brick_detector.pt; ``--data`` takes the folder or the file."""
    from pgswarm.perception.detector.dataset import DetectionSet
    from pgswarm.scenario import load_scenario

    folder = load_scenario("brick_layering").directory
    train, held, one, model, report = (
        tmp_path / n for n in ("train", "held", "one", "model", "r.json")
    )
    dataset = ["detector", "dataset", "--quiet"]
    assert (
        main([*dataset, "brick_layering", "--count", "6", "--seed", "1", "--out", str(train)]) == 0
    )
    assert main([*dataset, str(folder), "--count", "3", "--seed", "2", "--out", str(held)]) == 0
    yaml_path = str(folder / "scenario.yaml")
    assert (
        main([*dataset, yaml_path, "--layout", "physical", "--count", "1", "--out", str(one)]) == 0
    )
    for d in (train, held, one):
        assert [p.name for p in d.iterdir()] == ["dataset.npz"]
    assert DetectionSet.load(one / "dataset.npz").meta["scenario"] == "brick_layering"
    args = ["detector", "train", "--data", str(train), "--epochs", "1", "--width", "8"]
    assert main([*args, "--out", str(model), "--quiet"]) == 0
    weights = model / "brick_detector.pt"
    assert BrickDetector.load(weights).metadata["seed"] == 0
    args = ["detector", "eval", "--data", str(held / "dataset.npz"), "--weights", str(weights)]
    assert main([*args, "--json", str(report)]) == 0
    result = json.loads(report.read_text())
    assert set(result["ap50"]) == {"red", "yellow", "green", "white"}
    assert result["images"] == 3
    assert "mAP@0.5" in capsys.readouterr().out
    # An earlier dataset is kept unless --force.
    assert main([*dataset, "--count", "1", "--out", str(one)]) == 1
    assert "file exists; pass --force" in capsys.readouterr().err


def test_dataset_out_is_a_folder_and_scenario_a_positional(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from pgswarm.cli import build_parser

    parser = build_parser(["detector"])
    assert parser.parse_args(["detector", "dataset"]).scenario == "brick_layering"
    assert parser.parse_args(["detector", "dataset", "two_walls"]).scenario == "two_walls"
    parsed = parser.parse_args(["detector", "dataset", "--scenario", "two_walls"])
    assert parsed.scenario_option == "two_walls"
    assert main(["detector", "dataset", "--out", str(tmp_path / "train.npz")]) == 1
    assert "--out: expected a folder, not a file name" in capsys.readouterr().err
    assert main(["detector", "dataset", "no_such_scenario", "--out", str(tmp_path)]) == 1
    assert "unknown scenario 'no_such_scenario'" in capsys.readouterr().err
    assert not list(tmp_path.iterdir())


def test_bad_input_names_the_problem(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["detector", "dataset", "--size", "100x75", "--out", str(tmp_path)])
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

    out = str(SHIPPED_WEIGHTS.parent)
    code = main(["detector", "train", "--data", str(tmp_path / "d.npz"), "--out", out])
    assert code == 1
    assert "this folder holds the shipped weights; pass --force" in capsys.readouterr().err
