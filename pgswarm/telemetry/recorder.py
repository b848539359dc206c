"""Record a run to MCAP: the runner hook that turns each tick into ROS 2 and swarm messages.

:class:`Recorder` is one :class:`pgswarm.runner.EventHook` appended to a built run
(``built.hooks.append(recorder)``, after :func:`pgswarm.runner.build`); at the start of every
tick it writes what changed since the last one, stamped with simulated time, and
:meth:`Recorder.close` ends the file with the run's outcome. Topics (docs/telemetry.md has the
full list with types and rates):

Per robot, under its namespace (robot ``r<i>`` / ``a<i>`` is ``locobot<i+1>``:
:func:`pgswarm.telemetry.ros.ns_of`), names and types from the hardware topic map
(:func:`pgswarm.hardware.topic_map.load_topic_map`), twin only: odometry, joint_states, the
base twist, arm/pan-tilt (``JointGroupCommand``) and gripper (``JointSingleCommand``: the PWM
command the Interbotix driver takes, as the hardware backend sends it: :func:`gripper_command`),
colour images (``CompressedImage`` JPEG or raw ``Image``) with ``camera_info``, aligned depth
(``16UC1`` [mm], as the RealSense driver publishes), at ``image_rate``; the robot's pose
estimate (``perception/pose``); at perception ``camera``, every pipeline tick
(``pgswarm/perception``, :mod:`pgswarm.telemetry.perception_tap`) and every frame the
pipeline processed, losslessly (``rgb8``, ``32FC1`` [m]) on the colour and depth topics.

``/tf`` (estimates: ``map -> <ns>/odom -> <ns>/base_footprint -> <ns>/camera_color_optical_frame``)
and ``/tf_static`` (``map`` -> each AprilTag); ground truth under ``/truth`` (twin: ``/truth/tf``
``map -> truth/<ns>/base_footprint``, ``/truth/brick_tf`` ``map -> truth/<brick>``; both worlds:
``/truth/poses``, ``/truth/bricks``); the swarm's channels under ``/swarm`` (JSON); ``/scene`` (a Foxglove
``SceneUpdate``: arena, areas, tags, robots, bricks, from ground truth).

Recording never changes the run: it reads the world and the agents and calls no sensor that
the run would not call itself at that time (the oracle level renders camera images only for
the recording, which draws no random numbers and moves nothing; at the camera level the
recorder uses the frames the pipeline saw).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from pgswarm import __version__
from pgswarm.errors import ConfigError
from pgswarm.facts import GRIPPER_OPENING
from pgswarm.hardware.fleet import Safety
from pgswarm.runner import EventHook, _Run
from pgswarm.telemetry import ros
from pgswarm.telemetry.writer import DEFAULT_CHUNK_SIZE, Listener, TelemetryWriter

__all__ = [
    "DEFAULT_RATES",
    "GRIPPER_PWM",
    "IMAGE_FORMATS",
    "ImageFormat",
    "RecordOptions",
    "Recorder",
    "gripper_command",
]

ImageFormat = Literal["jpeg", "raw", "none"]
IMAGE_FORMATS: tuple[str, ...] = ("jpeg", "raw", "none")

BRICK_RGBA: dict[str, tuple[float, float, float, float]] = {
    "red": (0.85, 0.1, 0.1, 1.0),
    "yellow": (0.95, 0.8, 0.1, 1.0),
    "green": (0.1, 0.7, 0.2, 1.0),
    "white": (0.95, 0.95, 0.95, 1.0),
}
"""Display colours of the bricks in the 3D scene (r, g, b, a in 0..1)."""


DEPTH_RANGE = 10.0
"""Depth beyond this is published as 0 (no return), as the RealSense D435 does past its range [m]."""


@dataclass(frozen=True)
class RecordOptions:
    """What a recording holds and how often.

    image_rate: camera images per simulated second per robot [Hz] (0: none); image_format:
    'jpeg' (``CompressedImage``), 'raw' (``Image`` rgb8) or 'none'; depth: also the aligned
    depth with each image; state_rate: odometry, joint states, poses, /tf and agent states per
    simulated second [Hz] (None: the world's default, :data:`DEFAULT_RATES`); scene_rate: the
    3D scene and brick poses [Hz] (None: the world's default);
    jpeg_quality: 1..95; chunk_size: MCAP chunk bytes (a SIGKILL loses at most the unfinished
    chunk); topic_map: the hardware topic map file (None: the shipped one).
    """

    image_rate: float = 2.0
    image_format: ImageFormat = "jpeg"
    depth: bool = True
    state_rate: float | None = None
    scene_rate: float | None = None
    jpeg_quality: int = 80
    chunk_size: int = DEFAULT_CHUNK_SIZE
    topic_map: str | None = None

    def check(self) -> None:
        """Raises ConfigError naming the bad option and its valid values."""
        if self.image_format not in IMAGE_FORMATS:
            raise ConfigError(
                f"unknown image format {self.image_format!r}; valid: {', '.join(IMAGE_FORMATS)}",
                key="--record-images",
            )
        for key, value in (
            ("--image-rate", self.image_rate),
            ("--scene-rate", self.scene_rate),
            ("--state-rate", self.state_rate),
        ):
            if value is not None and not (math.isfinite(value) and value >= 0):
                raise ConfigError(f"must be a rate >= 0 [Hz], got {value}", key=key)
        if not 1 <= self.jpeg_quality <= 95:
            raise ConfigError(f"must be in 1..95, got {self.jpeg_quality}", key="jpeg_quality")
        if self.chunk_size < 1024:
            raise ConfigError(f"must be >= 1024 bytes, got {self.chunk_size}", key="chunk_size")


DEFAULT_RATES: dict[str, tuple[float, float]] = {"twin": (10.0, 1.0), "flat": (1.0, 0.1)}
"""World -> (state rate, scene rate) [Hz] when the options leave them None: the twin's 20 Hz
control ticks are recorded every other tick; the flat world (5 ticks per simulated second, but
thousands of ticks per wall second) once per simulated second, its scene every 10 s, which keeps
a 64-agent recording's cost near the 25 % goal (benchmarks/bench_record.py)."""


GRIPPER_PWM: float = float(Safety().gripper_pwm)
"""PWM magnitude of the recorded gripper commands: the fleet file's default
(``safety.gripper_pwm``, :class:`pgswarm.hardware.fleet.Safety`)."""


def gripper_command(opening: float, pwm: float = GRIPPER_PWM) -> float:
    """The ``cmd`` of the ``gripper`` ``JointSingleCommand`` a real LoCoBot's Interbotix driver
    receives for a finger opening [m]: the driver runs the gripper in PWM mode, so ``+pwm``
    (open) when the opening is at least the middle of :data:`pgswarm.facts.GRIPPER_OPENING`,
    ``-pwm`` (close) below it, the rule :class:`pgswarm.hardware.ros_robot.RosRobot` sends by."""
    mid = 0.5 * (GRIPPER_OPENING[0] + GRIPPER_OPENING[1])
    return float(pwm) if opening >= mid else -float(pwm)


def _every(rate: float, dt: float) -> int:
    """Ticks between two samples at ``rate`` [Hz] (0 when the rate is 0: never)."""
    if rate <= 0:
        return 0
    return max(1, round(1.0 / (rate * dt)))


def _behavior_phase(agent: Any) -> str | None:
    """The phase of the agent's running behaviour (e.g. collect's SEEK, CARRY), or None (no
    behaviour running, or one without phases).

    The executive's :attr:`~pgswarm.executive.agent.Agent.running_behavior` is the run's
    counting wrapper (its ``inner`` is the behaviour itself); ``phase`` is not part of the
    Behavior protocol, so it is looked up by name."""
    behavior = agent.running_behavior
    inner = getattr(behavior, "inner", behavior)
    phase = getattr(inner, "phase", None)
    if phase is None:
        return None
    return str(getattr(phase, "name", phase))


def _pose_of(world: Any, robot_id: str) -> tuple[float, float, float]:
    """The true pose (x [m], y [m], yaw [rad]) of a robot: both worlds offer ``pose_of``
    (not part of the World contract)."""
    x, y, yaw = world.pose_of(robot_id)
    return (float(x), float(y), float(yaw))


class Recorder(EventHook):
    """Writes a run to ``path`` (see the module doc); a :class:`pgswarm.runner.EventHook`.

    Args:
        run: the built run (:func:`pgswarm.runner.build`), not yet looped.
        path: the ``.mcap`` file, or None to write nowhere (listeners only, e.g. ``--live``).
        options: what to record.
        meta: extra run information for the ``pgswarm.run`` metadata record.
        listeners: also given every message (e.g. :class:`pgswarm.telemetry.live.LiveServer`).
    """

    def __init__(
        self,
        run: _Run,
        path: str | Path | None,
        options: RecordOptions | None = None,
        meta: Mapping[str, Any] | None = None,
        listeners: Sequence[Listener] = (),
    ):
        import dataclasses

        from pgswarm.hardware.topic_map import load_topic_map

        self.options = opts = options or RecordOptions()
        opts.check()
        self.run = run
        world = run.world
        self.twin = hasattr(world, "scene")
        self.dt = float(world.dt)
        self.topics = load_topic_map(opts.topic_map)
        run_opts = dataclasses.asdict(run.opts)
        run_opts["events"] = list(run.opts.events)
        self.info: dict[str, Any] = {
            "version": __version__,
            "options": run_opts,
            "scenario": run.scenario.name,
            "layout": run.layout_name,
            "world": run.opts.world,
            "fidelity": world.fidelity,
            "dt": self.dt,
            "robots": {},
            "topic_map": self.topics.source,
            "topic_release": self.topics.release,
            "record": dataclasses.asdict(opts),
            **dict(meta or {}),
        }
        self.writer = TelemetryWriter(path, chunk_size=opts.chunk_size)
        for listener in listeners:
            self.writer.add_listener(listener)
        self.writer.metadata("pgswarm.run", {k: v for k, v in self.info.items() if k != "robots"})
        state_rate, scene_rate = DEFAULT_RATES["twin" if self.twin else "flat"]
        self._state_every = _every(
            state_rate if opts.state_rate is None else opts.state_rate, self.dt
        )
        self._image_every = (
            0 if opts.image_format == "none" or not self.twin else _every(opts.image_rate, self.dt)
        )
        self._scene_every = _every(
            scene_rate if opts.scene_rate is None else opts.scene_rate, self.dt
        )
        self._log_seen = 0
        self._deliveries_seen = 0
        self._applied_seen = 0
        self._versions: dict[str, int] = {}
        self._robots: dict[str, str] = {}  # robot id -> namespace
        self._commands: dict[str, dict[str, tuple[float, ...]]] = {}
        self._gripper_sent: dict[str, float] = {}  # robot id -> last gripper PWM command
        self._frames: dict[str, Any] = {}  # newest pipeline frame per robot (camera level)
        self._last_tick = -1
        self.closed = False
        self._renderer: Any = None
        self._static_scene_written = False
        self._write_static()

    # ------------------------------------------------------------------- setup

    def _stamp(self, now: int) -> float:
        return now * self.dt

    def _write_static(self) -> None:
        layout = self.run.world.layout
        tfs = [
            ros.transform(
                0.0,
                "map",
                f"tag_{t.id}",
                t.position,
                ros.quaternion(math.atan2(t.facing[1], t.facing[0])),
            )
            for t in layout.tags
        ]
        self.writer.ros2("/tf_static", "tf2_msgs/msg/TFMessage", {"transforms": tfs}, 0.0)

    def _adopt(self, robot_id: str, now: int) -> None:
        ns = ros.ns_of(robot_id)
        self._robots[robot_id] = ns
        self.info["robots"][robot_id] = ns
        stamp = self._stamp(now)
        if not self.twin:
            return
        camera = self._camera_perception(robot_id)
        if camera is not None:
            from pgswarm.telemetry.perception_tap import PipelineTap, pipeline_config

            pipeline = camera.pipeline
            inner = pipeline.inner if isinstance(pipeline, PipelineTap) else pipeline
            self.writer.json(
                f"/{ns}/pgswarm/perception_config",
                "pgswarm.PerceptionConfig",
                {"robot": robot_id, **pipeline_config(inner)},
                stamp,
            )

            def sink(record: dict[str, Any], frame: Any, ns: str = ns, rid: str = robot_id) -> None:
                self._perception(rid, ns, record, frame)

            camera.pipeline = PipelineTap(inner, sink)

    def _camera_perception(self, robot_id: str) -> Any:
        """The robot's camera perception (perception level ``camera``), else None."""
        skills = self.run.world.robot(robot_id)
        source = getattr(skills, "poses", None)
        return getattr(source, "camera", None)

    # --------------------------------------------------------------- the hook

    def before_tick(self, run: _Run, now: int) -> None:
        """Write what tick ``now`` starts from (the world after ``now`` steps)."""
        self._record(now, force=False)

    def after_run(self, run: _Run, ticks: int) -> None:
        """Write the final state (the world after ``ticks`` ticks)."""
        if not self.closed:
            self._record(ticks, force=True)

    def close(self, outcome: str, ticks: int, **extra: Any) -> None:
        """Finish the file; its ``pgswarm.run_end`` record says ``complete`` (the run ended by
        itself, not interrupted), the outcome and the ticks."""
        if self.closed:
            return
        self.closed = True
        self._close_renderer()
        self.writer.finish(complete=outcome != "interrupted", outcome=outcome, ticks=ticks, **extra)

    def abort(self, reason: str) -> None:
        """Finish the file after an error: ``complete: false`` with the reason."""
        if not self.closed:
            self.closed = True
            self._close_renderer()
            self.writer.finish(complete=False, outcome="error", reason=reason)

    def _close_renderer(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    # ----------------------------------------------------------------- ticks

    def _record(self, now: int, force: bool) -> None:
        if now == self._last_tick:
            return
        self._last_tick = now
        run, world, w = self.run, self.run.world, self.writer
        stamp = self._stamp(now)
        joined = [rid for rid in world.robot_ids if rid not in self._robots]
        for robot_id in joined:
            self._adopt(robot_id, now)
        if joined:  # the run's information again, with the robots now in it
            keys = ("version", "options", "world", "fidelity", "dt", "robots", "topic_map")
            w.json("/swarm/run", "pgswarm.RunInfo", {k: self.info[k] for k in keys}, stamp)
        made = self._events(now, stamp)
        self._tokens(now, stamp, made)
        new = world.deliveries[self._deliveries_seen :]
        for d in new:
            self._deliveries_seen += 1
            w.json(
                "/swarm/deliveries",
                "pgswarm.Delivery",
                {
                    "tick": int(d.tick),
                    "stamp": d.tick * self.dt,
                    "agent": d.agent,
                    "area": d.area,
                    "colour": d.colour,
                    "total": self._deliveries_seen,
                },
                d.tick * self.dt,
            )
        for event in run.applied[self._applied_seen :]:
            w.json(
                "/swarm/run_events",
                "pgswarm.RunEvent",
                {"tick": now, "stamp": stamp, "event": event},
                stamp,
            )
        self._applied_seen = len(run.applied)
        self._sensor(now, stamp)
        if force or (self._state_every and now % self._state_every == 0):
            self._state(now, stamp)
        if self.twin:
            self._twin_commands(now, stamp)
            if self._image_every and now % self._image_every == 0:
                self._images(stamp)
        if force or (self._scene_every and now % self._scene_every == 0):
            self._scene(now, stamp)

    def _events(self, now: int, stamp: float) -> list[Any]:
        """Write the executive's new log events; returns the new ``token`` events."""
        events = self.run.swarm.log.events
        if len(events) == self._log_seen:
            return []
        w = self.writer
        made = []
        for e in events[self._log_seen :]:
            if e.kind == "token":
                made.append(e)
            when = e.tick * self.dt
            w.json(
                "/swarm/events",
                "pgswarm.SwarmEvent",
                {
                    "tick": e.tick,
                    "stamp": when,
                    "agent": e.agent,
                    "kind": e.kind,
                    "detail": e.detail,
                },
                when,
            )
            if e.kind == "plan":
                epoch, _, plan = e.detail.partition(" ")
                epoch = epoch.removeprefix("epoch=")
                w.json(
                    "/swarm/plan",
                    "pgswarm.Plan",
                    {"tick": e.tick, "stamp": when, "agent": e.agent, "epoch": epoch, "plan": plan},
                    when,
                )
        self._log_seen = len(events)
        return made

    def _tokens(self, now: int, stamp: float, made: list[Any]) -> None:
        """Tokens made since the last tick (the executive's ``token`` events: successes, each
        broadcast from then on) and how many new tokens each agent learned (its token set's
        version went up)."""
        sent = [{"agent": e.agent, "tick": e.tick, "token": e.detail} for e in made]
        received: dict[str, int] = {}
        for agent_id, agent in self.run.swarm.agents.items():
            version = agent.tokens.version
            before = self._versions.get(agent_id, 0)
            if version != before:
                received[agent_id] = version - before
                self._versions[agent_id] = version
        if sent or received:
            self.writer.json(
                "/swarm/tokens",
                "pgswarm.Tokens",
                {"tick": now, "stamp": stamp, "sent": sent, "received": received},
                stamp,
            )

    def _sensor(self, now: int, stamp: float) -> None:
        """The external sensor's report of this tick, if it reports (the adaptability hook's
        own rule, read from its state after it acted this tick: on, on its period, and some
        agent within range)."""
        for hook in self.run.hooks:
            sensor = getattr(hook, "sensor", None)
            if sensor is None or not getattr(hook, "sensor_on", False):
                continue
            if now % int(getattr(hook, "sensor_period", 1)) != 0:
                continue
            near = self.run.world.agents_near(sensor.position, sensor.range)
            if not near:
                continue
            counts: dict[str, dict[str, int]] = {}
            for (area, colour), n in self.run.world.area_counts().items():
                counts.setdefault(area, {})[colour] = n
            self.writer.json(
                "/swarm/sensor",
                "pgswarm.SensorReport",
                {"tick": now, "stamp": stamp, "counts": counts, "agents": sorted(near)},
                stamp,
            )

    def _state(self, now: int, stamp: float) -> None:
        run, world, w = self.run, self.run.world, self.writer
        agents: dict[str, Any] = {}
        for agent_id, agent in run.swarm.agents.items():
            plan = agent.plan
            agents[agent_id] = {
                "epoch": agent.epoch,
                "step": int(agent.step_index) + (0 if plan is None else 1),
                "steps": 0 if plan is None else len(plan.steps),
                "action": None if agent.current_action is None else str(agent.current_action),
                "behavior": _behavior_phase(agent),
                "done": bool(agent.done),
                "replans": int(agent.replans),
                "tokens": len(agent.tokens),
            }
        w.json(
            "/swarm/agents",
            "pgswarm.AgentStates",
            {"tick": now, "stamp": stamp, "agents": agents},
            stamp,
        )
        poses = {rid: [float(v) for v in _pose_of(world, rid)] for rid in world.robot_ids}
        w.json(
            "/truth/poses", "pgswarm.Poses2D", {"tick": now, "stamp": stamp, "poses": poses}, stamp
        )
        if self.twin:  # the flat world's robots have no frames to show: poses and scene only
            truth_tf = [
                ros.transform(
                    stamp,
                    "map",
                    f"truth/{self._robots[rid]}/base_footprint",
                    (p[0], p[1], 0.0),
                    ros.quaternion(p[2]),
                )
                for rid, p in poses.items()
            ]
            w.ros2("/truth/tf", "tf2_msgs/msg/TFMessage", {"transforms": truth_tf}, stamp)
            self._twin_state(stamp)

    def _twin_state(self, stamp: float) -> None:
        from pgswarm.perception.extrinsics import camera_in_robot

        world, w, topics = self.run.world, self.writer, self.topics
        tfs = []
        for rid in world.robot_ids:
            ns = self._robots[rid]
            robot = world.robots[rid]  # type: ignore[attr-defined]
            skills = world.robot(rid)
            odom = robot.odometry()
            w.ros2(
                topics.name("odometry", ns),
                topics.type("odometry"),
                ros.odometry(
                    odom.stamp, f"{ns}/odom", f"{ns}/base_footprint", odom.pose, odom.twist
                ),
                odom.stamp,
            )
            gyro = robot.imu()
            if gyro is not None:
                w.ros2(
                    topics.name("imu", ns),
                    topics.type("imu"),
                    ros.imu(gyro.stamp, f"{ns}/base_link", gyro.yaw_rate, gyro.yaw),
                    gyro.stamp,
                )
            joints = robot.joint_states()
            names = list(joints.position)
            w.ros2(
                topics.name("joint_states", ns),
                topics.type("joint_states"),
                {
                    "header": ros.header(joints.stamp, f"{ns}/base_link"),
                    "name": names,
                    "position": [joints.position[n] for n in names],
                    "velocity": [joints.velocity[n] for n in names],
                    "effort": [],
                },
                joints.stamp,
            )
            est = skills.pose()
            w.ros2(
                f"/{ns}/perception/pose",
                "geometry_msgs/msg/PoseWithCovarianceStamped",
                {
                    "header": ros.header(stamp, "map"),
                    "pose": {"pose": ros.pose_msg(*est), "covariance": [0.0] * 36},
                },
                stamp,
            )
            # map -> odom so that map -> odom -> base_footprint is the estimate.
            ox, oy, oyaw = odom.pose
            yaw = est[2] - oyaw
            c, s = math.cos(yaw), math.sin(yaw)
            tx, ty = est[0] - (c * ox - s * oy), est[1] - (s * ox + c * oy)
            tfs.append(
                ros.transform(stamp, "map", f"{ns}/odom", (tx, ty, 0.0), ros.quaternion(yaw))
            )
            tfs.append(
                ros.transform(
                    stamp, f"{ns}/odom", f"{ns}/base_footprint", (ox, oy, 0.0), ros.quaternion(oyaw)
                )
            )
            r, p = camera_in_robot(
                joints.position.get("pan", 0.0), joints.position.get("tilt", 0.0)
            )
            tfs.append(
                ros.transform(
                    stamp,
                    f"{ns}/base_footprint",
                    f"{ns}/camera_color_optical_frame",
                    [float(v) for v in p],
                    ros.matrix_quaternion(r),
                )
            )
        w.ros2("/tf", "tf2_msgs/msg/TFMessage", {"transforms": tfs}, stamp)

    def _twin_commands(self, now: int, stamp: float) -> None:
        """The commands the agents gave in the last tick, when they changed."""
        world, w, topics = self.run.world, self.writer, self.topics
        when = max(0.0, stamp - self.dt)
        for rid in world.robot_ids:
            ns = self._robots[rid]
            cmds = world.robots[rid].commands()  # type: ignore[attr-defined]
            last = self._commands.get(rid, {})
            if cmds["twist"] != last.get("twist"):
                v, omega = cmds["twist"]
                w.ros2(
                    topics.name("base_twist", ns),
                    topics.type("base_twist"),
                    {
                        "linear": {"x": v, "y": 0.0, "z": 0.0},
                        "angular": {"x": 0.0, "y": 0.0, "z": omega},
                    },
                    when,
                )
            for key, group in (("arm", "arm"), ("pan_tilt", "camera")):
                if cmds[key] != last.get(key):
                    w.ros2(
                        topics.name("joint_group_command", ns),
                        topics.type("joint_group_command"),
                        {"name": group, "cmd": [float(v) for v in cmds[key]]},
                        when,
                    )
            pwm = gripper_command(float(cmds["gripper"][0]))
            if pwm != self._gripper_sent.get(rid):
                w.ros2(
                    topics.name("joint_single_command", ns),
                    topics.type("joint_single_command"),
                    {"name": "gripper", "cmd": pwm},
                    when,
                )
                self._gripper_sent[rid] = pwm
            self._commands[rid] = cmds

    # ----------------------------------------------------------------- camera

    def _images(self, stamp: float) -> None:
        """Colour (and depth) at ``image_rate``: at perception ``camera`` the newest frame the
        pipeline processed (JPEG only: the raw frames are written as the pipeline takes them),
        else a frame rendered for the recording."""
        world = self.run.world
        for rid in world.robot_ids:
            ns = self._robots[rid]
            if self._camera_perception(rid) is not None:
                frame = self._frames.pop(rid, None)
                if frame is not None and self.options.image_format == "jpeg":
                    self._write_colour(ns, frame, jpeg=True, info=False)  # info: with the raw
                continue
            frame = self._render_camera(rid)
            self._write_colour(ns, frame, jpeg=self.options.image_format == "jpeg")
            if self.options.depth and frame.depth is not None:
                d = np.nan_to_num(np.asarray(frame.depth, np.float64), nan=0.0, posinf=0.0)
                valid = (d > 0) & (d <= DEPTH_RANGE)  # beyond the D435's range: no return (0)
                mm = np.where(valid, np.round(d * 1000.0), 0).astype(np.uint16)
                self._write_depth(ns, frame, mm)

    def _render_camera(self, robot_id: str) -> Any:
        """The robot's camera frame now, rendered for the recording (the oracle and truth
        levels use no camera): what :meth:`pgswarm.sim.twin_robot.TwinRobot.camera` renders (its
        camera, resolution and intrinsics, the pan/tilt now), with one renderer for every
        robot instead of a GL context each. Colour and depth come from one render pass
        (:meth:`pgswarm.sim.render.Renderer.rgbd`: the colour is the same, the depth the
        colour pass's multisampled depth buffer, not the camera level's second pass)."""
        from pgswarm.robot import CameraFrame
        from pgswarm.sim.render import Renderer, camera_matrix

        world: Any = self.run.world
        scene, robot = world.scene, world.robots[robot_id]
        width, height = robot.camera_resolution
        if self._renderer is None or (self._renderer.width, self._renderer.height) != (
            width,
            height,
        ):
            if self._renderer is not None:
                self._renderer.close()
            self._renderer = Renderer(scene.model, width, height)
        cam = robot.index.camera
        joints = robot.joint_states().position
        if self.options.depth:
            rgb, depth = self._renderer.rgbd(scene.data, cam)
        else:
            rgb, depth = self._renderer.rgb(scene.data, cam), None
        return CameraFrame(
            rgb=rgb,
            depth=depth,
            intrinsics=camera_matrix(scene.model, cam, width, height),
            stamp=float(scene.time),
            pan=float(joints["pan"]),
            tilt=float(joints["tilt"]),
        )

    def _write_colour(self, ns: str, frame: Any, jpeg: bool, info: bool = True) -> None:
        w, topics = self.writer, self.topics
        optical = f"{ns}/camera_color_optical_frame"
        h, wd = frame.rgb.shape[:2]
        if info:
            w.ros2(
                topics.name("color_info", ns),
                topics.type("color_info"),
                ros.camera_info(frame.stamp, optical, frame.intrinsics, wd, h),
                frame.stamp,
            )
        if jpeg:
            w.ros2(
                topics.name("color_compressed", ns),
                topics.type("color_compressed"),
                ros.compressed_image(frame.stamp, optical, frame.rgb, self.options.jpeg_quality),
                frame.stamp,
            )
        else:
            w.ros2(
                topics.name("color_image", ns),
                topics.type("color_image"),
                ros.image(frame.stamp, optical, frame.rgb),
                frame.stamp,
            )

    def _write_depth(self, ns: str, frame: Any, depth: np.ndarray) -> None:
        w, topics = self.writer, self.topics
        optical = f"{ns}/camera_color_optical_frame"
        h, wd = depth.shape[:2]
        w.ros2(
            topics.name("depth_info", ns),
            topics.type("depth_info"),
            ros.camera_info(frame.stamp, optical, frame.intrinsics, wd, h),
            frame.stamp,
        )
        w.ros2(
            topics.name("depth_image", ns),
            topics.type("depth_image"),
            ros.image(frame.stamp, optical, depth),
            frame.stamp,
        )

    def _perception(self, robot_id: str, ns: str, record: dict[str, Any], frame: Any) -> None:
        """One pipeline tick (camera level): the frame it processed, losslessly, then the tick."""
        if self.closed:
            return
        stamp = float(record["stamp"])
        if frame is not None:
            w, topics = self.writer, self.topics
            optical = f"{ns}/camera_color_optical_frame"
            h, wd = frame.rgb.shape[:2]
            w.ros2(
                topics.name("color_info", ns),
                topics.type("color_info"),
                ros.camera_info(frame.stamp, optical, frame.intrinsics, wd, h),
                frame.stamp,
            )
            w.ros2(
                topics.name("color_image", ns),
                topics.type("color_image"),
                ros.image(frame.stamp, optical, frame.rgb),
                frame.stamp,
            )
            if frame.depth is not None:
                self._write_depth(ns, frame, np.asarray(frame.depth, np.float32))
            self._frames[robot_id] = frame
        self.writer.json(
            f"/{ns}/pgswarm/perception",
            "pgswarm.PerceptionTick",
            {"robot": robot_id, **record},
            stamp,
        )
        est = record["estimate"]
        if est["bricks"]:
            self.writer.json(
                f"/{ns}/perception/bricks",
                "pgswarm.Bricks",
                {"tick": -1, "stamp": stamp, "bricks": est["bricks"]},
                stamp,
            )

    # ------------------------------------------------------------------ scene

    def _bricks(self) -> list[dict[str, Any]]:
        """Ground-truth bricks: colour, position (3,) [m], quaternion (w, x, y, z)."""
        world = self.run.world
        out = []
        if self.twin:
            scene = world.scene  # type: ignore[attr-defined]
            for name, brick in scene.bricks.items():
                pose = scene.brick_pose(name)
                out.append(
                    {
                        "id": name,
                        "color": brick.color,
                        "position": [float(v) for v in pose[:3]],
                        "quat": [float(v) for v in pose[3:7]],
                    }
                )
        else:
            from pgswarm.facts import BRICK_REST_Z
            from pgswarm.scenario import BRICK_COLORS

            xy = world.brick_xy  # type: ignore[attr-defined]
            colours = world.brick_colour  # type: ignore[attr-defined]
            for k in range(len(colours)):
                out.append(
                    {
                        "id": f"brick{k}",
                        "color": BRICK_COLORS[int(colours[k])],
                        "position": [float(xy[k, 0]), float(xy[k, 1]), BRICK_REST_Z],
                        "quat": [1.0, 0.0, 0.0, 0.0],
                    }
                )
        return out

    def _scene(self, now: int, stamp: float) -> None:
        from pgswarm.telemetry.scene3d import dynamic_entities, static_entities

        world, w = self.run.world, self.writer
        bricks = self._bricks()
        w.json(
            "/truth/bricks",
            "pgswarm.Bricks",
            {"tick": now, "stamp": stamp, "bricks": bricks},
            stamp,
        )
        if self.twin:
            w.ros2(
                "/truth/brick_tf",
                "tf2_msgs/msg/TFMessage",
                {
                    "transforms": [
                        ros.transform(
                            stamp,
                            "map",
                            f"truth/{b['id']}",
                            b["position"],
                            {
                                "w": b["quat"][0],
                                "x": b["quat"][1],
                                "y": b["quat"][2],
                                "z": b["quat"][3],
                            },
                        )
                        for b in bricks
                    ]
                },
                stamp,
            )
        entities = dynamic_entities(
            stamp,
            {rid: _pose_of(world, rid) for rid in world.robot_ids},
            bricks,
            BRICK_RGBA,
        )
        if not self._static_scene_written:
            entities = static_entities(stamp, world.layout) + entities
            self._static_scene_written = True
        w.ros2(
            "/scene",
            "foxglove_msgs/msg/SceneUpdate",
            {"deletions": [], "entities": entities},
            stamp,
        )
