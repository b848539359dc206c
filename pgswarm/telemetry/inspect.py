"""What a recording holds: topics, counts, rates, duration, the run's options; a picture of it.

:func:`summarise` scans a file (whole or torn, any writer's: :mod:`pgswarm.telemetry.reader`);
:func:`format_summary` is the text ``pgswarm inspect`` prints; :func:`plot` draws the deliveries
over time and the robot tracks (ground truth ``/truth/poses`` when recorded, else each robot's
odometry) to a PNG.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pgswarm.telemetry.reader import Scan, read_messages

__all__ = ["RecordingSummary", "TopicStats", "format_summary", "plot", "summarise"]


@dataclass
class TopicStats:
    """One topic: schema name, message encoding, message count, first and last log time [s],
    bytes of message data."""

    schema: str
    encoding: str
    count: int = 0
    first: float = 0.0
    last: float = 0.0
    bytes: int = 0

    @property
    def rate(self) -> float:
        """Messages per second over the topic's own span [Hz] (0 for fewer than 2)."""
        span = self.last - self.first
        return (self.count - 1) / span if self.count > 1 and span > 0 else 0.0


@dataclass
class RecordingSummary:
    """A scanned recording: path, file size [bytes], topics by name, start and end log time [s],
    the run's metadata (``pgswarm.run``, values JSON-decoded), its end record
    (``pgswarm.run_end``; empty when the file was not finished), whether the file ended early."""

    path: Path
    size: int
    topics: dict[str, TopicStats] = field(default_factory=dict)
    start: float = 0.0
    end: float = 0.0
    run: dict[str, Any] = field(default_factory=dict)
    run_end: dict[str, Any] = field(default_factory=dict)
    truncated: bool = False
    other_metadata: list[str] = field(default_factory=list)

    @property
    def duration(self) -> float:
        """Last minus first log time [s]."""
        return self.end - self.start

    @property
    def messages(self) -> int:
        return sum(t.count for t in self.topics.values())

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready view."""
        return {
            "path": str(self.path),
            "size": self.size,
            "duration": self.duration,
            "start": self.start,
            "end": self.end,
            "messages": self.messages,
            "truncated": self.truncated,
            "run": self.run,
            "run_end": self.run_end,
            "topics": {
                k: {
                    "schema": t.schema,
                    "encoding": t.encoding,
                    "count": t.count,
                    "rate": t.rate,
                    "bytes": t.bytes,
                }
                for k, t in sorted(self.topics.items())
            },
        }


def _decoded(meta: dict[str, str]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in meta.items():
        try:
            out[k] = json.loads(v)
        except ValueError:
            out[k] = v
    return out


def summarise(path: str | Path) -> RecordingSummary:
    """Scan ``path`` (see the module doc).

    Raises:
        InputError: the file cannot be read or is not MCAP.
    """
    path = Path(path)
    info = Scan()
    topics: dict[str, TopicStats] = {}
    start, end = None, None
    for rec in read_messages(path, decode=False, scan_info=info):
        stats = topics.get(rec.topic)
        t = rec.stamp
        if stats is None:
            stats = topics[rec.topic] = TopicStats(rec.schema, rec.encoding, first=t, last=t)
        stats.count += 1
        stats.first, stats.last = min(stats.first, t), max(stats.last, t)
        stats.bytes += len(rec.data)
        start = t if start is None else min(start, t)
        end = t if end is None else max(end, t)
    for topic, (schema, encoding) in info.channels.items():
        topics.setdefault(topic, TopicStats(schema, encoding))
    out = RecordingSummary(
        path=path,
        size=path.stat().st_size,
        topics=topics,
        start=start or 0.0,
        end=end or 0.0,
        truncated=info.truncated,
    )
    out.run = _decoded(info.metadata.get("pgswarm.run", {}))
    out.run_end = _decoded(info.metadata.get("pgswarm.run_end", {}))
    out.other_metadata = sorted(
        k for k in info.metadata if k not in ("pgswarm.run", "pgswarm.run_end")
    )
    return out


def format_summary(s: RecordingSummary) -> str:
    """The summary as text: a header (file, size, duration, run, state) and a topic table."""
    lines = [
        f"{s.path}: {s.size / 1e6:.2f} MB, {s.messages} messages, {len(s.topics)} topics, "
        f"{s.duration:.2f} s ({s.start:.2f} .. {s.end:.2f} s simulated)"
    ]
    run = s.run
    if run:
        opts = run.get("options", {})
        lines.append(
            f"run: pgswarm {run.get('version', '?')}, scenario {run.get('scenario', opts.get('scenario'))} "
            f"[{run.get('layout', '?')}], world {run.get('world', '?')}, "
            f"agents {opts.get('agents')}, seed {opts.get('seed')}, "
            f"perception {opts.get('perception')}"
        )
        lines.append(f"fidelity: {run.get('fidelity', '?')}")
        if opts:
            shown = ", ".join(f"{k}={v}" for k, v in sorted(opts.items()))
            lines.append(f"options: {shown}")
    if s.run_end:
        lines.append(
            "state: finished, "
            + ("complete" if s.run_end.get("complete") else "INCOMPLETE (interrupted or failed)")
            + "".join(f", {k} {v}" for k, v in s.run_end.items() if k != "complete")
        )
    else:
        lines.append(
            "state: NOT finished (no end record: the run was killed or is still running); "
            "messages up to the last complete chunk"
        )
    for name in s.other_metadata:
        lines.append(f"metadata: {name}")
    width = max([len("topic"), *(len(t) for t in s.topics)])
    swidth = max([len("type"), *(len(t.schema) for t in s.topics.values())])
    lines.append(f"{'topic':<{width}}  {'type':<{swidth}}  {'count':>7}  {'rate Hz':>8}  {'kB':>9}")
    for name in sorted(s.topics):
        t = s.topics[name]
        lines.append(
            f"{name:<{width}}  {t.schema:<{swidth}}  {t.count:>7}  {t.rate:>8.2f}  "
            f"{t.bytes / 1e3:>9.1f}"
        )
    return "\n".join(lines)


def plot(path: str | Path, png: str | Path) -> Path:
    """Deliveries over time (left) and robot tracks (right) of the recording ``path`` to
    ``png`` (written atomically). Tracks: ``/truth/poses`` when recorded, else odometry."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pgswarm.results import atomic_path

    deliveries: list[float] = []
    tracks: dict[str, list[tuple[float, float]]] = {}
    odom: dict[str, list[tuple[float, float]]] = {}
    end = 0.0
    for rec in read_messages(path):
        end = max(end, rec.stamp)
        if rec.topic == "/swarm/deliveries":
            deliveries.append(float(rec.value["stamp"]))
        elif rec.topic == "/truth/poses":
            for rid, p in rec.value["poses"].items():
                tracks.setdefault(rid, []).append((p[0], p[1]))
        elif rec.schema in ("nav_msgs/msg/Odometry", "nav_msgs/Odometry") and not tracks:
            pos = rec.value.pose.pose.position
            odom.setdefault(rec.topic.rsplit("/", 2)[0], []).append((pos.x, pos.y))
    use = tracks or odom
    fig, (ax0, ax1) = plt.subplots(1, 2, figsize=(11, 4.5))
    times = sorted(deliveries)
    ax0.step([0.0, *times, end], [*range(len(times) + 1), len(times)], where="post")
    ax0.set_xlim(0.0, max(end, 1e-3))
    ax0.set_ylim(0, len(times) + 1)
    ax0.set_xlabel("simulated time [s]")
    ax0.set_ylabel("bricks delivered")
    ax0.set_title(f"deliveries ({len(times)})")
    ax0.grid(alpha=0.3)
    for rid, pts in sorted(use.items()):
        xs, ys = zip(*pts, strict=True)
        (line,) = ax1.plot(xs, ys, lw=1, label=rid)
        ax1.plot(xs[-1], ys[-1], "o", ms=4, color=line.get_color())  # where it ended
    ax1.set_aspect("equal")
    ax1.set_xlabel("x [m]")
    ax1.set_ylabel("y [m]")
    ax1.set_title("robot tracks (" + ("ground truth" if tracks else "odometry") + ")")
    if 0 < len(use) <= 16:
        ax1.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    with atomic_path(Path(png)) as tmp:
        fig.savefig(tmp, dpi=100)
    plt.close(fig)
    return Path(png)
