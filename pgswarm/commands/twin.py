"""``pgswarm twin serve --agents N``: the MuJoCo twin served as N ROS 2 LoCoBots over DDS.

Each twin robot ``r<i>`` is the LoCoBot ``locobot<i+1>``: under its namespace it publishes the
topic map's sensors (``mobile_base/odom``, ``joint_states``, ``camera/color/image_raw`` rgb8,
``camera/aligned_depth_to_color/image_raw`` 16UC1 [mm], ``camera/color/camera_info``) and takes
its commands (``mobile_base/cmd_vel``, ``commands/joint_group`` groups ``arm`` and ``camera``,
``commands/joint_single`` ``gripper`` PWM), the way the Interbotix driver does. ``/clock``
(rosgraph_msgs/Clock) carries the simulated time, so ROS 2 nodes run with ``use_sim_time``.
``/pgswarm/oracle`` carries the ground truth (robot and brick poses) for agents at the oracle
perception level; no real robot has it. ``/pgswarm/area_counts`` (pgswarm_msgs/AreaCounts, every
tick, stamped with its /clock time) is the external sensor: the twin's bricks resting in each
area by colour, what `pgswarm run --world hardware` reads as the world's area counts
(``--no-area-counts``: none).

Pacing (``--rate``): ``lockstep`` (default) steps the physics one control period as soon as
every agent reported (``/pgswarm/tick``, :class:`pgswarm_msgs/Tick`) that it handled the last
``/clock`` and the server received the commands it counted: as fast as the agents, and the same
run on a loaded machine as on an idle one. An agent silent for ``--tick-timeout`` seconds is
dropped from the lock-step: its base stops (like a driver's cmd_vel timeout) and, as an operator
would (and as `pgswarm run` removes a robot), the robot is taken out of the run: a brick it held
goes back to the field and it is parked off the arena (``--keep-dropped``: it stays where it
stopped, and rejoins when its agent reports again). ``--rate X`` (a number) runs X times real
time regardless of agents (1: real time), with the same cmd_vel timeout. ``--exit-when-done``: stop once every agent that
reported says its executive is done (then serve ``--linger`` more seconds). ``--result FILE``:
a JSON summary (ticks, time, area counts, final robot poses, commands received, robots
removed, lock-step round trips).
"""

from __future__ import annotations

import argparse
import json
import math
import signal
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pgswarm.commands._common import (
    HelpFormatter,
    add_quiet,
    add_scenario,
    check_seed,
    exit_epilog,
)

__all__ = ["register", "serve"]

