"""A LoCoBot over ROS 2 (DDS): :class:`pgswarm.robot.Robot` for real robots and the served twin.

:class:`RosRobot` subscribes to the robot's sensors under its namespace, with the names and types
of the topic map (:mod:`pgswarm.hardware.topic_map`): odometry, joint states, colour image,
aligned depth, the colour camera_info and the base's IMU (optional: :meth:`imu` is None until
one arrives); and publishes the commands: the base twist, the arm
(``JointGroupCommand`` group ``arm``, 4 positions [rad] in ARM_JOINTS order), the camera tower
(group ``camera``: [pan, tilt] [rad]) and the gripper (``JointSingleCommand`` ``gripper``: PWM,
``+gripper_pwm`` opens, ``-gripper_pwm`` closes, the Interbotix default mode). Commands are
validated by :class:`~pgswarm.robot.Robot` (NaN refused, LoCoBot limits clamped) and the twist
is clamped again to the fleet's ``safety.max_linear`` / ``max_angular``.

Safety, all on the agent's side (a real robot's driver knows nothing of pgswarm):

- a watchdog thread sends a zero twist whenever the agent has not ticked (:meth:`RosRobot.beat`,
  called by every control tick, and every twist) for ``safety.watchdog`` seconds of ROS time
  (wall time on robots; with ``use_sim_time`` the twin's /clock, so an agent waiting in the
  twin's lock-step is not stalled, while one that stops ticking in a real-time twin is): a
  stalled or crashed agent stops its robot; :meth:`close` (run on exit, SIGINT, an exception) sends zero
  twists too;
- an e-stop topic (the fleet's ``network.estop_topic``, ``std_msgs/Bool``; true = stop, false =
  release) is handled when a message arrives (a DDS listener) and polled by the watchdog thread
  every half control period: on true the robot gets a zero twist at once and every later twist
  is replaced by zero (and arm, gripper and tower commands are dropped) until a false;
- stale sensors: :meth:`odometry`, :meth:`joint_states` and :meth:`camera` raise
  :class:`StaleSensorError` naming the topic, the age and the limit when their newest message is
  older than ``safety.stale_after`` (wall clock), and :meth:`wait_ready` names every topic still
  silent after ``safety.startup_timeout``.

Time: with ``network.use_sim_time`` (the twin) :meth:`time` is the newest ``/clock``, and
:meth:`wait_tick` blocks until the next one and the sensor messages stamped with it (the twin's
lock-step: :meth:`beat` with a stamp reports the tick handled on the tick topic); on real robots
it is the wall clock.

Ground truth exists only when a twin serves it (``/pgswarm/oracle``): :meth:`oracle_pose` and
:meth:`oracle_brick` raise :class:`StaleSensorError` on real robots. ``cyclonedds`` is imported by
the :class:`~pgswarm.hardware.dds.DdsNode` this robot is given, not by this module.
"""

from __future__ import annotations

import contextlib
import math
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from pgswarm.core.geometry import to_local, wrap
from pgswarm.errors import PgswarmError
from pgswarm.facts import ARM_JOINTS, GRIPPER_OPENING
from pgswarm.hardware.dds import DdsNode, take
from pgswarm.hardware.fleet import CameraIntrinsics, Network, Safety
from pgswarm.hardware.ros_types import ros_types, stamp_seconds, time_msg, yaw_of
from pgswarm.hardware.topic_map import TopicMap
from pgswarm.robot import CameraFrame, Imu, JointStates, Odometry, Robot

__all__ = ["CLOCK_TOPIC", "ORACLE_TOPIC", "RosRobot", "StaleSensorError"]

CLOCK_TOPIC = "/clock"
ORACLE_TOPIC = "/pgswarm/oracle"


class StaleSensorError(PgswarmError):
    """A sensor topic is silent (never heard, or older than the fleet's stale limit)."""


@dataclass
class _Latest:
    """The newest sample of one topic and when it was taken off the reader (monotonic [s])."""

    topic: str
    reader: Any
    sample: Any = None
    seen: float = -math.inf
    count: int = 0  # samples taken so far


