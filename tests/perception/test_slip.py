"""Wheel-slip detection: yaw disagreement with the gyro, pushing with the bumper pressed, tag
fixes that did not move as far as the wheels claimed; latching and release; the pipeline keeping
its estimate put while the wheels slip."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pgswarm.perception.localization import LocalizationError, PoseFilter
from pgswarm.perception.pipeline import PerceptionPipeline
from pgswarm.perception.slip import SlipConfig, SlipDetector
from pgswarm.perception.tag_map import TagMap
from pgswarm.robot import Imu, Odometry, SensorError

DT = 0.02


def test_agreeing_wheels_and_gyro_are_no_slip() -> None:
    det = SlipDetector()
    for _ in range(200):
        assert not det.update((0.005, 0.0, 0.01), 0.011, DT, bumper=False)
    assert det.count == 0 and det.seconds == 0.0


def test_yaw_disagreement_flags_slip_then_clears_after_hold() -> None:
    cfg = SlipConfig()
    det = SlipDetector(cfg)
    flags = [det.update((0.0, 0.0, 0.02), 0.0, DT, bumper=False) for _ in range(25)]
    assert not flags[0] and all(flags[5:])  # smoothed: not on the first sample
    assert det.reason == "spin" and det.stuck and det.count == 1  # the gyro says still
    calm = [det.update((0.0, 0.0, 0.0), 0.0, DT, bumper=False) for _ in range(100)]
    assert calm[0] and not calm[-1]  # held, then released
    released = calm.index(False)
    assert released * DT >= cfg.hold - 0.2  # the hold outlasts the smoothing's decay
    assert det.count == 1


def test_partial_skid_is_slip_but_not_stuck() -> None:
    det = SlipDetector()
    for _ in range(25):  # the wheels say 1.5 rad/s, the base turns at 0.9
        det.update((0.004, 0.0, 0.03), 0.018, DT, bumper=False)
    assert det.slipping and det.reason == "yaw" and not det.stuck


def test_push_latches_until_the_wheels_reverse() -> None:
    det = SlipDetector()
    assert det.update((0.006, 0.0, 0.0), 0.0, DT, bumper=True)
    assert det.reason == "push" and det.latched and det.stuck
    for _ in range(200):  # bumper bouncing, wheels still pushing: stays latched
        assert det.update((0.006, 0.0, 0.0), 0.0, DT, bumper=False)
    assert det.update((-0.004, 0.0, 0.0), 0.0, DT, bumper=True)  # bumper still pressed: kept
    assert not det.update((-0.004, 0.0, 0.0), 0.0, DT, bumper=False)  # backing away: released
    assert not det.slipping and not det.latched and det.count == 1


def test_tag_fixes_that_did_not_move_flag_slip_and_agreeing_ones_release_it() -> None:
    det = SlipDetector()
    assert det.fix((0.0, 0.0)) is None  # the first fix has nothing to compare with
    for _ in range(25):  # the wheels claim 15 cm
        det.update((0.006, 0.0, 0.0), 0.0, DT, bumper=False)
    claim = det.fix((0.005, 0.0))  # the tags say 5 mm
    assert claim == pytest.approx(0.15)
    assert det.slipping and det.reason == "tags"
    for _ in range(25):  # the wheels claim 15 cm and the tags agree
        det.update((0.006, 0.0, 0.0), 0.0, DT, bumper=False)
    assert det.fix((0.15, 0.0)) is None
    for _ in range(40):
        det.update((0.006, 0.0, 0.0), 0.0, DT, bumper=False)
    assert not det.slipping


def test_filter_with_gyro_takes_the_heading_from_the_gyro() -> None:
    f = PoseFilter(np.zeros(3), np.array([0.01, 0.01, 0.01]))
    f.predict(np.array([0.1, 0.0, 0.5]), gyro_yaw=0.05, dt=0.1)
    assert f.mean[2] == pytest.approx(0.05)
    assert f.mean[0] == pytest.approx(0.1)
    plain = PoseFilter(np.zeros(3), np.array([0.01, 0.01, 0.01]))
    plain.predict(np.array([0.1, 0.0, 0.05]))
    assert f.std[2] < plain.std[2]  # a gyro heading is trusted more than a wheel one


def test_filter_when_stuck_keeps_the_position_and_widens_it() -> None:
    f = PoseFilter(np.array([1.0, 2.0, 0.3]), np.array([0.01, 0.01, 0.01]))
    f.predict(np.array([0.2, 0.0, 0.0]), gyro_yaw=0.0, dt=0.5, stuck=True)
    np.testing.assert_allclose(f.mean, [1.0, 2.0, 0.3])
    assert f.std[0] > 0.1  # the 20 cm the wheels claimed is now uncertainty


def test_filter_during_slip_keeps_the_increment_but_distrusts_it() -> None:
    f = PoseFilter(np.zeros(3), np.array([0.01, 0.01, 0.01]))
    f.predict(np.array([0.2, 0.0, 0.0]), gyro_yaw=0.0, dt=0.5, slip=True)
    np.testing.assert_allclose(f.mean, [0.2, 0.0, 0.0])
    assert f.std[0] > 0.1


@pytest.mark.parametrize(
    ("motion", "gyro_yaw", "dt"),
    [((math.nan, 0.0, 0.0), None, 0.0), ((0.0, 0.0, 0.0), math.nan, 0.02), ((0, 0, 0), 0.0, -1.0)],
)
def test_filter_refuses_bad_increments(
    motion: tuple[float, float, float], gyro_yaw: float | None, dt: float
) -> None:
    f = PoseFilter(np.zeros(3))
    with pytest.raises(LocalizationError):
        f.predict(np.array(motion), gyro_yaw=gyro_yaw, dt=dt)
    np.testing.assert_array_equal(f.mean, np.zeros(3))


def _ticks(pipeline: PerceptionPipeline, v: float, w: float, gyro: float, n: int) -> None:
    """n ticks in which the wheels claim (v [m/s], w [rad/s]) and the gyro reads ``gyro``."""
    x, y, yaw = pipeline.last_odometry if pipeline.last_odometry is not None else (0.0, 0.0, 0.0)
    t = pipeline._odom_stamp or 0.0
    for _ in range(n):
        t += DT
        x, y, yaw = x + v * DT * math.cos(yaw), y + v * DT * math.sin(yaw), yaw + w * DT
        pipeline.tick(Odometry((x, y, yaw), (v, w), t), None, imu=Imu(gyro, t), bumper=(False,) * 3)


def test_pipeline_keeps_its_estimate_while_the_wheels_spin() -> None:
    start = np.array([0.5, -0.2, 1.0])
    pipeline = PerceptionPipeline(TagMap({}, {}), start)
    _ticks(pipeline, 0.0, 0.0, 0.0, 5)
    assert not pipeline.slipping
    _ticks(pipeline, 0.3, 1.5, 0.0, 100)  # wheels: 0.6 m and 3 rad; gyro: still
    assert pipeline.slipping and pipeline.stuck and pipeline.slip_count == 1
    assert np.hypot(*(pipeline.pose[:2] - start[:2])) < 0.03
    assert abs(pipeline.pose[2] - start[2]) < 0.01
    # Agreeing wheels and gyro move it again.
    _ticks(pipeline, 0.2, 0.0, 0.0, 100)
    assert not pipeline.slipping
    assert np.hypot(*(pipeline.pose[:2] - start[:2])) > 0.2


def test_pipeline_refuses_a_nan_gyro_reading() -> None:
    pipeline = PerceptionPipeline(TagMap({}, {}), np.zeros(3))
    with pytest.raises(SensorError, match="yaw_rate"):
        pipeline.tick(Odometry((0.0, 0.0, 0.0), (0.0, 0.0), 0.0), None, imu=Imu(math.nan, 0.0))