ORACLE_TOPIC = "/pgswarm/oracle"
AREA_COUNTS_TOPIC = "/pgswarm/area_counts"
DEPTH_RANGE = 10.0
"""Farthest depth served [m] (the D435's useful range); farther pixels read 0, no return."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``twin`` subcommand (``twin serve``)."""
    p = subparsers.add_parser(
        "twin",
        help="serve the MuJoCo twin as ROS 2 LoCoBots over DDS (twin serve)",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
        epilog=exit_epilog(),
        formatter_class=HelpFormatter,
    )
    sub = p.add_subparsers(dest="twin_command", metavar="ACTION", required=True)
    s = sub.add_parser(
        "serve",
        help="run the twin and expose every robot as a ROS 2 LoCoBot (locobot1..N)",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
        epilog=exit_epilog(),
        formatter_class=HelpFormatter,
    )
    add_scenario(s, optional="brick_layering", alias=True)
    s.add_argument("--agents", type=int, default=2, metavar="N", help="robots served (locobot1..N)")
    s.add_argument(
        "--layout", default=None, metavar="NAME", help="scenario layout (default: the scenario's)"
    )
    s.add_argument(
        "--bricks-per-area",
        type=int,
        default=None,
        metavar="K",
        help="bricks per area (default: the scenario's)",
    )
    s.add_argument("--seed", type=int, default=0, help="the run seed (placement as `pgswarm run`)")
    s.add_argument(
        "--domain",
        type=int,
        default=None,
        metavar="ID",
        help="DDS domain (default: ROS_DOMAIN_ID or 0)",
    )
    s.add_argument(
        "--dds-config",
        default=None,
        metavar="PATH",
        help="Cyclone DDS XML file (default: loopback, hardware/dds/cyclonedds_loopback.xml)",
    )
    s.add_argument(
        "--rate",
        default="lockstep",
        metavar="lockstep|X",
        help="'lockstep' (step when every agent handled the last /clock) or a real-time factor",
    )
    s.add_argument(
        "--camera-rate",
        type=float,
        default=5.0,
        metavar="HZ",
        help="camera frames per sim second (0: none)",
    )
    s.add_argument("--camera-size", default="320x240", metavar="WxH", help="camera image size [px]")
    s.add_argument(
        "--duration",
        type=float,
        default=None,
        metavar="S",
        help="stop after this many sim seconds (default: no limit)",
    )
    s.add_argument(
        "--wait-agents",
        type=int,
        default=None,
        metavar="N",
        help="lockstep: agents to wait for before t=0 (default: --agents)",
    )
    s.add_argument(
        "--startup-timeout",
        type=float,
        default=120.0,
        metavar="S",
        help="lockstep: stop when fewer than --wait-agents reported t=0 after [s wall]",
    )
    s.add_argument(
        "--tick-timeout",
        type=float,
        default=5.0,
        metavar="S",
        help="lockstep: drop a silent agent after [s wall]",
    )
    s.add_argument(
        "--cmd-timeout",
        type=float,
        default=0.5,
        metavar="S",
        help="real-time: stop a base with no cmd_vel for [s]",
    )
    s.add_argument("--exit-when-done", action="store_true", help="stop once every agent is done")
    s.add_argument(
        "--linger",
        type=float,
        default=1.0,
        metavar="S",
        help="sim seconds served after all are done",
    )
    s.add_argument("--no-oracle", action="store_true", help="do not publish /pgswarm/oracle")
    s.add_argument(
        "--no-area-counts",
        action="store_true",
        help="do not publish the area sensor's counts on /pgswarm/area_counts",
    )
    s.add_argument(
        "--keep-dropped",
        action="store_true",
        help="lockstep: leave a dropped agent's robot standing (default: take it out of the run)",
    )
    s.add_argument("--result", default=None, metavar="PATH", help="write a JSON summary here")
    add_quiet(s)
    s.set_defaults(func=_cmd_serve)


@dataclass
class _Served:
    """One served robot: its twin robot, namespace, DDS endpoints and lock-step state."""

    twin: Any
    namespace: str
    writers: dict[str, Any]
    readers: dict[str, Any]
    received: dict[str, int] = field(
        default_factory=lambda: {"twists": 0, "arms": 0, "grippers": 0, "pan_tilts": 0}
    )
    last_cmd: float = -math.inf  # wall time of the last twist [s]
    live: bool = False
    done: bool = False
    last_tick: float = -math.inf  # wall time of the last tick report [s]
    handled: float = -1.0  # the sim time it last reported [s]
    claimed: dict[str, int] = field(default_factory=dict)
    name: str = ""  # the twin's robot id (r0, r1, ...)
    rejected: int = 0  # commands the Robot interface refused (NaN, wrong length)
    removed: bool = False  # taken out of the run after its agent fell silent