class RosRobot(Robot):
    """The robot ``name`` (namespace ``namespace``) of a fleet, over DDS.

    node: the process's DDS participant; topics: the topic map; network, safety: the fleet's;
    camera: its calibration (used when no camera_info arrives, scaled to the image size);
    oracle: subscribe to the twin's ground truth too; clock: monotonic wall clock [s] (tests).
    """

    def __init__(
        self,
        node: DdsNode,
        name: str,
        namespace: str,
        topics: TopicMap,
        network: Network,
        safety: Safety,
        camera: CameraIntrinsics | None = None,
        oracle: bool = False,
        clock: Callable[[], float] = time.monotonic,
    ):
        super().__init__(name)
        self.node = node
        self.namespace = namespace
        self.topics = topics
        self.network = network
        self.safety = safety
        self.intrinsics = camera
        self._clock = clock
        T = ros_types()
        self._T = T

        def topic(key: str) -> str:
            return topics.name(key, namespace)

        def sub(key: str, depth: int = 1) -> _Latest:
            return _Latest(topic(key), node.reader(topic(key), topics.type(key), depth=depth))

        self._odom = sub("odometry")
        self._joints = sub("joint_states")
        self._image = sub("color_image")
        self._depth = sub("depth_image")
        self._info = sub("color_info")
        self._imu = sub("imu")
        self._sensors = [
            self._odom,
            self._joints,
            self._image,
            self._depth,
            self._info,
            self._imu,
        ]
        self._sim_clock: _Latest | None = None
        if network.use_sim_time:
            self._sim_clock = _Latest(
                CLOCK_TOPIC, node.reader(CLOCK_TOPIC, "rosgraph_msgs/msg/Clock", depth=1)
            )
        self._oracle: _Latest | None = None
        if oracle:
            self._oracle = _Latest(
                ORACLE_TOPIC, node.reader(ORACLE_TOPIC, "pgswarm_msgs/msg/Oracle", depth=1)
            )
        self._twist_w = node.writer(topic("base_twist"), topics.type("base_twist"))
        self._group_w = node.writer(
            topic("joint_group_command"), topics.type("joint_group_command")
        )
        self._single_w = node.writer(
            topic("joint_single_command"), topics.type("joint_single_command")
        )
        self._tick_w = node.writer("/" + network.tick_topic, "pgswarm_msgs/msg/Tick", depth=50)
        self.sent = {"twists": 0, "arms": 0, "grippers": 0, "pan_tilts": 0}
        """Messages published so far on each command topic."""
        self._lock = threading.Lock()
        self._now = 0.0  # the /clock time handled [s] (sim time)
        self._lockstep = False  # wait_tick alone advances the time once it is used
        # The watchdog's clock: ROS time (sim time from its own /clock reader with use_sim_time:
        # an agent waiting in lock-step is not stalled, as the twin waits for it too).
        self._wd_clock: Any = None
        if network.use_sim_time:
            self._wd_clock = node.reader(CLOCK_TOPIC, "rosgraph_msgs/msg/Clock", depth=1)
        self._wd_now = 0.0
        self._beat = self._watch_time()
        self._twist = (0.0, 0.0)
        self.estopped = False
        """The e-stop is engaged (latched until a false on the e-stop topic)."""
        self.watchdog_stops = 0
        """Zero twists the watchdog sent for a stalled agent."""
        self.estop_events: list[tuple[float, bool]] = []
        """(monotonic time [s], engaged) for every e-stop message handled."""
        self._frame: CameraFrame | None = None
        self._frame_key: tuple[int, int] | None = None
        self._estop_lock = threading.Lock()
        self._estop_reader = node.reader(
            "/" + network.estop_topic, "std_msgs/msg/Bool", depth=10, listener=_on_data(self)
        )
        self._closed = threading.Event()
        self._watchdog = threading.Thread(target=self._watch, name=f"watchdog-{name}", daemon=True)
        self._watchdog.start()

    # ------------------------------------------------------------------ plumbing
    def _poll(self, latest: _Latest) -> bool:
        samples = take(latest.reader, 64)
        if not samples:
            return False
        latest.sample = samples[-1]
        latest.seen = self._clock()
        latest.count += len(samples)
        return True

    def _poll_all(self) -> None:
        for s in self._sensors:
            self._poll(s)
        if self._oracle is not None:
            self._poll(self._oracle)
        if self._sim_clock is not None and self._poll(self._sim_clock):
            self._now = stamp_seconds(self._sim_clock.sample.clock)

    def _fresh(self, latest: _Latest) -> Any:
        self._poll(latest)
        if latest.sample is None:
            raise StaleSensorError(
                f"robot {self.name}: nothing received on {latest.topic} yet (is the driver "
                f"running, with the same ROS_DOMAIN_ID {self.network.domain_id} and DDS peers?)"
            )
        age = self._clock() - latest.seen
        if age > self.safety.stale_after:
            raise StaleSensorError(
                f"robot {self.name}: {latest.topic} is stale: last message {age:.2f} s ago, "
                f"limit safety.stale_after = {self.safety.stale_after} s"
            )
        return latest.sample

    def wait_ready(self, timeout: float | None = None, camera: bool = False) -> None:
        """Block until odometry and joint states (and /clock, camera and oracle when used)
        have arrived; raises :class:`StaleSensorError` naming the silent topics after
        ``timeout`` [s] (default ``safety.startup_timeout``)."""
        needed = [self._odom, self._joints]
        if camera:
            needed += [self._image, self._info]
        if self._sim_clock is not None:
            needed.append(self._sim_clock)
        if self._oracle is not None:
            needed.append(self._oracle)
        limit = self.safety.startup_timeout if timeout is None else timeout
        end = self._clock() + limit
        while True:
            self._poll_all()
            missing = [s.topic for s in needed if s.sample is None]
            if not missing:
                return
            if self._clock() > end:
                raise StaleSensorError(
                    f"robot {self.name}: no message within {limit:g} s on {', '.join(missing)} "
                    f"(DDS domain {self.network.domain_id}; is the driver or `pgswarm twin serve` "
                    "running with the same domain and DDS configuration?)"
                )
            time.sleep(0.005)

    def wait_tick(self, timeout: float = 10.0) -> float:
        """Sim time only: block until a /clock newer than the one handled, and until odometry
        and joint states (and the oracle) stamped with it have arrived; returns the new time
        [s]. Raises :class:`StaleSensorError` when no new clock comes within ``timeout`` [s]."""
        if self._sim_clock is None:
            raise PgswarmError("wait_tick needs network.use_sim_time (a twin serving /clock)")
        self._lockstep = True
        end = self._clock() + timeout
        last = self._now
        stamped = [self._odom, self._joints] + ([self._oracle] if self._oracle else [])
        while True:
            if self._poll(self._sim_clock):
                self._now = stamp_seconds(self._sim_clock.sample.clock)
            if self._now > last:
                for s in stamped:
                    self._poll(s)
                if all(
                    s.sample is not None
                    and stamp_seconds(s.sample.header.stamp) >= self._now - 1e-9
                    for s in stamped
                ):
                    return self._now
            if self._clock() > end:
                raise StaleSensorError(
                    f"robot {self.name}: no new {CLOCK_TOPIC} (and sensors stamped with it) "
                    f"within {timeout:g} s after t = {last:.3f} s: has the twin server stopped?"
                )
            time.sleep(0.0002)

    def beat(self, stamp: float | None = None, done: bool = False) -> None:
        """The agent is alive (called every control tick); with ``stamp`` (sim time [s]) also
        report the tick handled, with the command counts and whether the executive is
        ``done``, on the tick topic."""
        self._beat = self._watch_time()
        if stamp is not None:
            T = self._T
            self._tick_w.write(
                T.Tick(
                    header=T.Header(stamp=time_msg(stamp), frame_id=""),
                    robot=self.namespace,
                    done=done,
                    **self.sent,
                )
            )

    # ------------------------------------------------------------------ safety
    def _watch(self) -> None:
        period = self.safety.control_period / 2.0
        while not self._closed.wait(period):
            try:
                self._check_estop()
                if self._watch_time() - self._beat > self.safety.watchdog:
                    self._publish_twist(0.0, 0.0)
                    self.watchdog_stops += 1
                    self._beat = self._watch_time()  # at most one stop per watchdog period
            except Exception:  # the watchdog must outlive a DDS hiccup
                continue

    def _watch_time(self) -> float:
        """The watchdog's notion of now [s]: the newest /clock with use_sim_time, else the
        monotonic wall clock."""
        if self._wd_clock is None:
            return self._clock()
        for msg in take(self._wd_clock, 8):
            self._wd_now = max(self._wd_now, stamp_seconds(msg.clock))
        return max(self._wd_now, self._now)

    def _check_estop(self) -> None:
        reader = getattr(self, "_estop_reader", None)
        if reader is None:  # a message before the constructor finished
            return
        with self._estop_lock:
            for msg in take(reader, 16):
                engaged = bool(msg.data)
                self.estop_events.append((self._clock(), engaged))
                if engaged and not self.estopped:
                    self.estopped = True
                    self._publish_twist(0.0, 0.0)
                elif not engaged:
                    self.estopped = False

    def _publish_twist(self, v: float, w: float) -> None:
        T = self._T
        with self._lock:
            self._twist_w.write(T.Twist(T.Vector3(v, 0.0, 0.0), T.Vector3(0.0, 0.0, w)))
            self.sent["twists"] += 1

    def close(self) -> None:
        """Stop the robot (zero twists) and the watchdog. Safe to call twice."""
        if self._closed.is_set():
            return
        self._closed.set()
        for _ in range(3):
            self._publish_twist(0.0, 0.0)
        self._watchdog.join(timeout=1.0)

    def __enter__(self) -> RosRobot:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ commands
    def _send_twist(self, linear: float, angular: float) -> None:
        s = self.safety
        v = min(max(linear, -s.max_linear), s.max_linear)
        w = min(max(angular, -s.max_angular), s.max_angular)
        if (v, w) != (linear, angular) and "base twist" not in self._log.last_clamped:
            self._log.last_clamped = ["base twist"]
        self._beat = self._watch_time()
        self._check_estop()
        if self.estopped:
            v, w = 0.0, 0.0
        self._twist = (v, w)
        self._publish_twist(v, w)

    def _send_arm(self, targets: dict[str, float]) -> None:
        if self.estopped:
            return
        known = self._arm_now()
        known.update(targets)
        T = self._T
        self._group_w.write(T.JointGroupCommand("arm", [float(known[j]) for j in ARM_JOINTS]))
        self.sent["arms"] += 1
        self._arm_cmd = known

    def _arm_now(self) -> dict[str, float]:
        cmd = getattr(self, "_arm_cmd", None)
        if cmd is not None:
            return dict(cmd)
        try:
            pos = self.joint_states().position
            return {j: float(pos.get(j, 0.0)) for j in ARM_JOINTS}
        except StaleSensorError:
            return dict.fromkeys(ARM_JOINTS, 0.0)

    def _send_gripper(self, opening: float) -> None:
        if self.estopped:
            return
        mid = 0.5 * (GRIPPER_OPENING[0] + GRIPPER_OPENING[1])
        pwm = self.safety.gripper_pwm if opening >= mid else -self.safety.gripper_pwm
        self._single_w.write(self._T.JointSingleCommand("gripper", float(pwm)))
        self.sent["grippers"] += 1

    def _send_pan_tilt(self, pan: float, tilt: float) -> None:
        if self.estopped:
            return
        self._group_w.write(self._T.JointGroupCommand("camera", [float(pan), float(tilt)]))
        self.sent["pan_tilts"] += 1

    # ------------------------------------------------------------------ sensors
    def odometry(self) -> Odometry:
        """The newest ``nav_msgs/Odometry`` as pose (x, y, yaw) and body twist (v, w)."""
        m = self._fresh(self._odom)
        p = m.pose.pose
        return Odometry(
            pose=(float(p.position.x), float(p.position.y), yaw_of(p.orientation)),
            twist=(float(m.twist.twist.linear.x), float(m.twist.twist.angular.z)),
            stamp=stamp_seconds(m.header.stamp),
        )

    def _read_imu(self) -> Imu | None:
        """The newest ``sensor_msgs/Imu`` (the Kobuki's gyro): angular_velocity.z [rad/s], the
        on-board yaw from orientation (None when the orientation is marked unknown, covariance
        element 0 = -1, or is all zero), the header stamp. None when none has arrived (a base
        without a gyro); raises :class:`StaleSensorError` once it has gone silent."""
        self._poll(self._imu)
        if self._imu.sample is None:
            return None
        m = self._fresh(self._imu)
        q = m.orientation
        unknown = float(m.orientation_covariance[0]) == -1.0 or (q.x, q.y, q.z, q.w) == (0, 0, 0, 0)
        return Imu(
            yaw_rate=float(m.angular_velocity.z),
            stamp=stamp_seconds(m.header.stamp),
            yaw=None if unknown else yaw_of(q),
        )

    def joint_states(self) -> JointStates:
        """The newest ``sensor_msgs/JointState`` by joint name."""
        m = self._fresh(self._joints)
        names = list(m.name)
        vel = list(m.velocity)
        return JointStates(
            position={n: float(v) for n, v in zip(names, m.position, strict=False)},
            velocity={n: float(v) for n, v in zip(names, vel, strict=False)},
            stamp=stamp_seconds(m.header.stamp),
        )

    def camera(self) -> CameraFrame | None:
        """The newest colour image with the aligned depth (16UC1 [mm] or 32FC1 [m]) and K
        (camera_info, else the fleet's calibration scaled to the image); None before the first
        image. Raises :class:`StaleSensorError` when images stop coming."""
        self._poll(self._image)
        if self._image.sample is None:
            return None
        img = self._fresh(self._image)
        self._poll(self._depth)
        self._poll(self._info)
        depth_msg = self._depth.sample
        key = (self._image.count, self._depth.count)
        if self._frame is not None and key == self._frame_key:
            return self._frame
        rgb = _image_array(img)
        depth = None
        if depth_msg is not None and (depth_msg.width, depth_msg.height) == (img.width, img.height):
            depth = _depth_array(depth_msg)
        info = self._info.sample
        if (
            info is not None
            and info.k[0] > 0
            and (info.width, info.height) == (img.width, img.height)
        ):
            k = np.asarray(info.k, float).reshape(3, 3)
        elif self.intrinsics is not None:
            k = self.intrinsics.scaled(int(img.width), int(img.height))
        else:
            raise StaleSensorError(
                f"robot {self.name}: no camera_info on {self._info.topic} and no calibration file"
            )
        joints = self.joint_states().position
        self._frame = CameraFrame(
            rgb=rgb,
            depth=depth,
            intrinsics=k,
            stamp=stamp_seconds(img.header.stamp),
            pan=float(joints.get("pan", 0.0)),
            tilt=float(joints.get("tilt", 0.0)),
        )
        self._frame_key = key
        return self._frame

    def time(self) -> float:
        """ROS time [s]: with use_sim_time the newest /clock (in lock-step: the one handled,
        see :meth:`wait_tick`), else the wall clock."""
        if self._sim_clock is not None:
            if not self._lockstep and self._poll(self._sim_clock):
                self._now = stamp_seconds(self._sim_clock.sample.clock)
            return self._now
        return time.time()

    # ------------------------------------------------------------------ oracle (twin only)
    def _oracle_msg(self) -> Any:
        if self._oracle is None:
            raise StaleSensorError(
                f"robot {self.name}: no ground truth on hardware ({ORACLE_TOPIC} is served only "
                "by `pgswarm twin serve`); use --perception camera on real robots"
            )
        return self._fresh(self._oracle)

    def oracle_pose(self) -> np.ndarray:
        """ORACLE (twin only): (3,) true x, y [m], yaw [rad] of the base in the world."""
        m = self._oracle_msg()
        try:
            i = list(m.robots).index(self.namespace)
        except ValueError:
            raise StaleSensorError(
                f"robot {self.name}: the twin's oracle has no robot {self.namespace!r}; "
                f"it serves {list(m.robots)}"
            ) from None
        p = m.robot_poses[i]
        return np.array([p.position.x, p.position.y, yaw_of(p.orientation)], float)

    def oracle_bricks(self) -> dict[str, str]:
        """ORACLE (twin only): brick name -> colour, in the twin's order."""
        m = self._oracle_msg()
        return dict(zip(m.bricks, m.colours, strict=True))

    def oracle_brick(self, brick: str) -> np.ndarray:
        """ORACLE (twin only): (4,) x, y, z [m] of brick ``brick``'s centre in this robot's base
        frame and the yaw of its long (y) axis [rad] (as :meth:`TwinRobot.oracle_brick`)."""
        m = self._oracle_msg()
        i = list(m.bricks).index(brick)
        p = m.brick_poses[i]
        q = p.orientation
        ax = 2.0 * (q.x * q.y - q.w * q.z)
        ay = 1.0 - 2.0 * (q.x * q.x + q.z * q.z)
        x, y, yaw = self.oracle_pose()
        local = to_local((float(x), float(y), float(yaw)), (p.position.x, p.position.y))
        return np.array([*local, p.position.z, wrap(math.atan2(ay, ax) - yaw)])


