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


def test_the_twin_runs_churn(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    """The twin once refused churn; now spare robots join it (a short run to the tick limit)."""
    out_json = tmp_path / "t.json"
    code = main(
        [
            *("run", "brick_layering", "--world", "twin", "--agents", "2", "--perception"),
            *("truth", "--bricks-per-area", "1", "--events", "churn:100:2-4"),
            *("--max-ticks", "150", "--json", str(out_json), "--quiet"),
        ]
    )
    assert code == 4  # EXIT_TICK_LIMIT
    data = json.loads(out_json.read_text())
    (churn,) = data["events"]
    assert churn["kind"] == "churn" and churn["tick"] == 100
    # at LO the count must go up: spare r2 joins (the printed event line says where)
    assert churn["agents"] == 3 and [j["id"] for j in churn["joined"]] == ["r2"]
    assert "joined=[{'id': 'r2', 'at': [" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("args", "message"),
    [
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
    assert code == 4  # EXIT_TICK_LIMIT: 2 s of simulated time cannot finish
    text = capsys.readouterr().out
    assert (
        "world=twin fidelity=twin (perception oracle (noise model noise_model.yaml sha256:" in text
    )
    assert "grasp physics)" in text
    result = json.loads(out.read_text())
    assert result["world"] == "twin" and result["layout"] == "physical" and result["dt"] == 0.05
    from PIL import Image

    width, height = Image.open(png).size  # the 960 x 720 overview, header and panels below
    assert width == 960 and height > 720


# ---------------------------------------------------------------- outputs checked up front

_SMALL = ("--layout", "physical", "--agents", "2", "--quiet")


def _fails_fast(args: list[str], capsys: pytest.CaptureFixture[str]) -> str:
    """Runs ``pgswarm run`` and returns stderr, asserting exit 1, one line, well under 1 s."""
    import time

    start = time.perf_counter()
    code = main(["run", "brick_layering", *args])
    elapsed = time.perf_counter() - start
    err = capsys.readouterr().err
    assert code == 1, err
    assert elapsed < 0.5, elapsed  # refused before the scenario is even loaded
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    return err


def test_json_naming_a_folder_fails_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    err = _fails_fast(["--json", str(tmp_path), *_SMALL], capsys)
    assert "--json: is a folder" in err


def test_json_in_an_unwritable_place_fails_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    err = _fails_fast(["--json", "/proc/pgswarm/r.json", *_SMALL], capsys)
    assert "--json: folder /proc is not writable" in err
    (tmp_path / "f").write_text("")
    err = _fails_fast(["--json", str(tmp_path / "f" / "r.json"), *_SMALL], capsys)
    assert "is not a folder" in err


def test_bad_png_fails_before_the_run(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    err = _fails_fast(["--png", str(tmp_path / "final.gif"), *_SMALL], capsys)
    assert "--png: unknown extension '.gif'; extensions: '.png'" in err
    err = _fails_fast(["--png", str(tmp_path), *_SMALL], capsys)
    assert "--png: is a folder" in err
    assert list(tmp_path.iterdir()) == []


def test_an_existing_result_is_untouched_without_force(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "r.json"
    out.write_text("precious\n")
    err = _fails_fast(["--json", str(out), *_SMALL], capsys)
    assert "file exists; pass --force to replace it" in err
    assert out.read_text() == "precious\n"
    assert main(["run", "brick_layering", "--json", str(out), "--force", *_SMALL]) == 0
    data = json.loads(out.read_text())
    assert data["completed"] and data["outcome"] == "completed"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.json"]  # no temporary debris


def test_result_is_self_describing(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from pgswarm import __version__

    out = tmp_path / "r.json"
    assert main(["run", "brick_layering", "--json", str(out), *_SMALL]) == 0
    meta = json.loads(out.read_text())["meta"]
    assert meta["pgswarm"] == __version__ and meta["commit"]
    assert meta["started_utc"].endswith("Z") and meta["wall_s"] > 0
    assert meta["scenario"]["path"].endswith("scenarios/brick_layering")
    assert len(meta["scenario"]["sha256"]) == 64 and isinstance(meta["command"], list)


def test_two_readme_examples_get_different_default_names() -> None:
    from pgswarm.runner import RunOptions, build, default_json_path

    names = {
        default_json_path(build(RunOptions("brick_layering", agents=32, events=(e,))))
        for e in ("remove-red@step2+200", "churn:500:4-64")
    }
    names.add(default_json_path(build(RunOptions("brick_layering", agents=32, seed=0))))
    assert len(names) == 3, names
    assert any("remove-red@step2+200" in p.name for p in names)


def test_seed_out_of_range(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    for seed in ("-1", str(2**32)):
        code = main(["run", "brick_layering", "--seed", seed, "--json", str(tmp_path / "x.json")])
        assert code == 1
        err = capsys.readouterr().err
        assert "--seed" in err and "0..4294967295" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "x.json").exists()


def test_event_tick_beyond_max_ticks(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code = main(
        [
            *("run", "brick_layering", "--layout", "physical", "--max-ticks", "100"),
            *("--events", "agents+1@tick500", "--json", str(tmp_path / "x.json")),
        ]
    )
    assert code == 1
    assert "beyond the run's --max-ticks 100" in capsys.readouterr().err


def test_too_many_robots_for_the_field(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    code = main(
        [
            *("run", "brick_layering", "--agents", "100000"),
            *("--json", str(tmp_path / "x.json")),
        ]
    )
    assert code == 1
    assert "robots do not fit the field of layout 'large'" in capsys.readouterr().err


def test_unknown_perception_lists_the_choices(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["run", "brick_layering", "--perception", "xray"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "invalid choice: 'xray'" in err and "'oracle', 'camera', 'truth'" in err


def test_ctrl_c_writes_a_partial_result_and_prints_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from pgswarm.flat import FlatWorld

    real_step = FlatWorld.step
    calls = {"n": 0}

    def step(self: FlatWorld) -> None:
        calls["n"] += 1
        if calls["n"] == 30:
            raise KeyboardInterrupt
        real_step(self)

    monkeypatch.setattr(FlatWorld, "step", step)
    out, png = tmp_path / "r.json", tmp_path / "r.png"
    code = main(["run", "brick_layering", "--json", str(out), "--png", str(png), *_SMALL])
    assert code == 130
    captured = capsys.readouterr()
    assert captured.out == ""
    assert captured.err.strip().splitlines() == [
        f"pgswarm run: interrupted at tick 30; partial result: {out}"
    ]
    data = json.loads(out.read_text())
    assert data["outcome"] == "interrupted" and not data["completed"] and data["ticks"] == 30
    assert png.is_file()


def test_head_closing_stdout_keeps_the_results_and_exits_quietly(tmp_path: Path) -> None:
    import os
    import subprocess
    import sys

    out, png = tmp_path / "r.json", tmp_path / "r.png"
    cmd = (
        f"{sys.executable} -m pgswarm.cli run brick_layering --layout physical --agents 2 "
        f"--quiet --json {out} --png {png} | head -c 1"
    )
    env = {**os.environ, "MUJOCO_GL": "egl", "OMP_NUM_THREADS": "1"}
    done = subprocess.run(
        ["bash", "-o", "pipefail", "-c", cmd], capture_output=True, text=True, env=env
    )
    assert "Traceback" not in done.stderr and "BrokenPipe" not in done.stderr, done.stderr
    assert done.returncode == 0, done.stderr
    assert json.loads(out.read_text())["completed"] and png.is_file()


def test_help_shows_the_exit_codes_and_outcomes_and_the_events_once(
    capsys: pytest.CaptureFixture[str],
) -> None:
    with pytest.raises(SystemExit):
        main(["run", "--help"])
    out = capsys.readouterr().out
    assert out.count("churn:P:LO-HI[:x2]") == 1
    assert "exit codes:" in out and "130" in out and "replan_storm" in out
    assert "(default: 100000)" in out  # defaults shown


def test_record_flags_are_checked_before_the_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    base = [
        "run",
        "brick_layering",
        "--agents",
        "2",
        "--max-ticks",
        "5",
        "--json",
        str(tmp_path / "r.json"),
    ]
    assert main([*base, "--record", str(tmp_path / "r.bag")]) == 1
    assert "--record" in capsys.readouterr().err
    assert main([*base, "--video", str(tmp_path / "v.mp4"), "--video-size", "640"]) == 1
    assert "--video-size" in capsys.readouterr().err
    assert not (tmp_path / "r.json").exists()  # refused before anything ran


def test_ctrl_c_finishes_the_recording_marked_incomplete(tmp_path: Path) -> None:
    """SIGINT mid-run: the result is written, the MCAP has its summary and footer and its end
    record says complete false, outcome interrupted."""
    import os
    import signal
    import subprocess
    import sys
    import time

    from pgswarm.telemetry.reader import Scan, read_messages

    rec = tmp_path / "int.mcap"
    cmd = [
        sys.executable,
        "-m",
        "pgswarm.cli",
        "run",
        "brick_layering",
        "--agents",
        "4",
        "--record",
        str(rec),
        "--json",
        str(tmp_path / "int.json"),
        "--quiet",
    ]
    child = subprocess.Popen(
        cmd,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env={**os.environ, "OMP_NUM_THREADS": "1"},
    )
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and (not rec.exists() or rec.stat().st_size < 2000):
        time.sleep(0.1)
    time.sleep(1.0)  # well into the run (4 agents need minutes of it)
    child.send_signal(signal.SIGINT)
    _out, err = child.communicate(timeout=60)
    assert child.returncode == 130, err
    scan = Scan()
    ticks = [r.value["tick"] for r in read_messages(rec, topics=["/swarm/agents"], scan_info=scan)]
    assert not scan.truncated  # finished: summary and footer written
    end = {k: json.loads(v) for k, v in scan.metadata["pgswarm.run_end"].items()}
    assert end["complete"] is False and end["outcome"] == "interrupted"
    result = json.loads((tmp_path / "int.json").read_text())
    assert result["outcome"] == "interrupted"
    assert end["ticks"] == result["ticks"] and ticks[-1] == result["ticks"]