def _cmd_serve(args: argparse.Namespace) -> int:
    import os

    from pgswarm.commands._common import scenario_of

    if args.agents < 1 or args.agents > 16:
        from pgswarm.errors import ConfigError

        raise ConfigError(f"must be 1..16, got {args.agents}", key="--agents")
    check_seed(args.seed)
    domain = args.domain if args.domain is not None else int(os.environ.get("ROS_DOMAIN_ID", "0"))
    rate: float | None = None
    if args.rate != "lockstep":
        try:
            rate = float(args.rate)
        except ValueError:
            rate = -1.0
        if not (math.isfinite(rate) and rate > 0):
            from pgswarm.errors import ConfigError

            raise ConfigError(
                f"{args.rate!r}; valid: 'lockstep' or a positive real-time factor", key="--rate"
            )
    try:
        width, height = (int(v) for v in str(args.camera_size).lower().split("x"))
    except ValueError:
        from pgswarm.errors import ConfigError

        raise ConfigError(
            f"{args.camera_size!r}; expected WIDTHxHEIGHT", key="--camera-size"
        ) from None
    summary = serve(
        scenario=scenario_of(args, "brick_layering") or "brick_layering",
        agents=args.agents,
        layout=args.layout,
        bricks_per_area=args.bricks_per_area,
        seed=args.seed,
        domain=domain,
        dds_config=args.dds_config,
        rate=rate,
        camera_rate=args.camera_rate,
        camera_size=(width, height),
        duration=args.duration,
        wait_agents=args.wait_agents,
        startup_timeout=args.startup_timeout,
        tick_timeout=args.tick_timeout,
        cmd_timeout=args.cmd_timeout,
        exit_when_done=args.exit_when_done,
        linger=args.linger,
        oracle=not args.no_oracle,
        area_counts=not args.no_area_counts,
        keep_dropped=args.keep_dropped,
        quiet=args.quiet,
        progress=None if args.quiet else _print_progress,
    )
    if args.result:
        from pgswarm.results import atomic_write_text

        atomic_write_text(Path(args.result), json.dumps(summary, indent=1, sort_keys=True) + "\n")
    if not args.quiet:
        print(
            f"twin serve: {summary['ticks']} ticks ({summary['sim_time']:.1f} s simulated) in "
            f"{summary['wall_time']:.1f} s wall; stopped: {summary['stopped']}"
        )
    return 0


def _print_progress(tick: int, now: float, live: int) -> None:
    print(f"tick {tick} t={now:.2f} s agents={live}", flush=True)


def _percentile(values: list[float], q: float) -> float | None:
    if not values:
        return None
    import numpy as np

    return float(np.percentile(np.asarray(values), q))


