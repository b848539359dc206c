"""One robot of a twin :class:`~pgswarm.sim.scene.Scene` behind the one robot interface.

:class:`TwinRobot` implements :class:`pgswarm.robot.Robot` for the MuJoCo twin. Commands are
validated by the base class (NaN rejected, limits clamped) and only *recorded* here; the robot
turns them into actuator targets once per control tick in :meth:`TwinRobot.apply`, the way the
real controllers do:

- base twist -> wheel velocity targets, the twist ramped toward the command within the
  acceleration limits of :data:`pgswarm.robot.BASE_LIMITS` (per control tick);
- arm and pan/tilt targets -> position targets rate-limited to :data:`ARM_VELOCITY_LIMIT`
  (pi rad/s, which MuJoCo does not enforce itself);
- gripper opening (finger distance 30-74 mm) -> ``gripper`` actuator (left finger position =
  opening / 2 [m]), rate-limited to :data:`FINGER_SPEED`.

Sensors: :meth:`camera` renders RGB-D lazily (only when asked, at most ``camera_rate`` frames per
simulated second, at a configurable resolution); :meth:`odometry` integrates the wheel encoders
(not ground truth: it drifts like a real Kobuki's); :meth:`imu` samples the MuJoCo ``gyro``
sensor (site ``imu`` on the base) at the Kobuki's rate with white noise and a slowly drifting bias
(:class:`GyroModel`, drawn from the robot's own seeded generator) and integrates its yaw on board
as the Kobuki does; :meth:`joint_states` reads the joint sensors; :meth:`time` is the scene's
simulated time.

Ground truth reaches callers only through the methods named ``oracle_*``. They are for the
oracle perception level, benchmarks and tests, never for code that must run on hardware.

Stepping: a runner calls :func:`step_robots` (or, per robot, :meth:`TwinRobot.apply` before
``scene.step`` and :meth:`TwinRobot.sense` after it).
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np

from pgswarm.core.geometry import to_local, wrap
from pgswarm.errors import PgswarmError
from pgswarm.facts import (
    ARM_JOINTS,
    ARM_VELOCITY_LIMIT,
    GRIPPER_CLOSED,
    GRIPPER_OPEN,
    WHEEL_RADIUS,
    WHEEL_SEPARATION,
)
from pgswarm.models import wheel_speeds
from pgswarm.robot import (
    BASE_LIMITS,
    BaseLimits,
    CameraFrame,
    Imu,
    JointStates,
    Odometry,
    Robot,
)
from pgswarm.sim.scene import Scene

__all__ = ["FINGER_SPEED", "JOINT_NAMES", "KOBUKI_GYRO", "GyroModel", "TwinRobot", "step_robots"]

FINGER_SPEED: float = 1.0
"""Rate limit of each finger's position target [m/s] (URDF finger velocity limit)."""

JOINT_NAMES: tuple[str, ...] = (
    "left_wheel",
    "right_wheel",
    *ARM_JOINTS,
    "left_finger",
    "right_finger",
    "pan",
    "tilt",
)
"""Joints reported by :meth:`TwinRobot.joint_states`, in this order."""


@dataclass(frozen=True)
class GyroModel:
    """Noise of the base's yaw-rate gyro (what :meth:`TwinRobot.imu` adds to MuJoCo's exact one).

    rate: samples per second [Hz]; noise_density: white rate noise [rad/s/sqrt(Hz)] over
    bandwidth [Hz] (per-sample std = noise_density * sqrt(bandwidth)); bias_std: std of the
    residual bias left after the at-rest calibration, drawn once per reset [rad/s]; bias_walk:
    bias random walk [rad/s/sqrt(s)]; full_scale: the reading saturates at +-full_scale [rad/s].
    The figures are in ``assets/models/locobot_px100/README.md`` with their sources.
    """

    rate: float = 50.0
    noise_density: float = math.radians(0.03)
    bandwidth: float = 25.0
    bias_std: float = math.radians(0.05)
    bias_walk: float = math.radians(0.005)
    full_scale: float = math.radians(110.0)

    @property
    def sample_std(self) -> float:
        """Std of the white noise of one sample [rad/s]."""
        return self.noise_density * math.sqrt(self.bandwidth)


KOBUKI_GYRO = GyroModel()
"""The Kobuki's gyro: 50 Hz, 110 deg/s full scale (Kobuki specification); noise and bias are
datasheet-class assumptions for a MEMS rate gyro (README, "Gyro")."""


def _toward(current: float, target: float, max_step: float) -> float:
    """current moved toward target by at most max_step (>= 0)."""
    return current + min(max(target - current, -max_step), max_step)


