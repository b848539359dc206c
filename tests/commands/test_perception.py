"""``pgswarm perception``: fit-noise on a tiny budget, show, bad arguments; the twin measurements
(a short localisation drive, a few brick views) meet the issue's goals."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from pgswarm.cli import main
from pgswarm.commands.perception import measure_bricks, measure_localization
from pgswarm.perception.oracle import NoiseModel


def test_fit_noise_on_a_tiny_budget_writes_a_loadable_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code = main(
        [
            *("perception", "fit-noise", "--seconds", "4", "--views", "3", "--seed", "2"),
            *("--detector", "none", "--out", str(tmp_path / "fit"), "--quiet"),
        ]
    )
    assert code == 0
    out = tmp_path / "fit" / "noise_model.yaml"  # --out DIR: the file goes into the folder
    assert [p.name for p in (tmp_path / "fit").iterdir()] == ["noise_model.yaml"]
    model = NoiseModel.load(out)
    prov = model.provenance
    assert "--seconds 4 --seed 2 --views 3" in prov["command"]
    assert prov["brick_boxes"] == "segmentation" and prov["measured"]["frames"] == 20
    assert 0 < model.localization.position_std < 0.05
    assert "localisation: position std" in capsys.readouterr().out
    assert main(["perception", "show", str(out)]) == 0
    assert "made by: pgswarm perception fit-noise" in capsys.readouterr().out


def test_bad_arguments_exit_1_with_a_message(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["perception", "fit-noise", "--seconds", "0"]) == 1
    assert "--seconds must be 1..86400" in capsys.readouterr().err
    assert main(["perception", "show", str(tmp_path / "missing.yaml")]) == 1
    assert "missing.yaml" in capsys.readouterr().err


def test_short_drive_localises_within_the_goals() -> None:
    rec = measure_localization(seconds=20.0, seed=1)
    assert len(rec.t) == 100  # 5 Hz
    pos, yaw = rec.errors()
    odo_pos, _ = rec.errors("odometry")
    rmse = math.sqrt(float(np.mean(pos**2)))
    assert rmse <= 0.03
    assert math.degrees(math.sqrt(float(np.mean(yaw**2)))) <= 2.0
    assert rec.accepted.sum() >= 30
    # Odometry alone drifts: the fixes are doing the work.
    assert math.sqrt(float(np.mean(odo_pos**2))) > 2 * rmse


def test_brick_views_localise_bricks_within_1_5_cm() -> None:
    rec = measure_bricks(views=6, seed=4)
    ok = rec.detected & (rec.range_m >= 0.4) & (rec.range_m <= 1.5)
    assert ok.sum() >= 15
    assert float(np.max(rec.error_xy[ok])) <= 0.015
    assert float(np.median(rec.error_xy[ok])) <= 0.005
    assert np.all(np.isnan(rec.error_xy[~rec.detected]))


def test_detector_boxes_are_matched_to_the_truth_by_iou_and_colour() -> None:
    from pgswarm.perception.detector.boxes import Detection

    class Fixed:
        """Always one red 20 px box in the image centre."""

        def detect(self, images: np.ndarray) -> list[list[Detection]]:
            return [[Detection((150.0, 110.0, 170.0, 130.0), 0, 0.9)] for _ in images]

    truth = measure_bricks(views=3, seed=4)
    rec = measure_bricks(views=3, seed=4, detector=Fixed(), detector_name="fixed")
    assert rec.boxes == "fixed" and len(rec.view) == len(truth.view)
    # A fixed box matches at most one brick per view, and only a red one.
    assert rec.detected.sum() <= 3
    assert set(rec.color[rec.detected]) <= {"red"}
    assert rec.false_positives == 3 - int(rec.detected.sum())
    assert np.all(np.isnan(rec.error_xy[~rec.detected]))


def test_fit_noise_never_overwrites_the_shipped_model_unless_forced(
    capsys: pytest.CaptureFixture[str],
) -> None:
    from pgswarm.perception.oracle import NOISE_MODEL_PATH

    before = NOISE_MODEL_PATH.read_bytes()
    code = main(
        ["perception", "fit-noise", "--out", str(NOISE_MODEL_PATH.parent), "--seconds", "4"]
    )
    assert code == 1
    err = capsys.readouterr().err
    assert "this folder holds the shipped noise model; pass --force to replace it" in err
    assert len(err.splitlines()) == 1
    assert NOISE_MODEL_PATH.read_bytes() == before


def test_fit_noise_defaults_to_out_and_refuses_a_bad_detector(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from pgswarm.commands.perception import DEFAULT_OUTPUT

    assert DEFAULT_OUTPUT.parts[0] == "out"
    monkeypatch.chdir(tmp_path)
    bad = tmp_path / "bad.pt"
    bad.write_bytes(b"not weights")
    assert main(["perception", "fit-noise", "--detector", str(bad), "--seconds", "4"]) == 1
    err = capsys.readouterr().err
    assert "--detector: not brick detector weights" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "out" / "noise_model.yaml").exists()


def test_fit_noise_out_is_a_folder_checked_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """``--out`` names a folder: a file name, a file or an earlier model there (without
    --force) is refused at once, in one line; the old ``--output PATH`` is a usage error."""
    args = ["perception", "fit-noise", "--seconds", "4", "--out"]
    assert main([*args, str(tmp_path / "model.yaml")]) == 1
    assert "--out: expected a folder, not a file name" in capsys.readouterr().err
    (tmp_path / "file").write_text("x")
    assert main([*args, str(tmp_path / "file")]) == 1
    assert "--out: expected a folder" in capsys.readouterr().err
    (tmp_path / "noise_model.yaml").write_text("earlier")
    assert main([*args, str(tmp_path)]) == 1
    assert "file exists; pass --force" in capsys.readouterr().err
    assert (tmp_path / "noise_model.yaml").read_text() == "earlier"
    with pytest.raises(SystemExit) as info:
        main(["perception", "fit-noise", "--output", str(tmp_path / "x.yaml")])
    assert info.value.code == 2
