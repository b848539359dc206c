"""The pose EKF on simulated drives: accuracy with fixes, drift without, outliers, recovery."""

from __future__ import annotations

import numpy as np

from pgswarm.perception.localization import PoseFilter, relative_motion

DT = 0.05  # odometry period [s]
FIX_EVERY = 4  # tag fixes at 5 Hz


def _drive(seconds: float, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """True poses and wheel-odometry poses of a robot driving loops, (T, 3) each.

    Odometry has a 2 % scale error on distance, a heading bias and random noise, like wheel slip.
    """
    rng = np.random.default_rng(seed)
    n = int(seconds / DT)
    truth = np.zeros((n, 3))
    odom = np.zeros((n, 3))
    for k in range(1, n):
        v, w = 0.25, 0.4 * np.sin(0.05 * k * DT * 2 * np.pi) + 0.2
        th = truth[k - 1, 2]
        truth[k] = truth[k - 1] + [v * DT * np.cos(th), v * DT * np.sin(th), w * DT]
        vo = v * 1.02 + rng.normal(0, 0.01)
        wo = w + 0.01 + rng.normal(0, 0.02)
        tho = odom[k - 1, 2]
        odom[k] = odom[k - 1] + [vo * DT * np.cos(tho), vo * DT * np.sin(tho), wo * DT]
    return truth, odom


def _wrap(a: np.ndarray) -> np.ndarray:
    return (a + np.pi) % (2 * np.pi) - np.pi


def _run(
    truth: np.ndarray,
    odom: np.ndarray,
    fixes: bool,
    seed: int,
    outliers: float = 0.0,
    blackout: tuple[int, int] | None = None,
) -> tuple[np.ndarray, PoseFilter]:
    rng = np.random.default_rng(seed + 100)
    f = PoseFilter(truth[0], std=np.array([0.01, 0.01, 0.01]))
    est = np.zeros_like(truth)
    est[0] = f.mean
    for k in range(1, len(truth)):
        f.predict(relative_motion(odom[k - 1], odom[k]))
        dark = blackout is not None and blackout[0] <= k < blackout[1]
        if fixes and k % FIX_EVERY == 0 and not dark:
            z = truth[k] + rng.normal(0, [0.015, 0.015, np.radians(1.0)])
            if rng.random() < outliers:
                z = z + np.array([rng.uniform(0.5, 1.0), rng.uniform(-1.0, 1.0), 2.0])
            f.update(z)
        est[k] = f.mean
    return est, f


def _errors(est: np.ndarray, truth: np.ndarray) -> tuple[float, float]:
    pos = float(np.sqrt(np.mean(np.sum((est[:, :2] - truth[:, :2]) ** 2, axis=1))))
    yaw = float(np.degrees(np.sqrt(np.mean(_wrap(est[:, 2] - truth[:, 2]) ** 2))))
    return pos, yaw


def test_fixes_bound_the_error_that_odometry_alone_accumulates() -> None:
    truth, odom = _drive(120.0, seed=1)
    fused, _ = _run(truth, odom, fixes=True, seed=1)
    alone, _ = _run(truth, odom, fixes=False, seed=1)
    pos, yaw = _errors(fused, truth)
    drift_pos, _ = _errors(alone, truth)
    assert pos < 0.03 and yaw < 2.0, (pos, yaw)
    assert drift_pos > 5 * pos, (drift_pos, pos)


def test_outlier_fixes_are_rejected() -> None:
    truth, odom = _drive(60.0, seed=2)
    est, f = _run(truth, odom, fixes=True, seed=2, outliers=0.1)
    pos, yaw = _errors(est, truth)
    assert f.rejected > 0
    assert pos < 0.03 and yaw < 2.0, (pos, yaw)


def test_recovers_after_tags_are_occluded() -> None:
    truth, odom = _drive(90.0, seed=3)
    start, end = int(20 / DT), int(50 / DT)  # 30 s without a tag
    est, _ = _run(truth, odom, fixes=True, seed=3, blackout=(start, end))
    err = np.linalg.norm(est[:, :2] - truth[:, :2], axis=1)
    assert err[end - 1] > 0.1  # it drifted while blind
    assert np.max(err[end + int(5 / DT) :]) < 0.05  # and is back within 5 s of seeing tags


def test_relocalises_after_being_moved() -> None:
    truth, _ = _drive(30.0, seed=4)
    f = PoseFilter(truth[0], std=np.array([0.01, 0.01, 0.01]))
    kidnapped = truth[-1] + np.array([1.5, -1.0, 0.0])
    for _ in range(10):
        f.update(kidnapped)
    assert np.linalg.norm(f.mean[:2] - kidnapped[:2]) < 0.02
