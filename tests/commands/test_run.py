"""`pgswarm run`: help, a small run writing JSON and PNG, and bad input errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from PIL import Image

from pgswarm.cli import main


def test_help_lists_the_options(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["run", "--help"])
    assert info.value.code == 0
    out = capsys.readouterr().out
    for option in ("--world", "--agents", "--seed", "--layout", "--bricks-per-area", "--events"):
        assert option in out
    assert "churn:P:LO-HI" in out and "remove-COLOUR@stepK" in out


def test_small_run_writes_json_and_png(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out_json = tmp_path / "r.json"
    out_png = tmp_path / "r.png"
    code = main(
        [
            "run",
            "brick_layering",
            "--layout",
            "physical",
            "--agents",
            "3",
            "--seed",
            "2",
            "--json",
            str(out_json),
            "--png",
            str(out_png),
            "--quiet",
        ]
    )
    assert code == 0
    text = capsys.readouterr().out
    assert "ticks to completion" in text and "deliveries: 16" in text and "replans" in text
    data = json.loads(out_json.read_text())
    assert data["completed"] and data["deliveries_total"] == 16 and data["fidelity"] == "flat"
    assert data["options"]["agents"] == 3 and data["seed"] == 2
    img = Image.open(out_png)
    assert img.size[0] == 840 and img.mode == "RGB"
    # Bricks are drawn in their colours: the red of the filled row appears in the picture.
    assert (214, 40, 40) in {c for _, c in img.getcolors(1 << 16) or []}


def test_tick_limit_exit_code(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code = main(
        [
            *("run", "brick_layering", "--layout", "physical", "--agents", "2"),
            *("--max-ticks", "20", "--json", str(tmp_path / "r.json"), "--quiet"),
        ]
    )
    assert code == 4  # EXIT_TICK_LIMIT
    assert "NOT completed: tick limit reached" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--world", "twin", "--events", "churn:500:2-4"], "cannot add agents during a run"),
        (["--events", "remove-red@later"], "valid forms: remove-COLOUR@stepK[+D]"),
        (["--layout", "tiny"], "no layout 'tiny'; layouts: 'large', 'physical'"),
        (["--bricks-per-area", "0"], "bricks per area must be >= 1"),
        (["--max-ticks", "0"], "--max-ticks"),
    ],
)
def test_bad_input_exits_1_with_a_clear_message(
    args: list[str], message: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    code = main(["run", "brick_layering", "--json", str(tmp_path / "x.json"), *args])
    assert code == 1
    assert message in capsys.readouterr().err


def test_an_unknown_perception_level_is_a_usage_error_listing_the_levels(
    capsys: pytest.CaptureFixture[str],
) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["run", "brick_layering", "--world", "twin", "--perception", "sonar"])
    assert exc.value.code == 2
    assert "invalid choice: 'sonar'" in capsys.readouterr().err


def test_unknown_scenario(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["run", "no_such_scenario"]) == 1
    assert "unknown scenario 'no_such_scenario'" in capsys.readouterr().err


def test_a_twin_run_writes_its_fidelity_and_an_overview_picture(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "r.json"
    png = tmp_path / "final.png"
    code = main(
        [
            *("run", "brick_layering", "--world", "twin", "--agents", "1"),
            *("--bricks-per-area", "1", "--max-ticks", "40", "--quiet"),
            *("--json", str(out), "--png", str(png)),
        ]
    )
    assert code == 3  # 2 s of simulated time cannot finish
    text = capsys.readouterr().out
    assert "world=twin fidelity=twin (perception oracle, grasp physics)" in text
    result = json.loads(out.read_text())
    assert result["world"] == "twin" and result["layout"] == "physical" and result["dt"] == 0.05
    from PIL import Image

    assert Image.open(png).size == (960, 720)