def _on_data(robot: RosRobot) -> Any:
    """A DDS listener that handles the e-stop as soon as a message arrives (DDS's thread)."""
    from cyclonedds.core import Listener

    def on_data_available(_reader: Any) -> None:
        # Never raise into DDS's thread; the watchdog polls the e-stop too.
        with contextlib.suppress(Exception):
            robot._check_estop()

    return Listener(on_data_available=on_data_available)


def _raw(data: Any) -> bytes:
    """The bytes of a ``uint8[]`` field (cyclonedds gives a list of ints)."""
    return data if isinstance(data, bytes) else bytes(data)


def _image_array(msg: Any) -> np.ndarray:
    """(H, W, 3) uint8 RGB of an rgb8 / bgr8 / rgba8 / bgra8 ``sensor_msgs/Image``."""
    h, w, enc = int(msg.height), int(msg.width), str(msg.encoding)
    channels = {"rgb8": 3, "bgr8": 3, "rgba8": 4, "bgra8": 4}
    if enc not in channels:
        raise PgswarmError(f"colour image encoding {enc!r}; supported: {sorted(channels)}")
    c = channels[enc]
    data = np.frombuffer(_raw(msg.data), np.uint8)
    if data.size < h * msg.step or msg.step < w * c:
        raise PgswarmError(f"image of {data.size} bytes is too short for {w}x{h} {enc}")
    arr = data[: h * msg.step].reshape(h, msg.step)[:, : w * c].reshape(h, w, c)[:, :, :3]
    if enc.startswith("bgr"):
        arr = arr[:, :, ::-1]
    return np.array(arr, copy=True)  # writable and contiguous (frombuffer's view is neither)


def _depth_array(msg: Any) -> np.ndarray:
    """(H, W) float32 depth [m] (0: no return) of a 16UC1 [mm] or 32FC1 [m] image."""
    h, w, enc = int(msg.height), int(msg.width), str(msg.encoding)
    if enc in ("16UC1", "mono16"):
        data = np.frombuffer(_raw(msg.data), np.uint16)[: h * w].reshape(h, w)
        return data.astype(np.float32) / 1000.0
    if enc == "32FC1":
        out = np.frombuffer(_raw(msg.data), np.float32)[: h * w].reshape(h, w).copy()
        out[~np.isfinite(out)] = 0.0
        return out
    raise PgswarmError(f"depth encoding {enc!r}; supported: '16UC1', '32FC1'")
