"""Planar localisation: an extended Kalman filter fusing wheel odometry with AprilTag pose fixes.

State: (x [m], y [m], yaw [rad]) of the robot (base_footprint) in the world. Odometry enters as
the body-frame increment between two odometry readings (what wheel encoders integrate); tag
fixes enter as full planar pose measurements (:func:`~pgswarm.perception.extrinsics.
robot_pose_from_camera` of a tag-based camera pose). Fixes whose Mahalanobis distance exceeds a
chi-square gate are rejected as outliers (wrong tag decode, planar flip); when several
consecutive rejected fixes agree with one another and the filter does not, the filter has lost
track (wheel slip, a push) and re-initialises on them.

With a gyro, the heading increment of a prediction comes from the gyro (integrated yaw rate, with
its own noise: a scale error per radian and a random walk per second) instead of the wheels'
(which skid when turning); the wheels keep the translation. While the wheels slip
(:mod:`pgswarm.perception.slip`), the odometry translation's covariance is inflated by the
distance the wheels claimed; while the base is stuck (pushing against something), the
translation is also dropped, so the estimate stays put and the next tag fix decides.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pgswarm.core.geometry import wrap
from pgswarm.errors import PgswarmError

__all__ = ["LocalizationConfig", "LocalizationError", "PoseFilter", "relative_motion"]

# chi-square, 3 degrees of freedom, 99.9 %.
CHI2_3DOF_999 = 16.27


def _compose(pose: np.ndarray, motion: np.ndarray) -> np.ndarray:
    """Pose (x, y, yaw) moved by a body-frame increment (dx, dy, dyaw)."""
    c, s = np.cos(pose[2]), np.sin(pose[2])
    return np.array(
        [
            pose[0] + c * motion[0] - s * motion[1],
            pose[1] + s * motion[0] + c * motion[1],
            wrap(pose[2] + motion[2]),
        ]
    )


def relative_motion(previous: np.ndarray, current: np.ndarray) -> np.ndarray:
    """Body-frame increment between two odometry poses (x, y, yaw) -> (dx, dy, dyaw)."""
    dx, dy = current[0] - previous[0], current[1] - previous[1]
    c, s = np.cos(previous[2]), np.sin(previous[2])
    return np.array([c * dx + s * dy, -s * dx + c * dy, wrap(current[2] - previous[2])])


class LocalizationError(PgswarmError):
    """A filter input that cannot be used (NaN or infinite increment, negative interval)."""


@dataclass(frozen=True)
class LocalizationConfig:
    """Noise model. Odometry: std per metre travelled (translation [m/m], heading [rad/m]) and
    per radian turned [rad/rad]; fixes: position std [m] and heading std [rad].

    Gyro (used when a prediction has a gyro yaw increment): gyro_yaw_per_rad, heading std per
    radian turned [rad/rad] (scale error); gyro_yaw_per_sqrt_s, heading random walk
    [rad/sqrt(s)] (white noise, bias drift, and the error of integrating 50 Hz samples: in the
    twin, the yaw integrated from exact gyro samples wanders ~0.004 rad/sqrt(s) from the true
    one; 0.006 gave the lowest errors of 0.002-0.008 on benchmarks/bench_localization.py).
    slip_trans_factor: during slip, the std of the
    dropped translation is this times the distance the wheels claimed [m/m].
    """

    trans_per_m: float = 0.05
    yaw_per_m: float = 0.1
    yaw_per_rad: float = 0.1
    floor_std: float = 1e-4
    fix_position_std: float = 0.02
    fix_yaw_std: float = np.radians(2.0)
    gate: float = CHI2_3DOF_999
    relocalise_after: int = 5
    relocalise_spread: float = 0.05
    gyro_yaw_per_rad: float = 0.01
    gyro_yaw_per_sqrt_s: float = 0.006
    slip_trans_factor: float = 1.0


class PoseFilter:
    """EKF over (x, y, yaw).

    pose: (3,) initial estimate; std: (3,) its standard deviations [m, m, rad].
    """

    def __init__(
        self,
        pose: np.ndarray,
        std: np.ndarray | None = None,
        config: LocalizationConfig | None = None,
    ):
        self.config = config or LocalizationConfig()
        self.mean = np.array(pose, dtype=float)
        s = np.array([0.05, 0.05, 0.05]) if std is None else np.asarray(std, float)
        self.cov = np.diag(s**2)
        self.accepted = 0
        self.rejected = 0
        self._pending: list[np.ndarray] = []

    def predict(
        self,
        motion: np.ndarray,
        gyro_yaw: float | None = None,
        dt: float = 0.0,
        slip: bool = False,
        stuck: bool = False,
    ) -> None:
        """Apply a body-frame odometry increment (dx [m], dy [m], dyaw [rad]).

        gyro_yaw: the gyro's heading increment over the same interval [rad] (replaces the
        odometry's dyaw; None: no gyro); dt: the interval [s] (the gyro's random walk);
        slip: the wheels slip: the translation's std grows by slip_trans_factor times the
        distance claimed; stuck: the base is not moving whatever the wheels say: the translation
        is dropped too (and its std grown as for slip).
        """
        values = [float(v) for v in motion]
        extra = [dt] + ([] if gyro_yaw is None else [float(gyro_yaw)])
        if len(values) != 3 or not all(np.isfinite(values + extra)) or dt < 0:
            raise LocalizationError(
                f"predict needs a finite (dx, dy, dyaw) increment, a finite gyro yaw and dt >= 0,"
                f" got motion {values}, gyro_yaw {gyro_yaw!r}, dt {dt!r}"
            )
        dx, dy, dth = values
        cfg = self.config
        claimed = float(np.hypot(dx, dy))
        if stuck:
            dx = dy = 0.0
        if gyro_yaw is not None:
            dth = float(gyro_yaw)
        th = self.mean[2]
        c, s = np.cos(th), np.sin(th)
        self.mean = _compose(self.mean, np.array([dx, dy, dth]))
        # Rejected fixes waiting to confirm a relocalisation move along with the robot.
        self._pending = [_compose(p, np.array([dx, dy, dth])) for p in self._pending]
        f = np.array([[1.0, 0.0, -s * dx - c * dy], [0.0, 1.0, c * dx - s * dy], [0, 0, 1.0]])
        g = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        dist = float(np.hypot(dx, dy))
        trans_var = (cfg.trans_per_m * dist) ** 2 + cfg.floor_std**2
        if slip or stuck:
            trans_var += (cfg.slip_trans_factor * claimed) ** 2
        if gyro_yaw is None:
            yaw_var = (cfg.yaw_per_m * dist) ** 2 + (cfg.yaw_per_rad * abs(dth)) ** 2
        else:
            yaw_var = (cfg.gyro_yaw_per_rad * abs(dth)) ** 2 + cfg.gyro_yaw_per_sqrt_s**2 * dt
        q = np.diag([trans_var, trans_var, yaw_var + cfg.floor_std**2])
        self.cov = f @ self.cov @ f.T + g @ q @ g.T

    def inflate(self, position_std: float) -> None:
        """Widen the position uncertainty by ``position_std`` [m] in x and y (a motion the
        filter integrated turned out unreliable, e.g. wheel slip found by a tag fix)."""
        self.cov[0, 0] += position_std**2
        self.cov[1, 1] += position_std**2

    def update(self, fix: np.ndarray, std: np.ndarray | None = None) -> bool:
        """Fuse a planar pose fix (x, y, yaw); returns whether it was accepted.

        std: (3,) its standard deviations, or the configured fix noise when None.
        """
        cfg = self.config
        z = np.asarray(fix, dtype=float)
        s_fix = (
            np.array([cfg.fix_position_std, cfg.fix_position_std, cfg.fix_yaw_std])
            if std is None
            else np.asarray(std, float)
        )
        r = np.diag(s_fix**2)
        innovation = z - self.mean
        innovation[2] = wrap(innovation[2])
        s = self.cov + r
        d2 = float(innovation @ np.linalg.solve(s, innovation))
        if d2 > cfg.gate:
            self.rejected += 1
            self._pending.append(z)
            self._maybe_relocalise(r)
            return False
        gain = self.cov @ np.linalg.inv(s)
        self.mean = self.mean + gain @ innovation
        self.mean[2] = wrap(self.mean[2])
        i_kh = np.eye(3) - gain
        self.cov = i_kh @ self.cov @ i_kh.T + gain @ r @ gain.T  # Joseph form
        self.accepted += 1
        self._pending.clear()
        return True

    def _maybe_relocalise(self, r: np.ndarray) -> None:
        cfg = self.config
        if len(self._pending) < cfg.relocalise_after:
            return
        recent = np.array(self._pending[-cfg.relocalise_after :])
        spread = np.max(np.linalg.norm(recent[:, :2] - recent[-1, :2], axis=1))
        if spread <= cfg.relocalise_spread:
            self.mean = recent[-1].copy()
            self.cov = r.copy()
            self._pending.clear()

    @property
    def std(self) -> np.ndarray:
        """(3,) standard deviations of the estimate [m, m, rad]."""
        return np.sqrt(np.diag(self.cov))

    @property
    def pending(self) -> tuple[np.ndarray, ...]:
        """Rejected fixes waiting to confirm a relocalisation: copies, (3,) each [m, m, rad]."""
        return tuple(p.copy() for p in self._pending)

    def restore(self, mean: np.ndarray, cov: np.ndarray, pending: Sequence[np.ndarray]) -> None:
        """Put the filter in a recorded state: mean (3,), cov (3, 3), pending fixes (3,) each
        (e.g. a replay starting where a recording began)."""
        self.mean = np.array(mean, dtype=float)
        self.cov = np.array(cov, dtype=float)
        self._pending = [np.array(p, dtype=float) for p in pending]
