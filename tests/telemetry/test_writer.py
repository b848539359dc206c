"""The MCAP writer: ROS 2 and JSON channels, the end record, listeners, and SIGKILL safety."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from pgswarm.telemetry import ros
from pgswarm.telemetry.reader import Scan, read_messages
from pgswarm.telemetry.writer import ChannelInfo, TelemetryWriter, TelemetryWriterError


def _odom(t: float) -> dict:
    return ros.odometry(t, "locobot1/odom", "locobot1/base_footprint", (t, -t, 0.5), (0.1, 0.2))


def test_a_finished_file_is_indexed_and_decodes_with_mcaps_own_reader(tmp_path: Path) -> None:
    path = tmp_path / "a.mcap"
    w = TelemetryWriter(path, chunk_size=2048, info={"version": "x", "agents": 3})
    for i in range(200):
        w.ros2("/locobot1/mobile_base/odom", "nav_msgs/msg/Odometry", _odom(i * 0.05), i * 0.05)
        w.json(
            "/swarm/run_events",
            "pgswarm.RunEvent",
            {"tick": i, "stamp": i * 0.05, "event": {"k": i}},
            i * 0.05,
        )
    w.finish(complete=True, outcome="completed")
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        assert summary.statistics.message_count == 400
        assert summary.statistics.chunk_count > 5  # chunked
        assert len(summary.chunk_indexes) == summary.statistics.chunk_count  # indexed
        assert reader.get_header().profile == "ros2"
        xs = [
            m.pose.pose.position.x
            for _, _, _, m in reader.iter_decoded_messages(topics=["/locobot1/mobile_base/odom"])
        ]
        meta = {m.name: m.metadata for m in reader.iter_metadata()}
    assert xs == [i * 0.05 for i in range(200)]
    assert meta["pgswarm.run"] == {"version": '"x"', "agents": "3"}  # JSON text
    assert meta["pgswarm.run_end"] == {"complete": "true", "outcome": '"completed"'}
    times = [r.log_time for r in read_messages(path, topics=["/swarm/run_events"])]
    assert times == [round(i * 0.05 * 1e9) for i in range(200)]  # simulated time [ns]


def test_a_topic_keeps_its_type_and_nothing_is_written_after_finish(tmp_path: Path) -> None:
    w = TelemetryWriter(tmp_path / "b.mcap")
    w.ros2("/t", "builtin_interfaces/msg/Time", {"sec": 1, "nanosec": 2}, 0.0)
    with pytest.raises(TelemetryWriterError, match="already carries"):
        w.ros2("/t", "builtin_interfaces/msg/Duration", {"sec": 1, "nanosec": 2}, 0.0)
    with pytest.raises(TelemetryWriterError, match="cannot encode"):
        w.ros2("/u", "builtin_interfaces/msg/Time", {"sec": "one", "nanosec": 2}, 0.0)
    w.finish()
    with pytest.raises(TelemetryWriterError, match="after finish"):
        w.json("/v", "pgswarm.RunEvent", {"tick": 0, "stamp": 0.0, "event": {}}, 0.0)


def test_listeners_get_the_same_bytes_and_a_pathless_writer_keeps_nothing(
    tmp_path: Path,
) -> None:
    got: list[tuple[ChannelInfo, bytes, int]] = []
    w = TelemetryWriter(None)
    w.add_listener(lambda info, data, t: got.append((info, data, t)))
    w.ros2("/t", "builtin_interfaces/msg/Time", {"sec": 5, "nanosec": 6}, 1.5)
    w.finish()
    info, data, t = got[0]
    assert (info.topic, info.encoding, info.schema_encoding, t) == (
        "/t",
        "cdr",
        "ros2msg",
        1_500_000_000,
    )
    assert data == b"\x00\x01\x00\x00\x05\x00\x00\x00\x06\x00\x00\x00"  # CDR LE header + 2 ints
    assert list(tmp_path.iterdir()) == []


_CHILD = textwrap.dedent(
    """
    import sys
    from pgswarm.telemetry.writer import TelemetryWriter
    w = TelemetryWriter(sys.argv[1], chunk_size=4096)
    i = 0
    while True:
        w.json("/swarm/run_events", "pgswarm.RunEvent",
               {"tick": i, "stamp": i * 0.05, "event": {"pad": "x" * 40}}, i * 0.05)
        i += 1
        if i == 3000:
            print("3000", flush=True)
    """
)


def test_a_file_killed_with_sigkill_reads_up_to_its_last_chunk(tmp_path: Path) -> None:
    path = tmp_path / "killed.mcap"
    child = subprocess.Popen(
        [sys.executable, "-c", _CHILD, str(path)], stdout=subprocess.PIPE, text=True
    )
    try:
        assert child.stdout is not None
        assert child.stdout.readline().strip() == "3000"
    finally:
        os.kill(child.pid, signal.SIGKILL)
        child.wait(timeout=30)
    assert child.returncode == -signal.SIGKILL
    scan = Scan()
    ticks = [r.value["tick"] for r in read_messages(path, scan_info=scan)]
    assert scan.truncated  # no footer: killed
    assert ticks == list(range(len(ticks)))  # a gapless prefix, every message decoded
    assert len(ticks) >= 3000 - 100  # at most the unfinished 4 kB chunk (< 100 messages) lost
