"""The wall-pushing case of ``benchmarks/bench_localization.py`` (slow: two 24.5 s twin drives
with camera perception): the gyro keeps the heading, the slip detector keeps the position far
closer than odometry + tags alone (issue #16; the benchmark prints the full table)."""

from __future__ import annotations

import math
from collections.abc import Callable
from types import ModuleType

import numpy as np
import pytest


@pytest.mark.slow
def test_wall_push_is_detected_and_the_estimate_does_not_drift(
    benchmark_module: Callable[[str], ModuleType],
) -> None:
    pytest.importorskip("mujoco")
    bench = benchmark_module("bench_localization")
    before = bench.run("wall", 20.0, 1, (320, 240), use_imu=False)
    after = bench.run("wall", 20.0, 1, (320, 240), use_imu=True)
    p0, y0 = before.errors()
    p1, y1 = after.errors()
    assert not before.slip.any()  # no gyro, no bumper: nothing to detect slip with
    assert after.slip_count >= 1 and after.slip.mean() > 0.5  # flagged for most of the push
    assert math.degrees(float(np.sqrt(np.mean(y1**2)))) < 1.0
    assert math.degrees(float(np.abs(y1).max())) < 2.0 < math.degrees(float(np.abs(y0).max()))
    assert p1.max() < 0.2 and p1.max() < p0.max() / 3
