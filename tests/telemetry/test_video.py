"""--video: the MP4 decodes with the frame count and size asked for."""

from __future__ import annotations

from pathlib import Path

import av
import numpy as np
import pytest

from pgswarm.errors import ConfigError
from pgswarm.runner import RunOptions, build, loop, summarise
from pgswarm.telemetry.video import VideoRecorder


def _frames(path: Path) -> list[np.ndarray]:
    with av.open(str(path)) as container:
        return [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]


def test_a_flat_run_video_has_one_frame_per_period_and_the_end(tmp_path: Path) -> None:
    built = build(
        RunOptions("brick_layering", world="flat", layout="physical", agents=3, max_ticks=100)
    )
    path = tmp_path / "flat.mp4"
    video = VideoRecorder(built, path, rate=1.0, size=(321, 240))  # 1 Hz = every 5 ticks
    built.hooks.append(video)
    outcome, ticks = loop(built)
    summarise(built, outcome, ticks)  # after_run: the last frame, then the file is closed
    frames = _frames(path)
    assert ticks == 100 and len(frames) == video.frames == 21  # ticks 0, 5, .., 95 and 100
    assert frames[0].shape == (240, 320, 3)  # widths made even for yuv420p
    top = frames[-1][:14, :200].astype(int)
    assert top.max() - top.min() > 100  # the overlay's white text on black


def test_a_twin_video_from_the_overview_camera(tmp_path: Path) -> None:
    built = build(RunOptions("brick_layering", world="twin", agents=2, max_ticks=20))
    path = tmp_path / "twin.mp4"
    built.hooks.append(VideoRecorder(built, path, rate=10.0, size=(160, 120)))
    outcome, ticks = loop(built)
    summarise(built, outcome, ticks)
    frames = _frames(path)
    assert len(frames) == 11 and frames[0].shape == (120, 160, 3)  # 0.5 s every 0.1 s + end
    assert frames[5][60:].std() > 5  # a rendered arena, not a blank frame


def test_a_camera_that_is_not_there_is_a_named_error(tmp_path: Path) -> None:
    built = build(RunOptions("brick_layering", world="flat", agents=2, max_ticks=10))
    with pytest.raises(ConfigError, match="valid: overview"):
        VideoRecorder(built, tmp_path / "x.mp4", camera="r0")
