"""``--video PATH.mp4``: the run as a video, rendered headless with a small overlay.

:class:`VideoRecorder` is a :class:`pgswarm.runner.EventHook`: every ``1 / rate`` simulated
seconds it takes a frame (the twin's ``overview`` camera, or a robot's own camera with
``camera='r0'``; the flat world drawn from above) and writes it with PyAV (H.264 in MP4, or
MPEG-4 part 2 where the PyAV build has no libx264; nothing is downloaded). The overlay, top
left: simulated time, the plan step most agents work on, bricks delivered. Frames are played
at ``rate`` frames per second, so the video runs at simulated speed.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, cast

import numpy as np

from pgswarm.errors import ConfigError
from pgswarm.runner import EventHook, ProgressInfo, _Run

__all__ = ["VideoRecorder"]


def _even(n: int) -> int:
    return max(2, n - n % 2)


class VideoRecorder(EventHook):
    """Writes ``path`` while the run goes (see the module doc).

    Args:
        run: the built run.
        path: the ``.mp4`` file.
        rate: frames per simulated second [Hz] (also the playback rate).
        size: (width, height) [px], made even (the encoder's chroma subsampling needs it).
        camera: 'overview' (the twin's overview camera; the flat world's top view) or a robot
            id of the twin (its own camera).
    """

    def __init__(
        self,
        run: _Run,
        path: str | Path,
        rate: float = 5.0,
        size: tuple[int, int] = (640, 480),
        camera: str = "overview",
    ):
        import av

        if not (math.isfinite(rate) and rate > 0):
            raise ConfigError(f"must be a rate > 0 [Hz], got {rate}", key="--video-rate")
        self.run = run
        self.path = Path(path)
        self.width, self.height = _even(int(size[0])), _even(int(size[1]))
        self.camera = camera
        self.twin = hasattr(run.world, "scene")
        if camera != "overview" and (not self.twin or camera not in run.world.robot_ids):
            valid = ["overview", *(run.world.robot_ids if self.twin else [])]
            raise ConfigError(
                f"unknown video camera {camera!r}; valid: {', '.join(valid)}", key="--video-camera"
            )
        self.every = max(1, round(1.0 / (rate * run.world.dt)))
        fps = max(1, round(rate))
        self._container = av.open(str(self.path), mode="w")
        codec = "libx264" if "libx264" in av.codecs_available else "mpeg4"
        self._stream: Any = cast(Any, self._container.add_stream(codec, rate=fps))
        self._stream.width, self._stream.height = self.width, self.height
        self._stream.pix_fmt = "yuv420p"
        self.frames = 0
        self._renderer: Any = None
        self._last = -1
        self.closed = False

    def before_tick(self, run: _Run, now: int) -> None:
        if now % self.every == 0:
            self._frame(now)

    def after_run(self, run: _Run, ticks: int) -> None:
        """The last frame (the end state) unless one was just taken, then close the file."""
        if not self.closed and ticks != self._last:
            self._frame(ticks)
        self.close()

    def close(self) -> None:
        """Flush the encoder and close the file (idempotent)."""
        if self.closed:
            return
        self.closed = True
        for packet in self._stream.encode(None):
            self._container.mux(packet)
        self._container.close()
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # ------------------------------------------------------------------ frames

    def _frame(self, now: int) -> None:
        import av

        self._last = now
        rgb = self._render()
        rgb = self._overlay(rgb, now)
        frame = av.VideoFrame.from_ndarray(rgb, format="rgb24")
        for packet in self._stream.encode(frame):
            self._container.mux(packet)
        self.frames += 1

    def _render(self) -> np.ndarray:
        world = self.run.world
        if not self.twin:
            return self._flat_view()
        from pgswarm.sim.render import Renderer

        scene = world.scene  # type: ignore[attr-defined]
        if self._renderer is None:
            self._renderer = Renderer(scene.model, self.width, self.height)
        cam: str | int = "overview"
        if self.camera != "overview":
            cam = int(scene.robots[self.camera].camera)
        return np.asarray(self._renderer.rgb(scene.data, cam))

    def _flat_view(self) -> np.ndarray:
        """The flat world from above: field, areas, bricks, robots (PIL, no matplotlib)."""
        from PIL import Image, ImageDraw

        from pgswarm.scenario import BRICK_COLORS
        from pgswarm.telemetry.recorder import BRICK_RGBA

        world = self.run.world
        layout = world.layout
        ax, ay = (float(v) for v in layout.arena)
        scale = min(self.width / ax, self.height / ay) * 0.95
        ox, oy = self.width / 2, self.height / 2

        def px(x: float, y: float) -> tuple[float, float]:
            return (ox + x * scale, oy - y * scale)

        img = Image.new("RGB", (self.width, self.height), (40, 40, 46))
        d = ImageDraw.Draw(img)
        d.rectangle([px(-ax / 2, ay / 2), px(ax / 2, -ay / 2)], outline=(150, 150, 160), width=2)
        for name in layout.area_order:
            lo, hi = layout.areas[name].low, layout.areas[name].high
            d.rectangle([px(lo[0], hi[1]), px(hi[0], lo[1])], outline=(120, 160, 220), width=1)
        xy = getattr(world, "brick_xy", None)
        colours = getattr(world, "brick_colour", None)
        if xy is not None and colours is not None:
            r = max(1.0, 0.03 * scale)
            for k in range(len(colours)):
                rgba = BRICK_RGBA[BRICK_COLORS[int(colours[k])]]
                u, v = px(float(xy[k, 0]), float(xy[k, 1]))
                d.rectangle(
                    [u - r, v - r, u + r, v + r], fill=tuple(int(255 * c) for c in rgba[:3])
                )
        from pgswarm.facts import BASE_RADIUS

        rr = max(2.0, BASE_RADIUS * scale)
        for rid in world.robot_ids:
            x, y, yaw = world.pose_of(rid)  # type: ignore[attr-defined]
            u, v = px(x, y)
            d.ellipse([u - rr, v - rr, u + rr, v + rr], outline=(90, 140, 255), width=2)
            d.line([u, v, u + rr * math.cos(yaw), v - rr * math.sin(yaw)], fill=(255, 160, 30))
        return np.asarray(img)

    def _overlay(self, rgb: np.ndarray, now: int) -> np.ndarray:
        from PIL import Image, ImageDraw

        info = ProgressInfo.of(self.run, now)
        step = f"{info.step}/{info.steps}" if info.steps else "-"
        text = (
            f"t {now * self.run.world.dt:7.1f} s   step {step}   "
            f"delivered {info.deliveries}   laid {info.bricks_laid}/{info.bricks_goal}"
        )
        img = Image.fromarray(np.ascontiguousarray(rgb[..., :3]))
        d = ImageDraw.Draw(img)
        box = d.textbbox((6, 4), text)
        d.rectangle([box[0] - 4, box[1] - 3, box[2] + 4, box[3] + 3], fill=(0, 0, 0))
        d.text((6, 4), text, fill=(255, 255, 255))
        return np.asarray(img)
