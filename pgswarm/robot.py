"""The one seam between behaviours/perception and a robot backend (twin, hardware, replay).

Sensors come in as :class:`CameraFrame`, :class:`Odometry`, :class:`JointStates` and (where the
base has a gyro) :class:`Imu`; commands go
out through :class:`Robot`'s methods. Backends implement :class:`Robot`; nothing above this
module asks which backend it talks to.

Command validation (the same on every backend): a NaN or infinite value, a wrong length or an
unknown joint raises :class:`CommandError`; finite values beyond a limit are clamped to the limit
(what the real controllers do), and the clamp is reported in ``Robot.last_clamped``.
Limits are the LoCoBot PX100's, from ../shared/reference/locobot_px100.md.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

from pgswarm.errors import PgswarmError, choices
from pgswarm.facts import ARM_BASE, ARM_JOINTS, ARM_LIMITS, GRIPPER_OPENING, PAN_TILT_LIMITS

__all__ = [
    "ARM_BASE",
    "ARM_JOINTS",
    "ARM_LIMITS",
    "BASE_LIMITS",
    "GRIPPER_OPENING",
    "PAN_TILT_LIMITS",
    "BaseLimits",
    "CameraFrame",
    "CommandError",
    "Imu",
    "JointStates",
    "Odometry",
    "Robot",
    "SensorError",
    "check_imu",
    "clamp_arm",
    "clamp_pan_tilt",
    "clamp_twist",
]


@dataclass(frozen=True)
class BaseLimits:
    """Kobuki base limits: speeds [m/s, rad/s] and accelerations [m/s^2, rad/s^2]."""

    linear: float = 0.46
    angular: float = 1.9
    linear_accel: float = 0.9
    angular_accel: float = 7.725


BASE_LIMITS = BaseLimits()


class CommandError(PgswarmError):
    """A command a robot cannot take (NaN, wrong shape, unknown joint)."""


class SensorError(PgswarmError):
    """A sensor reading a backend must not hand on (NaN or infinite values)."""


@dataclass(frozen=True)
class CameraFrame:
    """One RGB-D frame from the robot's camera, depth aligned to colour.

    rgb: (H, W, 3) uint8; depth: (H, W) float32 [m] (0 = no return) or None;
    intrinsics: (3, 3) camera matrix K [px]; stamp: time [s]; pan, tilt: tower angles at
    capture [rad].
    """

    rgb: np.ndarray
    depth: np.ndarray | None
    intrinsics: np.ndarray
    stamp: float
    pan: float
    tilt: float


@dataclass(frozen=True)
class Odometry:
    """Wheel odometry: pose (x [m], y [m], yaw [rad]) in the odometry frame, body twist
    (v [m/s], w [rad/s]), stamp [s]."""

    pose: tuple[float, float, float]
    twist: tuple[float, float]
    stamp: float


@dataclass(frozen=True)
class JointStates:
    """Joint positions [rad or m] and velocities by joint name, stamp [s]."""

    position: Mapping[str, float]
    velocity: Mapping[str, float]
    stamp: float


@dataclass(frozen=True)
class Imu:
    """The base's gyro: yaw_rate = angular velocity about the body z axis [rad/s]
    (counter-clockwise positive), stamp [s], and yaw [rad] (the heading the base integrates
    from its gyro on board, as the Kobuki does; None when the backend gives none)."""

    yaw_rate: float
    stamp: float
    yaw: float | None = None


def check_imu(imu: Imu) -> Imu:
    """``imu`` if every value is finite; raises :class:`SensorError` naming the field otherwise."""
    fields = {"yaw_rate": imu.yaw_rate, "stamp": imu.stamp}
    if imu.yaw is not None:
        fields["yaw"] = imu.yaw
    for key, value in fields.items():
        if not math.isfinite(value):
            raise SensorError(f"imu reading: {key} must be finite, got {value!r} ({imu})")
    return imu


def _finite(name: str, values: Sequence[float]) -> None:
    for v in values:
        if not math.isfinite(v):
            raise CommandError(f"{name}: every value must be finite, got {list(values)}")


def _clip(value: float, low: float, high: float) -> tuple[float, bool]:
    clipped = min(max(value, low), high)
    return clipped, clipped != value


def clamp_twist(
    linear: float, angular: float, limits: BaseLimits = BASE_LIMITS
) -> tuple[float, float, bool]:
    """Validate a base twist; returns (linear [m/s], angular [rad/s], clamped)."""
    _finite("base twist", (linear, angular))
    v, cv = _clip(linear, -limits.linear, limits.linear)
    w, cw = _clip(angular, -limits.angular, limits.angular)
    return v, w, cv or cw


def clamp_arm(targets: Mapping[str, float] | Sequence[float]) -> tuple[dict[str, float], bool]:
    """Validate arm targets by name or as 4 values in ARM_JOINTS order [rad]."""
    if not isinstance(targets, Mapping):
        values = list(targets)
        if len(values) != len(ARM_JOINTS):
            raise CommandError(
                f"arm command needs {len(ARM_JOINTS)} values {ARM_JOINTS}, got {values}"
            )
        targets = dict(zip(ARM_JOINTS, values, strict=True))
    unknown = set(targets) - set(ARM_JOINTS)
    if unknown:
        raise CommandError(
            f"unknown arm joint {sorted(unknown)[0]!r}; joints: {choices(ARM_JOINTS)}"
        )
    _finite("arm command", list(targets.values()))
    out: dict[str, float] = {}
    clamped = False
    for name, value in targets.items():
        out[name], c = _clip(float(value), *ARM_LIMITS[name])
        clamped |= c
    return out, clamped


def clamp_pan_tilt(pan: float, tilt: float) -> tuple[float, float, bool]:
    """Validate camera tower targets [rad]; returns (pan, tilt, clamped)."""
    _finite("pan/tilt command", (pan, tilt))
    p, cp = _clip(pan, *PAN_TILT_LIMITS["pan"])
    t, ct = _clip(tilt, *PAN_TILT_LIMITS["tilt"])
    return p, t, cp or ct


@dataclass
class _CommandLog:
    last_clamped: list[str] = field(default_factory=list)


class Robot(ABC):
    """A LoCoBot PX100 as behaviours and perception see it, whatever the backend.

    Subclasses implement the ``_send_*`` methods and the sensor reads; the public command methods
    validate first, so every backend rejects and clamps the same way.
    """

    def __init__(self, name: str):
        self.name = name
        self._log = _CommandLog()

    @property
    def last_clamped(self) -> list[str]:
        """Which commands of the latest call were clamped to a limit (empty when none)."""
        return self._log.last_clamped

    # Commands ------------------------------------------------------------------
    def set_base_twist(self, linear: float, angular: float) -> None:
        """Drive: linear [m/s] forward, angular [rad/s] counter-clockwise."""
        v, w, clamped = clamp_twist(linear, angular)
        self._log.last_clamped = ["base twist"] if clamped else []
        self._send_twist(v, w)

    def set_arm(self, targets: Mapping[str, float] | Sequence[float]) -> None:
        """Arm joint position targets [rad], by name or in ARM_JOINTS order."""
        out, clamped = clamp_arm(targets)
        self._log.last_clamped = ["arm"] if clamped else []
        self._send_arm(out)

    def set_gripper(self, opening: float) -> None:
        """Gripper finger distance target [m], within GRIPPER_OPENING (30-74 mm)."""
        _finite("gripper command", (opening,))
        value, clamped = _clip(float(opening), *GRIPPER_OPENING)
        self._log.last_clamped = ["gripper"] if clamped else []
        self._send_gripper(value)

    def open_gripper(self) -> None:
        self.set_gripper(GRIPPER_OPENING[1])

    def close_gripper(self) -> None:
        self.set_gripper(GRIPPER_OPENING[0])

    def set_pan_tilt(self, pan: float, tilt: float) -> None:
        """Camera tower targets [rad]; positive tilt looks down."""
        p, t, clamped = clamp_pan_tilt(pan, tilt)
        self._log.last_clamped = ["pan/tilt"] if clamped else []
        self._send_pan_tilt(p, t)

    # Backend hooks -------------------------------------------------------------
    @abstractmethod
    def _send_twist(self, linear: float, angular: float) -> None: ...

    @abstractmethod
    def _send_arm(self, targets: dict[str, float]) -> None: ...

    @abstractmethod
    def _send_gripper(self, opening: float) -> None: ...

    @abstractmethod
    def _send_pan_tilt(self, pan: float, tilt: float) -> None: ...

    # Sensors -------------------------------------------------------------------
    @abstractmethod
    def camera(self) -> CameraFrame | None:
        """The newest camera frame, or None when none has arrived yet."""

    @abstractmethod
    def odometry(self) -> Odometry:
        """The newest wheel odometry."""

    @abstractmethod
    def joint_states(self) -> JointStates:
        """The newest joint states (arm, fingers, pan, tilt, wheels)."""

    @abstractmethod
    def time(self) -> float:
        """The backend's clock [s] (simulated time in the twin, ROS time on hardware)."""

    def imu(self) -> Imu | None:
        """The newest gyro reading (validated: a NaN or infinite value raises
        :class:`SensorError`), or None for a robot without one / before the first reading."""
        reading = self._read_imu()
        return None if reading is None else check_imu(reading)

    def _read_imu(self) -> Imu | None:
        """Backend hook for :meth:`imu`; a backend without a gyro keeps this default (None)."""
        return None

    def bumper(self) -> tuple[bool, bool, bool]:
        """The base's bumper switches (left, centre, right) pressed now, as the Kobuki reports
        them (its BumperEvent). A backend without bumpers keeps this default: never pressed."""
        return (False, False, False)
