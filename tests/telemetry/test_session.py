"""What `pgswarm run` attaches: the live pacing, sizes, and a session's ends."""

from __future__ import annotations

import time
from pathlib import Path

import pytest

from pgswarm.errors import ConfigError
from pgswarm.runner import RunOptions, build, loop, summarise
from pgswarm.telemetry.reader import Scan, read_messages
from pgswarm.telemetry.session import Pace, TelemetryRequest, TelemetrySession, parse_size


def test_pace_holds_the_run_to_the_speed_asked() -> None:
    pace = Pace(speed=20.0, dt=0.2)  # 0.2 s ticks at 20x: 10 ms a tick
    t0 = time.perf_counter()
    for now in range(11):
        pace.before_tick(None, now)  # type: ignore[arg-type]
    assert 0.09 <= time.perf_counter() - t0 < 1.0


def test_sizes() -> None:
    assert parse_size("320x240") == (320, 240)
    for bad in ("320", "axb", "8x8", "2000x100"):
        with pytest.raises(ConfigError, match="--video-size"):
            parse_size(bad)


def test_an_aborted_session_leaves_a_finished_file_marked_incomplete(tmp_path: Path) -> None:
    built = build(RunOptions("brick_layering", world="flat", agents=2, max_ticks=30))
    session = TelemetrySession(built, TelemetryRequest(record=tmp_path / "s" / "a.mcap",
                                                       video=tmp_path / "a.mp4"))  # fmt: skip
    outcome, ticks = loop(built)
    summarise(built, outcome, ticks)
    session.abort("ValueError")
    scan = Scan()
    assert list(read_messages(tmp_path / "s" / "a.mcap", scan_info=scan))
    assert not scan.truncated
    assert scan.metadata["pgswarm.run_end"] == {
        "complete": "false", "outcome": '"error"', "reason": '"ValueError"'
    }  # fmt: skip
    assert any("recording:" in line for line in session.lines())