class TwinRobot(Robot):
    """The robot ``name`` of ``scene`` as a :class:`pgswarm.robot.Robot`.

    Args:
        scene: the twin world (shared by every robot in it).
        name: robot name in the scene (``r0``, ``r1``, ...).
        camera_resolution: (width, height) of rendered frames [px], at most the scene's
            offscreen buffer.
        camera_rate: most frames per simulated second [Hz]; :meth:`camera` returns the cached
            frame until 1 / camera_rate has passed.
        depth: render the aligned depth image too.
        limits: base speed and acceleration limits.
        gyro: the gyro's noise model, or None for a robot without one (:meth:`imu` -> None).
        rng: the generator of the gyro's noise (None: one seeded from the scene's seed and the
            robot's name, so a run is reproducible and robots do not share noise).
    """

    def __init__(
        self,
        scene: Scene,
        name: str,
        camera_resolution: tuple[int, int] = (320, 240),
        camera_rate: float = 15.0,
        depth: bool = True,
        limits: BaseLimits = BASE_LIMITS,
        gyro: GyroModel | None = KOBUKI_GYRO,
        rng: np.random.Generator | None = None,
    ):
        super().__init__(name)
        if not (math.isfinite(camera_rate) and camera_rate > 0):
            raise PgswarmError(f"camera_rate must be a positive number [Hz], got {camera_rate!r}")
        self.scene = scene
        self.index = scene.robot(name)
        self.limits = limits
        self.camera_resolution = camera_resolution
        self.camera_rate = camera_rate
        self.depth = depth
        model = scene.model
        prefix = f"{name}/"
        self._sensor = {
            s: int(model.sensor_adr[model.sensor(prefix + s).id])
            for s in ("left_wheel_encoder", "right_wheel_encoder")
        }
        self._jpos = {
            j: int(model.sensor_adr[model.sensor(f"{prefix}{j}_pos").id]) for j in JOINT_NAMES
        }
        self._jvel = {
            j: int(model.sensor_adr[model.sensor(f"{prefix}{j}_vel").id]) for j in JOINT_NAMES
        }
        self.gyro = gyro
        self._rng = rng or np.random.default_rng((int(scene.seed), zlib.crc32(name.encode())))
        self._gyro_adr = int(model.sensor_adr[model.sensor(prefix + "gyro").id])
        self._bumper_geom = int(model.geom(prefix + "bumper_collision").id)
        self._floor_geom = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
        self._renderer: object | None = None
        self.reset()

    # Lifecycle -----------------------------------------------------------------
    def reset(self) -> None:
        """Forget commands and odometry; targets := the scene's current actuator targets.
        Call after ``scene.reset()``."""
        ctrl = self.scene.data.ctrl
        act = self.index.actuators
        self._twist_cmd = (0.0, 0.0)
        self._twist = (0.0, 0.0)
        self._arm_cmd = {j: float(ctrl[act[j]]) for j in ARM_JOINTS}
        self._arm_target = dict(self._arm_cmd)
        self._finger_cmd = float(ctrl[act["gripper"]])
        self._finger_target = self._finger_cmd
        self._pan_tilt_cmd = (float(ctrl[act["pan"]]), float(ctrl[act["tilt"]]))
        self._pan_tilt_target = self._pan_tilt_cmd
        self._odom_pose = np.zeros(3)
        self._odom_twist = (0.0, 0.0)
        self._enc = self._encoders()
        self._enc_time = self.scene.time
        self._frame: CameraFrame | None = None
        self._imu: Imu | None = None
        self._imu_yaw = 0.0
        self._gyro_bias = (
            0.0 if self.gyro is None else float(self._rng.normal(0, self.gyro.bias_std))
        )

    def close(self) -> None:
        """Free the camera's GL context (if one was made)."""
        if self._renderer is not None:
            self._renderer.close()  # type: ignore[attr-defined]
            self._renderer = None

    # Backend hooks (called after validation) -------------------------------------
    def _send_twist(self, linear: float, angular: float) -> None:
        self._twist_cmd = (linear, angular)

    def _send_arm(self, targets: dict[str, float]) -> None:
        self._arm_cmd.update(targets)

    def _send_gripper(self, opening: float) -> None:
        self._finger_cmd = min(max(opening / 2.0, GRIPPER_CLOSED), GRIPPER_OPEN)

    def _send_pan_tilt(self, pan: float, tilt: float) -> None:
        self._pan_tilt_cmd = (pan, tilt)

    # Control tick ----------------------------------------------------------------
    def apply(self, dt: float) -> None:
        """Advance the command ramps by one control tick and write the actuator targets.

        dt: control period [s] (the time until the next :meth:`apply`).
        """
        if not (math.isfinite(dt) and dt > 0):
            raise PgswarmError(f"control period dt must be a positive number [s], got {dt!r}")
        lim = self.limits
        v = _toward(self._twist[0], self._twist_cmd[0], lim.linear_accel * dt)
        w = _toward(self._twist[1], self._twist_cmd[1], lim.angular_accel * dt)
        self._twist = (v, w)
        left, right = wheel_speeds(v, w)
        step = ARM_VELOCITY_LIMIT * dt
        for j in ARM_JOINTS:
            self._arm_target[j] = _toward(self._arm_target[j], self._arm_cmd[j], step)
        self._finger_target = _toward(self._finger_target, self._finger_cmd, FINGER_SPEED * dt)
        pan = _toward(self._pan_tilt_target[0], self._pan_tilt_cmd[0], step)
        tilt = _toward(self._pan_tilt_target[1], self._pan_tilt_cmd[1], step)
        self._pan_tilt_target = (pan, tilt)
        ctrl = self.scene.data.ctrl
        act = self.index.actuators
        ctrl[act["left_wheel"]] = left
        ctrl[act["right_wheel"]] = right
        for j in ARM_JOINTS:
            ctrl[act[j]] = self._arm_target[j]
        ctrl[act["gripper"]] = self._finger_target
        ctrl[act["pan"]] = pan
        ctrl[act["tilt"]] = tilt

    def sense(self) -> None:
        """Integrate the wheel encoders since the last call into the odometry (call after each
        physics step or control tick; midpoint rule over the interval)."""
        enc = self._encoders()
        dl = (enc[0] - self._enc[0]) * WHEEL_RADIUS
        dr = (enc[1] - self._enc[1]) * WHEEL_RADIUS
        now = self.scene.time
        elapsed = now - self._enc_time
        self._enc, self._enc_time = enc, now
        ds = 0.5 * (dl + dr)
        dyaw = (dr - dl) / WHEEL_SEPARATION
        x, y, yaw = self._odom_pose
        mid = yaw + 0.5 * dyaw
        self._odom_pose = np.array(
            [x + ds * math.cos(mid), y + ds * math.sin(mid), wrap(yaw + dyaw)]
        )
        if elapsed > 0:
            self._odom_twist = (ds / elapsed, dyaw / elapsed)
        self._sample_gyro()

    def _sample_gyro(self) -> None:
        """Take a gyro sample if 1 / rate has passed since the last one: MuJoCo's yaw rate (z of
        the ``gyro`` sensor, site frame = base frame) + bias + white noise, saturated; the
        on-board yaw integrates the samples (trapezoid rule), as the Kobuki's does."""
        g = self.gyro
        if g is None:
            return
        now = self.scene.time
        last = self._imu
        if last is not None and now - last.stamp < 1.0 / g.rate - 1e-9:
            return
        dt = 0.0 if last is None else now - last.stamp
        if dt > 0:
            self._gyro_bias += g.bias_walk * math.sqrt(dt) * float(self._rng.normal())
        true_rate = float(self.scene.data.sensordata[self._gyro_adr + 2])
        noisy = true_rate + self._gyro_bias + g.sample_std * float(self._rng.normal())
        rate = min(max(noisy, -g.full_scale), g.full_scale)
        if last is not None:
            self._imu_yaw = wrap(self._imu_yaw + 0.5 * (last.yaw_rate + rate) * dt)
        self._imu = Imu(yaw_rate=rate, stamp=now, yaw=self._imu_yaw)

    def _encoders(self) -> tuple[float, float]:
        data = self.scene.data.sensordata
        return float(data[self._sensor["left_wheel_encoder"]]), float(
            data[self._sensor["right_wheel_encoder"]]
        )

    # Sensors -----------------------------------------------------------------------
    def camera(self) -> CameraFrame | None:
        """RGB-D from the robot's ``camera``, rendered now if the last frame is older than
        1 / camera_rate [s] of simulated time, else the cached frame. Needs a GL backend
        (``MUJOCO_GL=egl`` on headless machines)."""
        now = self.scene.time
        if self._frame is not None and now - self._frame.stamp < 1.0 / self.camera_rate - 1e-9:
            return self._frame
        from pgswarm.sim.render import Renderer, camera_matrix

        width, height = self.camera_resolution
        if self._renderer is None:
            self._renderer = Renderer(self.scene.model, width, height)
        renderer: Renderer = self._renderer  # type: ignore[assignment]
        rgb = renderer.rgb(self.scene.data, self.index.camera)
        depth = renderer.depth(self.scene.data, self.index.camera) if self.depth else None
        joints = self.joint_states().position
        self._frame = CameraFrame(
            rgb=rgb,
            depth=depth,
            intrinsics=camera_matrix(self.scene.model, self.index.camera, width, height),
            stamp=now,
            pan=joints["pan"],
            tilt=joints["tilt"],
        )
        return self._frame

    def odometry(self) -> Odometry:
        """Wheel odometry integrated from the encoders since :meth:`reset` (starts at 0, 0, 0)."""
        x, y, yaw = (float(v) for v in self._odom_pose)
        return Odometry(pose=(x, y, yaw), twist=self._odom_twist, stamp=self._enc_time)

    def _read_imu(self) -> Imu | None:
        """The newest gyro sample (None without a gyro or before the first :meth:`sense`); yaw
        starts at 0 at :meth:`reset`, like the odometry."""
        return self._imu

    def joint_states(self) -> JointStates:
        """Positions [rad or m] and velocities of :data:`JOINT_NAMES` from the joint sensors."""
        data = self.scene.data.sensordata
        return JointStates(
            position={j: float(data[a]) for j, a in self._jpos.items()},
            velocity={j: float(data[a]) for j, a in self._jvel.items()},
            stamp=self.scene.time,
        )

    def time(self) -> float:
        """Simulated time [s]."""
        return self.scene.time

    @property
    def arm_targets(self) -> dict[str, float]:
        """The rate-limited arm position targets sent to the actuators this tick [rad]."""
        return dict(self._arm_target)

    # Ground truth (oracle only) ------------------------------------------------------
    def oracle_pose(self) -> np.ndarray:
        """ORACLE: (3,) true x, y [m], yaw [rad] of the base in the world. Not available on a
        real robot; for oracle perception, benchmarks and tests only."""
        return self.scene.robot_pose(self.name)

    def bumper(self) -> tuple[bool, bool, bool]:
        """The bumper skirt touching anything but the floor, by where round the base the contact
        is: left (30..90 deg from ahead), centre (within 30 deg), right (-90..-30 deg); like the
        Kobuki's three switches, the back half has none."""
        data = self.scene.data
        body = self.index.body
        x, y = data.xpos[body][:2]
        rot = data.xmat[body]  # row-major 3x3: the body's x axis is column 0
        yaw = math.atan2(rot[3], rot[0])
        pressed = [False, False, False]
        for k in range(data.ncon):
            c = data.contact[k]
            geoms = (int(c.geom1), int(c.geom2))
            if self._bumper_geom not in geoms or self._floor_geom in geoms:
                continue
            bearing = wrap(math.atan2(c.pos[1] - y, c.pos[0] - x) - yaw)
            if abs(bearing) > math.pi / 2:
                continue
            pressed[
                0 if bearing > math.radians(30) else 2 if bearing < -math.radians(30) else 1
            ] = True
        return (pressed[0], pressed[1], pressed[2])

    def oracle_brick(self, brick: str) -> np.ndarray:
        """ORACLE: true pose of ``brick`` in this robot's base frame: (4,) x, y, z [m] of its
        centre and the yaw of its long (y) axis [rad]. Not available on a real robot."""
        x, y, yaw = self.oracle_pose()
        pose = self.scene.brick_pose(brick)
        mat = np.zeros(9)
        mujoco.mju_quat2Mat(mat, pose[3:7])
        axis = mat.reshape(3, 3)[:, 1]
        brick_yaw = math.atan2(axis[1], axis[0]) - yaw
        local = to_local((x, y, yaw), (pose[0], pose[1]))
        return np.array([*local, pose[2], wrap(brick_yaw)])

    def commands(self) -> dict[str, tuple[float, ...]]:
        """The latest validated commands (what a recorder publishes as the command topics):
        ``twist`` (v [m/s], w [rad/s]), ``arm`` (ARM_JOINTS order [rad]), ``gripper``
        (finger opening [m]), ``pan_tilt`` [rad]."""
        return {
            "twist": self._twist_cmd,
            "arm": tuple(self._arm_cmd[j] for j in ARM_JOINTS),
            "gripper": (2.0 * self._finger_cmd,),
            "pan_tilt": self._pan_tilt_cmd,
        }


def step_robots(scene: Scene, robots: Sequence[TwinRobot], dt: float) -> None:
    """One control tick of ``dt`` [s] for every robot: apply commands, step the physics
    round(dt / scene.dt) times, integrate the odometry."""
    n = max(1, round(dt / scene.dt))
    for robot in robots:
        robot.apply(n * scene.dt)
    scene.step(n)
    for robot in robots:
        robot.sense()
