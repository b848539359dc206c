"""Wheel-slip detection: the wheels say the base moves, the gyro, the bumper or the tags say not.

Evidence, each tick (:meth:`SlipDetector.update`):

- yaw: the odometry's yaw rate and the gyro's differ by more than ``yaw_rate_threshold``
  (smoothed over ``smoothing`` seconds: one noisy sample is not a slip). Wheels skidding in a
  turn, spinning unevenly against a wall, or a robot pushed round, show here; when moreover the
  gyro says the base is still (smoothed |rate| under ``still_rate``), the wheels turn and the
  base does not: ``spin``;
- push: a bumper switch is pressed while the wheels claim more than ``push_speed`` forward
  (the base is against something and cannot be going where its wheels say);
- tags (:meth:`SlipDetector.fix`): between two tag fixes, the wheels claim more than
  ``fix_distance_ratio`` times the distance the fixes moved plus ``fix_margin``.

Yaw evidence holds the flag ``hold`` seconds (the wheels skid, yet the base may still be moving:
a user should distrust the odometry's translation, not drop it; after ``spin`` evidence
:attr:`SlipDetector.stuck` is true for as long). Push and tag evidence *latch* it (a robot stuck
against a wall stays stuck while its wheels keep pushing): it is released when the wheels reverse
(more than ``push_speed`` backward) with the bumper free, or when a tag fix moved as far as the
wheels claimed (at least 1 / ``fix_distance_ratio`` of a claim over ``fix_margin``). While latched,
:attr:`stuck` is true: the base is not going where its wheels say, drop their translation.
:attr:`count` counts slip episodes (rising edges of the flag), :attr:`seconds` the time spent
slipping.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from pgswarm.core.geometry import wrap

__all__ = ["SlipConfig", "SlipDetector"]


@dataclass(frozen=True)
class SlipConfig:
    """Thresholds of :class:`SlipDetector`: yaw_rate_threshold, still_rate [rad/s]; smoothing: time constant
    of the yaw-rate difference's low-pass [s]; push_speed [m/s]; fix_distance_ratio [-] and
    fix_margin [m] (tag evidence); hold [s]. The yaw threshold sits above the skid of ordinary
    driving: in the twin's localisation route (turns up to 1.2 rad/s) the smoothed difference
    peaks at ~0.32 rad/s."""

    yaw_rate_threshold: float = 0.4
    still_rate: float = 0.1
    smoothing: float = 0.1
    push_speed: float = 0.02
    fix_distance_ratio: float = 2.0
    fix_margin: float = 0.04
    hold: float = 0.5


class SlipDetector:
    """Decides, tick by tick, whether the wheel odometry can be trusted (see the module doc)."""

    def __init__(self, config: SlipConfig | None = None):
        self.config = config or SlipConfig()
        self.slipping = False
        self.count = 0
        self.seconds = 0.0
        self.reason = ""
        self._yaw_diff = 0.0
        self._since_evidence = math.inf
        self.latched = False
        self._gyro_abs = 0.0
        self._odom_since_fix = 0.0
        self._last_fix: tuple[float, float] | None = None

    @property
    def stuck(self) -> bool:
        """Push or tag evidence latched the flag: the base is not moving as the wheels claim."""
        return self.latched or (self.slipping and self.reason == "spin")

    def update(
        self,
        odom_motion: tuple[float, float, float],
        gyro_yaw: float | None,
        dt: float,
        bumper: bool,
    ) -> bool:
        """One tick: the odometry's body increment (dx [m], dy [m], dyaw [rad]), the gyro's yaw
        increment over the same interval [rad] (None: no gyro), the interval dt [s] and whether
        any bumper switch is pressed. Returns the slip flag for this tick."""
        cfg = self.config
        dx, dy, dyaw = odom_motion
        self._odom_since_fix += math.hypot(dx, dy)
        evidence = ""
        if dt > 0:
            if gyro_yaw is not None:
                diff = abs(wrap(dyaw - gyro_yaw)) / dt
                alpha = min(1.0, dt / cfg.smoothing) if cfg.smoothing > 0 else 1.0
                self._yaw_diff += alpha * (diff - self._yaw_diff)
                self._gyro_abs += alpha * (abs(gyro_yaw) / dt - self._gyro_abs)
                if self._yaw_diff > cfg.yaw_rate_threshold:
                    evidence = "spin" if self._gyro_abs < cfg.still_rate else "yaw"
            if bumper and dx / dt > cfg.push_speed:
                evidence = "push"
                self.latched = True
            elif self.latched and not bumper and dx / dt < -cfg.push_speed:
                self.latched = False
        self._evidence(evidence, dt)
        return self.slipping

    def fix(self, position: tuple[float, float]) -> float | None:
        """A tag fix's position (x, y) [m]. Returns the distance the wheels claimed since the
        previous fix [m] when that is slip evidence (far more than the fixes moved: the caller
        should widen its position uncertainty by it), else None."""
        out = None
        if self._last_fix is not None:
            moved = math.dist(position, self._last_fix)
            cfg = self.config
            claim = self._odom_since_fix
            if claim > cfg.fix_distance_ratio * moved + cfg.fix_margin:
                self.latched = True
                self._evidence("tags", 0.0)
                out = claim
            elif (
                self.latched and claim > cfg.fix_margin and moved * cfg.fix_distance_ratio >= claim
            ):
                self.latched = False
                self._evidence("", 0.0)
        self._last_fix = (float(position[0]), float(position[1]))
        self._odom_since_fix = 0.0
        return out

    def _evidence(self, reason: str, dt: float) -> None:
        if reason:
            self._since_evidence = 0.0
            self.reason = reason
        else:
            self._since_evidence += dt
        now = self.latched or self._since_evidence <= self.config.hold
        if now and not self.slipping:
            self.count += 1
        if now:
            self.seconds += dt
        self.slipping = now
