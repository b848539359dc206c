"""The recording summary: counts, rates, duration, run metadata, torn files; the plot."""

from __future__ import annotations

from pathlib import Path

import pytest
from PIL import Image

from pgswarm.telemetry import ros
from pgswarm.telemetry.inspect import format_summary, plot, summarise
from pgswarm.telemetry.writer import TelemetryWriter


def _file(path: Path, finish: bool) -> None:
    w = TelemetryWriter(path, chunk_size=1024, info={"version": "9.9", "options": {"seed": 4}})
    for i in range(101):  # 10 Hz for 10 s
        t = i * 0.1
        w.ros2(
            "/locobot1/mobile_base/odom",
            "nav_msgs/msg/Odometry",
            ros.odometry(t, "o", "b", (t, 0.5 * t, 0.0), (0.0, 0.0)),
            t,
        )
        w.json(
            "/truth/poses",
            "pgswarm.Poses2D",
            {"tick": i, "stamp": t, "poses": {"r0": [t, -t, 0.0]}},
            t,
        )
    for t in (2.0, 4.5, 9.0):
        w.json(
            "/swarm/deliveries",
            "pgswarm.Delivery",
            {"tick": 0, "stamp": t, "agent": "r0", "area": "area1", "colour": "red", "total": 1},
            t,
        )
    if finish:
        w.finish(complete=False, outcome="interrupted")


def test_counts_rates_duration_and_the_run(tmp_path: Path) -> None:
    path = tmp_path / "a.mcap"
    _file(path, finish=True)
    s = summarise(path)
    odom = s.topics["/locobot1/mobile_base/odom"]
    assert (odom.count, odom.schema) == (101, "nav_msgs/msg/Odometry")
    assert odom.rate == pytest.approx(10.0)
    assert s.topics["/swarm/deliveries"].count == 3
    assert s.duration == pytest.approx(10.0) and s.messages == 205
    assert s.run == {"version": "9.9", "options": {"seed": 4}}
    assert s.run_end == {"complete": False, "outcome": "interrupted"}
    text = format_summary(s)
    assert "INCOMPLETE" in text and "pgswarm 9.9" in text and "seed=4" in text


def test_a_torn_file_is_summarised_as_not_finished(tmp_path: Path) -> None:
    path = tmp_path / "b.mcap"
    _file(path, finish=False)
    s = summarise(path)
    assert s.truncated and not s.run_end
    assert 0 < s.messages < 205  # the finished chunks only
    assert "NOT finished" in format_summary(s)


def test_the_plot_is_a_png(tmp_path: Path) -> None:
    path = tmp_path / "c.mcap"
    _file(path, finish=True)
    png = plot(path, tmp_path / "p.png")
    with Image.open(png) as img:
        assert img.size == (1100, 450)
