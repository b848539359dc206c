"""One short twin run at perception ``camera``, recorded once for the telemetry tests."""

from __future__ import annotations

from pathlib import Path

import pytest


@pytest.fixture(scope="session")
def camera_recording(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A 2-robot twin run, camera perception, 100 ticks (5 s), recorded (JPEG at 2 Hz)."""
    from pgswarm.runner import RunOptions, build, loop, summarise
    from pgswarm.telemetry.recorder import Recorder, RecordOptions

    path = tmp_path_factory.mktemp("camera") / "cam.mcap"
    built = build(
        RunOptions(
            "brick_layering", world="twin", agents=2, seed=0, max_ticks=100, perception="camera"
        )
    )
    recorder = Recorder(built, path, RecordOptions())
    built.hooks.append(recorder)
    outcome, ticks = loop(built)
    summarise(built, outcome, ticks)
    recorder.close(outcome, ticks)
    return path
