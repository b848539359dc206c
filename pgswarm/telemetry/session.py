"""What ``pgswarm run --record/--video/--live`` attach to one built run, and how they end.

:class:`TelemetrySession` makes the :class:`~pgswarm.telemetry.recorder.Recorder` (file and/or
live server as its listener) and the :class:`~pgswarm.telemetry.video.VideoRecorder`, appends
them to the run's hooks (last, so they see what every event did in the tick), and closes them
with the run's outcome (:meth:`TelemetrySession.close`) or after an error
(:meth:`TelemetrySession.abort`: the file is finished with ``complete: false``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pgswarm.errors import ConfigError
from pgswarm.runner import EventHook, _Run
from pgswarm.telemetry.recorder import Recorder, RecordOptions

__all__ = ["Pace", "TelemetryRequest", "TelemetrySession", "parse_size"]


def parse_size(text: str, key: str = "--video-size") -> tuple[int, int]:
    """``'640x480'`` -> (640, 480) [px]; each between 16 and 1280 (the twin's offscreen buffer
    holds at most 1280 x 960)."""
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ConfigError(f"expected WIDTHxHEIGHT, e.g. 640x480, got {text!r}", key=key) from None
    if not (16 <= w <= 1280 and 16 <= h <= 960):
        raise ConfigError(f"size must be within 16x16 .. 1280x960 px, got {text!r}", key=key)
    return w, h


@dataclass(frozen=True)
class TelemetryRequest:
    """What the command line asked for: record: the MCAP path (None: no file); live: serve on
    a Foxglove WebSocket at ``live_host:live_port``, paced to ``live_speed`` simulated seconds
    per wall second (0: unpaced); video: the MP4 path; options: what the
    recording holds; video_rate [Hz], video_size [px], video_camera: see
    :class:`~pgswarm.telemetry.video.VideoRecorder`."""

    record: Path | None = None
    live: bool = False
    live_host: str = "127.0.0.1"
    live_port: int = 8765
    live_speed: float = 1.0
    video: Path | None = None
    options: RecordOptions = field(default_factory=RecordOptions)
    video_rate: float = 5.0
    video_size: tuple[int, int] = (640, 480)
    video_camera: str = "overview"

    @property
    def wanted(self) -> bool:
        return self.record is not None or self.live or self.video is not None


class Pace(EventHook):
    """Holds each tick back until ``speed`` simulated seconds per wall second (a live view of a
    flat run would otherwise be over before a viewer connects)."""

    def __init__(self, speed: float, dt: float):
        self.speed = speed
        self.dt = dt
        self._start: float | None = None

    def before_tick(self, run: _Run, now: int) -> None:
        import time

        if self._start is None:
            self._start = time.perf_counter() - now * self.dt / self.speed
        wait = self._start + now * self.dt / self.speed - time.perf_counter()
        if wait > 0:
            time.sleep(wait)


class TelemetrySession:
    """The recorder, live server and video of one run (see the module doc)."""

    def __init__(self, run: _Run, request: TelemetryRequest, meta: dict[str, Any] | None = None):
        self.request = request
        self.recorder: Recorder | None = None
        self.live: Any = None
        self.video: Any = None
        try:
            if request.record is not None or request.live:
                if request.record is not None:
                    request.record.parent.mkdir(parents=True, exist_ok=True)
                if request.live:
                    from pgswarm.telemetry.live import LiveServer

                    self.live = LiveServer(request.live_host, request.live_port)
                self.recorder = Recorder(
                    run,
                    request.record,
                    request.options,
                    meta,
                    listeners=() if self.live is None else (self.live,),
                )
                run.hooks.append(self.recorder)
                if request.live and request.live_speed > 0:
                    run.hooks.append(Pace(request.live_speed, run.world.dt))
            if request.video is not None:
                from pgswarm.telemetry.video import VideoRecorder

                request.video.parent.mkdir(parents=True, exist_ok=True)
                self.video = VideoRecorder(
                    run,
                    request.video,
                    request.video_rate,
                    request.video_size,
                    request.video_camera,
                )
                run.hooks.append(self.video)
        except BaseException:
            self.abort("set-up failed")
            raise

    def close(self, outcome: str, ticks: int, **extra: Any) -> None:
        """End everything after the run (``summarise`` has run the hooks' ``after_run``)."""
        if self.recorder is not None:
            self.recorder.close(outcome, ticks, **extra)
        if self.video is not None:
            self.video.close()
        if self.live is not None:
            self.live.stop()

    def abort(self, reason: str) -> None:
        """End everything after an error: the file says ``complete: false``."""
        if self.recorder is not None:
            self.recorder.abort(reason)
        if self.video is not None:
            self.video.close()
        if self.live is not None:
            self.live.stop()

    def lines(self) -> list[str]:
        """What the run's summary prints about the recording."""
        out = []
        if self.recorder is not None and self.request.record is not None:
            size = self.request.record.stat().st_size if self.request.record.exists() else 0
            out.append(
                f"recording: {self.request.record} ({self.recorder.writer.messages} messages, "
                f"{size / 1e6:.1f} MB)"
            )
        if self.live is not None:
            out.append(
                f"live: served {self.live.messages} messages on ws://{self.live.host}:"
                f"{self.live.port}"
            )
        if self.video is not None:
            out.append(f"video: {self.video.path} ({self.video.frames} frames)")
        return out
