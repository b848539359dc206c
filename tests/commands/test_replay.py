"""`pgswarm run --record --video` then `pgswarm inspect` and `pgswarm replay`: the issue's
"done when" path on a 2-robot twin run at perception camera."""

from __future__ import annotations

from pathlib import Path

import av
import pytest

from pgswarm.cli import main
from pgswarm.commands.replay import EXIT_MISMATCH


def test_record_inspect_and_replay_a_twin_run(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    rec, video = tmp_path / "twin.mcap", tmp_path / "twin.mp4"
    code = main(
        [
            "run",
            "brick_layering",
            "--world",
            "twin",
            "--agents",
            "2",
            "--perception",
            "camera",
            "--max-ticks",
            "40",
            "--record",
            str(rec),
            "--video",
            str(video),
            "--video-size",
            "320x240",
            "--json",
            str(tmp_path / "r.json"),
        ]
    )
    assert code == 4  # tick limit: 2 s is too short to finish
    out = capsys.readouterr().out
    assert f"recording: {rec}" in out and "video:" in out
    with av.open(str(video)) as c:
        frames = [f for f in c.decode(video=0)]
    assert len(frames) == 11 and (frames[0].width, frames[0].height) == (320, 240)
    assert main(["inspect", str(rec)]) == 0
    out = capsys.readouterr().out
    assert "/locobot1/pgswarm/perception" in out and "perception camera" in out
    assert main(["replay", str(rec)]) == 0
    out = capsys.readouterr().out
    assert "estimates reproduced exactly" in out
    assert out.count(": identical") == 2
    assert (tmp_path / "twin.estimates.mcap").is_file()
    assert main(["replay", str(rec)]) == 1  # the estimates file exists: --force to replace
    assert "--force" in capsys.readouterr().err
    assert main(["replay", str(rec), "--force"]) == 0
    again = tmp_path / "elsewhere" / "again.mcap"
    assert main(["replay", str(rec), "--estimates", str(again), "--quiet"]) == 0
    assert f"replayed: {again}" in capsys.readouterr().out and again.is_file()


def test_bad_initial_pose_is_a_named_error(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from pgswarm.telemetry.writer import TelemetryWriter

    path = tmp_path / "empty.mcap"
    TelemetryWriter(path).finish()
    assert main(["replay", str(path), "--initial-pose", "1,2"]) == 1
    assert "--initial-pose" in capsys.readouterr().err
    assert main(["replay", str(path)]) == 1  # no robot in it
    assert "no robot in the bag" in capsys.readouterr().err


def test_the_mismatch_exit_code_is_a_named_distinct_code_in_the_help(
    capsys: pytest.CaptureFixture[str],
) -> None:
    from pgswarm import exit_codes

    named = {
        k: v for k, v in vars(exit_codes).items() if k.startswith("EXIT_") and isinstance(v, int)
    }
    assert named["EXIT_REPLAY_MISMATCH"] == EXIT_MISMATCH == 8
    assert sorted(named.values()) == sorted(set(named.values()))  # one meaning per code
    assert exit_codes.EXIT_CODES[EXIT_MISMATCH].startswith("replay:")
    with pytest.raises(SystemExit):
        main(["replay", "--help"])
    out = capsys.readouterr().out
    assert f"{EXIT_MISMATCH:<4} {exit_codes.EXIT_CODES[EXIT_MISMATCH]}" in out
    assert "--estimates PATH.mcap" in out and "--out" not in out


def test_estimates_must_be_an_mcap_file_checked_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    missing = tmp_path / "nothing_here.mcap"  # never read: the output is checked first
    assert main(["replay", str(missing), "--estimates", str(tmp_path / "e.json")]) == 1
    assert "--estimates: unknown extension '.json'" in capsys.readouterr().err
    assert main(["replay", str(missing), "--estimates", str(tmp_path)]) == 1
    assert "--estimates: is a folder" in capsys.readouterr().err