def serve(
    scenario: str = "brick_layering",
    agents: int = 2,
    layout: str | None = None,
    bricks_per_area: int | None = None,
    seed: int = 0,
    domain: int = 0,
    dds_config: str | Path | None = None,
    rate: float | None = None,
    camera_rate: float = 5.0,
    camera_size: tuple[int, int] = (320, 240),
    duration: float | None = None,
    wait_agents: int | None = None,
    startup_timeout: float = 120.0,
    tick_timeout: float = 5.0,
    cmd_timeout: float = 0.5,
    exit_when_done: bool = False,
    linger: float = 1.0,
    oracle: bool = True,
    area_counts: bool = True,
    keep_dropped: bool = False,
    quiet: bool = True,
    progress: Callable[[int, float, int], None] | None = None,
) -> dict[str, Any]:
    """Serve the twin until ``duration`` sim seconds, every agent done (``exit_when_done``),
    SIGINT/SIGTERM or the startup timeout; returns the summary (see the module doc).

    rate: None for lockstep, else the real-time factor. progress: called every 100 ticks with
    (tick, sim time [s], agents in the lock-step).
    """
    import numpy as np

    from pgswarm.hardware.dds import DdsNode, take
    from pgswarm.hardware.ros_types import quaternion_of_yaw, ros_types, stamp_seconds, time_msg
    from pgswarm.hardware.topic_map import load_topic_map
    from pgswarm.robot import CommandError
    from pgswarm.runner import prepare_scenario
    from pgswarm.scenario import load_scenario
    from pgswarm.sim.twin_robot import JOINT_NAMES, step_robots
    from pgswarm.sim.twin_world import TwinWorld

    base = load_scenario(scenario)
    layout_name = layout or base.default_layout
    base.layout(layout_name)
    lay = prepare_scenario(base, layout_name, bricks_per_area).layout(layout_name)
    world_seed = int(np.random.SeedSequence([seed, 0]).generate_state(1)[0])
    world = TwinWorld(lay, robots=agents, seed=world_seed, perception="truth")
    scene = world.scene
    dt = world.dt
    T = ros_types()
    topics = load_topic_map()
    node = DdsNode(domain, None if dds_config is None else Path(dds_config))
    served: list[_Served] = []
    sensor_keys = ("odometry", "joint_states", "color_image", "depth_image", "color_info")
    command_keys = ("base_twist", "joint_group_command", "joint_single_command")
    for i, name in enumerate(world.robot_ids):
        ns = f"locobot{i + 1}"
        twin = world.robots[name]
        twin.camera_resolution = camera_size
        if camera_rate > 0:
            twin.camera_rate = camera_rate
        writers = {k: node.writer(topics.name(k, ns), topics.type(k), depth=1) for k in sensor_keys}
        readers = {
            k: node.reader(topics.name(k, ns), topics.type(k), depth=0) for k in command_keys
        }
        served.append(_Served(twin, ns, writers, readers, name=name))
    by_ns = {s.namespace: s for s in served}
    clock_w = node.writer("/clock", "rosgraph_msgs/msg/Clock", depth=1)
    oracle_w = node.writer(ORACLE_TOPIC, "pgswarm_msgs/msg/Oracle", depth=1) if oracle else None
    counts_w = (
        node.writer(AREA_COUNTS_TOPIC, "pgswarm_msgs/msg/AreaCounts", depth=1)
        if area_counts
        else None
    )
    tick_r = node.reader("/pgswarm/tick", "pgswarm_msgs/msg/Tick", depth=0)
    brick_names = list(scene.bricks)
    colours = [scene.bricks[b].color for b in brick_names]

    stop = {"why": ""}

    def _stop(signum: int, _frame: object) -> None:
        stop["why"] = signal.Signals(signum).name

    old = {s: signal.signal(s, _stop) for s in (signal.SIGINT, signal.SIGTERM)}
    round_trips: list[float] = []
    removed: list[dict[str, Any]] = []
    next_frame = 0.0
    wait_for = agents if wait_agents is None else wait_agents
    started = time.perf_counter()
    tick = 0
    all_done_at: float | None = None
    wall0: float | None = None

    def pose_msg(x: float, y: float, z: float, quat_wxyz: Any) -> Any:
        w, qx, qy, qz = (float(v) for v in quat_wxyz)
        return T.Pose(T.Point(x, y, z), T.Quaternion(qx, qy, qz, w))

    def publish(now: float) -> None:
        nonlocal next_frame
        stamp = time_msg(now)
        for s in served:
            odom = s.twin.odometry()
            qx, qy, qz, qw = quaternion_of_yaw(odom.pose[2])
            msg = T.Odometry(
                header=T.Header(stamp=stamp, frame_id=f"{s.namespace}/odom"),
                child_frame_id=f"{s.namespace}/base_footprint",
            )
            msg.pose.pose = T.Pose(
                T.Point(odom.pose[0], odom.pose[1], 0.0), T.Quaternion(qx, qy, qz, qw)
            )
            msg.twist.twist = T.Twist(
                T.Vector3(odom.twist[0], 0.0, 0.0), T.Vector3(0.0, 0.0, odom.twist[1])
            )
            s.writers["odometry"].write(msg)
            js = s.twin.joint_states()
            s.writers["joint_states"].write(
                T.JointState(
                    header=T.Header(stamp=stamp),
                    name=list(JOINT_NAMES),
                    position=[js.position[j] for j in JOINT_NAMES],
                    velocity=[js.velocity[j] for j in JOINT_NAMES],
                    effort=[],
                )
            )
        if oracle_w is not None:
            poses = []
            for s in served:
                x, y, yaw = (float(v) for v in s.twin.oracle_pose())
                qx, qy, qz, qw = quaternion_of_yaw(yaw)
                poses.append(T.Pose(T.Point(x, y, 0.0), T.Quaternion(qx, qy, qz, qw)))
            bricks = []
            for b in brick_names:
                p = scene.brick_pose(b)
                bricks.append(pose_msg(float(p[0]), float(p[1]), float(p[2]), p[3:7]))
            oracle_w.write(
                T.Oracle(
                    header=T.Header(stamp=stamp, frame_id="world"),
                    robots=[s.namespace for s in served],
                    robot_poses=poses,
                    bricks=brick_names,
                    colours=colours,
                    brick_poses=bricks,
                )
            )
        if counts_w is not None:
            items = sorted(world.area_counts().items())
            counts_w.write(
                T.AreaCounts(
                    header=T.Header(stamp=stamp, frame_id="world"),
                    areas=[a for (a, _c), _n in items],
                    colours=[c for (_a, c), _n in items],
                    counts=[int(n) for _k, n in items],
                )
            )
        if camera_rate > 0 and now >= next_frame - 1e-9:
            next_frame = now + 1.0 / camera_rate
            for s in served:
                _publish_camera(s, stamp, T)
        clock_w.write(T.Clock(clock=stamp))

    def take_ticks() -> None:
        for msg in take(tick_r, 256):
            s = by_ns.get(str(msg.robot))
            if s is None or s.removed:
                continue
            s.live = True
            s.last_tick = time.perf_counter()
            s.done = bool(msg.done)
            s.handled = max(s.handled, stamp_seconds(msg.header.stamp))
            s.claimed = {
                "twists": int(msg.twists),
                "arms": int(msg.arms),
                "grippers": int(msg.grippers),
                "pan_tilts": int(msg.pan_tilts),
            }

    def take_commands(s: _Served) -> None:
        """Apply what arrived for ``s``; a command the Robot interface refuses (NaN, a wrong
        length) is counted in ``rejected`` and dropped, as a driver drops a bad message."""
        twists = take(s.readers["base_twist"], 1024)
        if twists:
            s.received["twists"] += len(twists)
            s.last_cmd = time.perf_counter()
            t = twists[-1]
            apply(s, s.twin.set_base_twist, float(t.linear.x), float(t.angular.z))
        for g in take(s.readers["joint_group_command"], 1024):
            values = [float(v) for v in g.cmd]
            if g.name == "arm":
                s.received["arms"] += 1
                apply(s, s.twin.set_arm, values)
            elif g.name == "camera":
                s.received["pan_tilts"] += 1
                if len(values) == 2:
                    apply(s, s.twin.set_pan_tilt, values[0], values[1])
                else:
                    s.rejected += 1
        for c in take(s.readers["joint_single_command"], 1024):
            if c.name == "gripper":
                s.received["grippers"] += 1
                pwm = float(c.cmd)
                if not math.isfinite(pwm):
                    s.rejected += 1
                elif pwm >= 0:
                    s.twin.open_gripper()
                else:
                    s.twin.close_gripper()

    def apply(s: _Served, command: Callable[..., None], *values: Any) -> None:
        try:
            command(*values)
        except CommandError:
            s.rejected += 1

    def drop(s: _Served) -> None:
        """An agent fell silent: its base stops; unless keep_dropped, the robot leaves the run
        as `pgswarm run` removes one (halted, a held brick back in the field, parked)."""
        s.live = False
        s.twin.set_base_twist(0.0, 0.0)
        if not keep_dropped and not s.removed:
            s.removed = True
            world.remove_robot(s.name)
            removed.append({"robot": s.namespace, "tick": tick})

    def caught_up(s: _Served, now: float) -> bool:
        if s.handled < now - 1e-9:
            return False
        return all(s.received[k] >= n for k, n in s.claimed.items())

    try:
        now = scene.time
        if rate is None:
            # Wait for the agents: publish t = 0 until enough have reported it.
            deadline = time.perf_counter() + startup_timeout
            while not stop["why"]:
                publish(now)
                take_ticks()
                for s in served:
                    take_commands(s)
                if sum(s.live for s in served) >= wait_for:
                    break
                if time.perf_counter() > deadline:
                    stop["why"] = (
                        f"startup timeout: {sum(s.live for s in served)} of {wait_for} agents"
                    )
                    break
                time.sleep(0.05)
        wall0 = time.perf_counter()
        while not stop["why"]:
            if duration is not None and now >= duration - 1e-9:
                stop["why"] = "duration"
                break
            if tick > 0 or rate is not None:
                publish(now)
            sent_at = time.perf_counter()
            if rate is None:
                pending = [s for s in served if s.live]
                while pending and not stop["why"]:
                    take_ticks()
                    for s in pending:
                        take_commands(s)
                    wall = time.perf_counter()
                    still = []
                    for s in pending:
                        if caught_up(s, now):
                            continue
                        # Silent since this tick's /clock went out (and since its last report).
                        if wall - max(s.last_tick, sent_at) > tick_timeout:
                            drop(s)
                            continue
                        still.append(s)
                    pending = still
                    if pending:
                        time.sleep(0.0001)
                if tick > 0:
                    round_trips.append(time.perf_counter() - sent_at)
                if not any(s.live for s in served):
                    stop["why"] = "no agents left"
                    break
            else:
                take_ticks()
                wall = time.perf_counter()
                for s in served:
                    take_commands(s)
                    if wall - s.last_cmd > cmd_timeout:
                        s.twin.set_base_twist(0.0, 0.0)
                target = wall0 + (tick + 1) * dt / rate
                delay = target - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)
            reporting = [s for s in served if s.live or s.done]
            if exit_when_done and reporting and all(s.done for s in reporting):
                if all_done_at is None:
                    all_done_at = now
                elif now - all_done_at >= linger:
                    stop["why"] = "all agents done"
                    break
            step_robots(scene, list(world.robots.values()), dt)
            tick += 1
            now = scene.time
            if progress is not None and tick % 100 == 0:
                progress(tick, now, sum(s.live for s in served))
    finally:
        for sig, handler in old.items():
            signal.signal(sig, handler)
    counts: dict[str, dict[str, int]] = {}
    for (area, colour), n in world.area_counts().items():
        if n:
            counts.setdefault(area, {})[colour] = n
    wall = time.perf_counter() - (wall0 if wall0 is not None else started)
    summary = {
        "scenario": base.name,
        "layout": layout_name,
        "agents": agents,
        "seed": seed,
        "ticks": tick,
        "dt": dt,
        "sim_time": round(scene.time, 6),
        "wall_time": round(wall, 3),
        "pacing": "lockstep" if rate is None else f"x{rate:g}",
        "stopped": stop["why"],
        "area_counts": counts,
        "agents_done": {s.namespace: s.done for s in served},
        "robot_poses": {
            s.namespace: [round(float(v), 6) for v in s.twin.oracle_pose()] for s in served
        },
        "commands_received": {s.namespace: dict(s.received) for s in served},
        "commands_rejected": {s.namespace: s.rejected for s in served},
        "removed": removed,
        "round_trip_ms": {
            "median": None if not round_trips else round(1e3 * _percentile(round_trips, 50), 3),  # type: ignore[operator]
            "p99": None if not round_trips else round(1e3 * _percentile(round_trips, 99), 3),  # type: ignore[operator]
            "ticks": len(round_trips),
        },
    }
    if not quiet:
        print(json.dumps(summary["round_trip_ms"]), file=sys.stderr)
    return summary


def _publish_camera(s: _Served, stamp: Any, T: Any) -> None:
    """Render and publish one RGB-D frame and the camera_info of served robot ``s``."""
    import numpy as np

    frame = s.twin.camera()
    if frame is None:
        return
    h, w = frame.rgb.shape[:2]
    header = T.Header(stamp=stamp, frame_id=f"{s.namespace}/camera_color_optical_frame")
    s.writers["color_image"].write(
        T.Image(
            header=header,
            height=h,
            width=w,
            encoding="rgb8",
            is_bigendian=0,
            step=3 * w,
            data=np.ascontiguousarray(frame.rgb, np.uint8).tobytes(),
        )
    )
    if frame.depth is not None:
        # 16UC1 [mm] as the RealSense driver publishes it; no return (0) beyond its range.
        depth = np.nan_to_num(np.asarray(frame.depth, float), nan=0.0, posinf=0.0)
        depth[depth > DEPTH_RANGE] = 0.0
        mm = np.round(depth * 1000.0).astype(np.uint16)
        s.writers["depth_image"].write(
            T.Image(
                header=header,
                height=h,
                width=w,
                encoding="16UC1",
                is_bigendian=0,
                step=2 * w,
                data=mm.tobytes(),
            )
        )
    k = np.asarray(frame.intrinsics, float)
    p = np.zeros((3, 4))
    p[:, :3] = k
    s.writers["color_info"].write(
        T.CameraInfo(
            header=header,
            height=h,
            width=w,
            distortion_model="plumb_bob",
            d=[0.0] * 5,
            k=[float(v) for v in k.ravel()],
            r=[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
            p=[float(v) for v in p.ravel()],
        )
    )
