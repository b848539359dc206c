"""``pgswarm agent --hardware FLEET --robot NAME``: one robot's agent process, as on a LoCoBot.

The process runs what the paper ran on every robot: the planner and executive
(:class:`pgswarm.executive.Agent`), the behaviours, the skills and perception, over the ROS 2
backend (:class:`pgswarm.hardware.ros_robot.RosRobot`). Success tokens travel between agent
processes on the fleet's token topic as authenticated packets (:mod:`pgswarm.comms.secure`,
HMAC-SHA256 with the fleet key named in the fleet file or by ``--key``); each packet also
carries the sender's pose estimate, which fills the neighbour table of the local planner.

Control loop: with ``network.use_sim_time`` (the twin) one tick per ``/clock`` step (the twin's
lock-step: :meth:`RosRobot.wait_tick`, then :meth:`RosRobot.beat` reports the tick); on real
robots one tick per ``safety.control_period`` of wall time. The robot is stopped (zero twists)
on every way out: the end, SIGINT, SIGTERM, an exception; the watchdog stops it when the loop
stalls. Perception (``--perception``): ``camera`` (AprilTags of the fleet's measured tag map,
``arena.tag_map``, and the brick detector on the robot's own images: real robots), ``oracle`` or ``truth`` (the ground truth a served twin
publishes, with or without the fitted noise: the parity runs).

``--json FILE``: a summary (done, ticks, plan, replans, deliveries, token packet statistics,
message sizes and rates, the tick's wall-time latency, the lock-step waits that timed out).
``--make-key FILE``: write a new random fleet key (mode 600) and exit.
"""

from __future__ import annotations

import argparse
import json
import math
import signal
import time
from pathlib import Path
from typing import Any

from pgswarm.commands._common import HelpFormatter, add_quiet, exit_epilog
from pgswarm.exit_codes import EXIT_OK, EXIT_TICK_LIMIT

__all__ = ["EXIT_NOT_DONE", "register", "run_agent"]

EXIT_NOT_DONE = EXIT_TICK_LIMIT
"""``agent``: the loop ended before the executive was done (outcome ``time_limit``,
``server_gone``, ``stopped`` or ``interrupted``): the exit code of a tick limit in ``run``."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``agent`` subcommand."""
    p = subparsers.add_parser(
        "agent",
        help="run one robot's agent over ROS 2 (hardware mode, or against `pgswarm twin serve`)",
        description=__doc__.split("\n\n", 1)[1] if __doc__ else None,
        epilog=exit_epilog()
        + f"\nagent: {EXIT_NOT_DONE} when the loop ends before the executive is done (outcome "
        "time_limit,\n  server_gone, stopped or interrupted; the summary says which)",
        formatter_class=HelpFormatter,
    )
    p.add_argument(
        "--hardware", metavar="FLEET", default=None, help="the fleet file (hardware/fleet.yaml)"
    )
    p.add_argument(
        "--robot",
        default=None,
        metavar="NAME",
        help="this robot's name in the fleet (locobot1 ...)",
    )
    p.add_argument(
        "--key",
        default=None,
        metavar="FILE",
        help="fleet key file (default: the fleet file's key_file)",
    )
    p.add_argument(
        "--make-key", metavar="FILE", default=None, help="write a new fleet key and exit"
    )
    p.add_argument(
        "--domain",
        type=int,
        default=None,
        metavar="ID",
        help="DDS domain (default: the fleet file's network.domain_id)",
    )
    p.add_argument(
        "--perception",
        default=None,
        choices=("camera", "oracle", "truth"),
        help="default: oracle with use_sim_time (a twin), camera otherwise",
    )
    p.add_argument("--seed", type=int, default=0, help="the run seed (as `pgswarm run --seed`)")
    p.add_argument(
        "--bricks-per-area",
        type=int,
        default=None,
        metavar="K",
        help="bricks per area (default: the scenario's)",
    )
    p.add_argument(
        "--radio-range",
        type=float,
        default=None,
        metavar="M",
        help="hear only agents whose pose is within this range [m] (default: all)",
    )
    p.add_argument(
        "--max-time",
        type=float,
        default=None,
        metavar="S",
        help="give up after this many seconds of ROS time (default: no limit)",
    )
    p.add_argument(
        "--linger",
        type=float,
        default=2.0,
        metavar="S",
        help="seconds of ROS time relaying after done",
    )
    p.add_argument(
        "--server-timeout",
        type=float,
        default=20.0,
        metavar="S",
        help="sim time: stop when no /clock comes for this long [s wall]",
    )
    p.add_argument("--json", default=None, metavar="PATH", help="write the summary here")
    add_quiet(p)
    p.set_defaults(func=_cmd_agent)


def _cmd_agent(args: argparse.Namespace) -> int:
    from pgswarm.errors import ConfigError

    if args.make_key:
        from pgswarm.comms.secure import write_key

        try:
            path = write_key(Path(args.make_key).expanduser())
        except FileExistsError:
            raise ConfigError("exists; refusing to overwrite a fleet key", args.make_key) from None
        print(f"wrote a new fleet key to {path} (mode 600): copy it to every robot")
        return EXIT_OK
    if not args.hardware or not args.robot:
        raise ConfigError(
            "needs --hardware FLEET and --robot NAME (or --make-key FILE)", key="--hardware"
        )
    summary = run_agent(
        fleet_path=args.hardware,
        robot=args.robot,
        key=args.key,
        domain=args.domain,
        perception=args.perception,
        seed=args.seed,
        bricks_per_area=args.bricks_per_area,
        radio_range=args.radio_range,
        max_time=args.max_time,
        linger=args.linger,
        server_timeout=args.server_timeout,
    )
    if args.json:
        from pgswarm.results import atomic_write_text

        atomic_write_text(Path(args.json), json.dumps(summary, indent=1, sort_keys=True) + "\n")
    if not args.quiet:
        print(
            f"agent {summary['robot']}: {summary['outcome']} after {summary['ticks']} ticks "
            f"({summary['time']:.1f} s); deliveries {summary['deliveries_total']}, replans "
            f"{summary['replans']}; packets in {summary['packets']['accepted']} accepted, "
            f"dropped {summary['packets']['dropped']}"
        )
    return EXIT_OK if summary["outcome"] == "done" else EXIT_NOT_DONE


def _percentiles(values: list[float]) -> dict[str, float | None]:
    import numpy as np

    if not values:
        return {"median": None, "p99": None}
    a = np.asarray(values) * 1e3
    return {"median": round(float(np.median(a)), 3), "p99": round(float(np.percentile(a, 99)), 3)}


def run_agent(
    fleet_path: str | Path,
    robot: str,
    key: str | Path | None = None,
    domain: int | None = None,
    perception: str | None = None,
    seed: int = 0,
    bricks_per_area: int | None = None,
    radio_range: float | None = None,
    max_time: float | None = None,
    linger: float = 2.0,
    server_timeout: float = 20.0,
) -> dict[str, Any]:
    """Run the agent of ``robot`` until its executive is done (plus ``linger`` seconds of
    relaying), ``max_time``, the server going away, or SIGINT/SIGTERM; returns its summary.

    Raises:
        ConfigError: a bad fleet file, key, robot name or option.
        StaleSensorError: the robot's sensors are silent at start-up or go stale.
    """
    from dataclasses import replace

    import numpy as np

    from pgswarm.behaviors.registry import make_factory
    from pgswarm.comms.secure import DROP_REASONS, SecureCodec, SecurePort, load_key
    from pgswarm.core.events import delivery_of
    from pgswarm.executive import Agent, EventLog, SwarmProgram, plan_text
    from pgswarm.hardware.arena_map import fleet_arena
    from pgswarm.hardware.dds import DdsNode
    from pgswarm.hardware.dds_world import robot_skills
    from pgswarm.hardware.fleet import check_perception, load_fleet
    from pgswarm.hardware.ros_robot import RosRobot, StaleSensorError
    from pgswarm.hardware.token_link import DdsTransport
    from pgswarm.hardware.topic_map import load_topic_map
    from pgswarm.runner import prepare_scenario
    from pgswarm.scenario import load_scenario
    from pgswarm.skills import NeighbourTable

    fleet = load_fleet(fleet_path)
    if key is not None:
        fleet = fleet.with_key(Path(key))
    entry = fleet.robot(robot)
    fleet_key = load_key(fleet.key_file)
    net = fleet.network if domain is None else replace(fleet.network, domain_id=domain)
    level = perception or ("oracle" if net.use_sim_time else "camera")
    check_perception(level, fleet, net)
    base = load_scenario(fleet.scenario)
    base.layout(fleet.layout)
    scenario = prepare_scenario(base, fleet.layout, bricks_per_area)
    # The fleet's arena: its size and measured tag map, in place of the layout's tags.
    layout, tag_map = fleet_arena(fleet, scenario.layout(fleet.layout))
    program = SwarmProgram.from_scenario(scenario, fleet.layout)
    topics = (
        load_topic_map(fleet.topic_map, fleet.topic_variants)
        if fleet.topic_map is not None
        else load_topic_map(variants=fleet.topic_variants)
    )
    dt = fleet.safety.control_period
    index = entry.index
    world_seed = int(np.random.SeedSequence([seed, 0]).generate_state(1)[0])

    node = DdsNode(net.domain_id, net.dds_config)
    ros = RosRobot(
        node,
        entry.name,
        entry.namespace,
        topics,
        net,
        fleet.safety,
        entry.camera,
        oracle=level != "camera",
    )
    stop = {"why": ""}

    def _stop(signum: int, _frame: object) -> None:
        stop["why"] = signal.Signals(signum).name

    old: dict[int, Any] = {}
    # The rate limit counts ROS time (the twin may run faster than real time).
    codec = SecureCodec(fleet_key, entry.name, clock=ros.time)
    transport = DdsTransport(node, net.token_topic, codec.limits)
    latencies: list[float] = []
    ticks = 0
    outcome = "stopped"
    deliveries: list[dict[str, Any]] = []
    agent: Agent | None = None
    port: SecurePort | None = None
    inbox: _LockstepInbox | None = None
    started = time.perf_counter()
    t_start = 0.0
    try:
        ros.wait_ready(camera=level == "camera")
        table = NeighbourTable(max_age=max(1.0, 4 * dt))
        skills = robot_skills(ros, layout, tag_map, level, world_seed, index, dt, table)
        seq = np.random.SeedSequence([seed, 1, index])
        factory = make_factory(skills, int(seq.generate_state(1)[0]))
        log = EventLog(enabled=True)
        agent = Agent(
            entry.name, program, factory, index=index, seed=seed, log=log, inspect_goal=True
        )

        def my_pose() -> tuple[float, float, float, float]:
            x, y, yaw = skills.pose()
            return (float(x), float(y), float(yaw), ros.time())

        port = SecurePort(codec, transport, pose=my_pose)
        agent_names = {r.namespace: r.name for r in fleet.robots.values()}
        # Lock-step: the inbox applies the radio range when a packet is due (see its doc).
        inbox = (
            _LockstepInbox(
                port, node, net.tick_topic, agent_names, entry.name, radio_range=radio_range
            )
            if net.use_sim_time
            else None
        )
        if radio_range is not None and inbox is None:
            port.accept = _within(my_pose, radio_range)
        read = 0
        done_at: float | None = None
        # From here on SIGINT / SIGTERM end the loop cleanly (before, they interrupt the
        # start-up as usual: the robot has not moved yet, and `finally` stops it anyway).
        old = {s: signal.signal(s, _stop) for s in (signal.SIGINT, signal.SIGTERM)}
        now = ros.time()
        t_start = now
        while not stop["why"]:
            tick = round((now - t_start) / dt)
            t0 = time.perf_counter()
            if inbox is not None:
                for sender, (x, y, _yaw, stamp) in inbox.gather(now, dt):
                    table.update(sender, x, y, stamp)
                agent.tick(inbox, tick)  # type: ignore[arg-type]
            else:
                for sender, (x, y, _yaw, stamp) in port.poses.items():
                    table.update(sender, x, y, stamp)
                agent.tick(port, tick)  # type: ignore[arg-type]
            for event in skills.events[read:]:
                d = delivery_of(event, entry.name, tick)
                if d is not None:
                    deliveries.append({"tick": d.tick, "colour": d.colour, "area": d.area})
            read = len(skills.events)
            ticks += 1
            if net.use_sim_time:
                ros.beat(stamp=now, done=agent.done)
            else:
                ros.beat()
            if agent.done:
                done_at = now if done_at is None else done_at
                if now - done_at >= linger:
                    outcome = "done"
                    break
            else:
                done_at = None
            if max_time is not None and now - t_start >= max_time:
                outcome = "time_limit"
                break
            if net.use_sim_time:
                try:
                    now = ros.wait_tick(timeout=server_timeout)
                except StaleSensorError:
                    outcome = "done" if agent.done else "server_gone"
                    break
                latencies.append(time.perf_counter() - t0)
            else:
                spent = time.perf_counter() - t0
                latencies.append(spent)
                time.sleep(max(0.0, dt - spent))
                now = ros.time()
        if stop["why"]:
            outcome = f"interrupted ({stop['why']})"
    finally:
        if agent is not None:
            agent.stop()
        ros.close()
        for sig, handler in old.items():
            signal.signal(sig, handler)
    wall = time.perf_counter() - started
    stats = codec.stats
    sim = ros.time() - t_start
    return {
        "robot": entry.name,
        "namespace": entry.namespace,
        "perception": level,
        "outcome": outcome,
        "done": bool(agent is not None and agent.done),
        "ticks": ticks,
        "time": round(sim, 3),
        "wall_time": round(wall, 3),
        "plan": None if agent is None or agent.plan is None else plan_text(agent.plan),
        "epoch": None if agent is None else agent.epoch,
        "replans": 0 if agent is None else agent.replans,
        "deliveries_total": len(deliveries),
        "deliveries": deliveries,
        "packets": {
            "sent": 0 if port is None else port.sent,
            "sent_bytes": 0 if port is None else port.sent_bytes,
            "largest_bytes": 0 if port is None else port.largest,
            "mean_bytes": round(port.sent_bytes / port.sent, 1) if port and port.sent else 0,
            "per_sim_second": round(port.sent / sim, 2) if port and sim > 0 else 0,
            "accepted": stats["accepted"],
            "dropped": sum(stats[r] for r in DROP_REASONS if r != "own"),
            "by_reason": {r: stats[r] for r in DROP_REASONS},
        },
        "tick_latency_ms": _percentiles(latencies),
        "watchdog_stops": ros.watchdog_stops,
        "lockstep_timeouts": 0 if inbox is None else inbox.timeouts,
        "estop_events": len(ros.estop_events),
        "commands_sent": dict(ros.sent),
    }


class _LockstepInbox:
    """The radio of a lock-step run, as the simulated radio plays it (a message sent at tick t
    is received at tick t + 1, in the senders' order, by the agents within range at tick t), so
    a run over DDS is the same run whatever the timing of the processes.

    At each tick (:meth:`gather`, after the new /clock) it waits until it holds the previous
    tick's packet of every agent still in the lock-step (an agent whose tick reports on the
    tick topic reached the tick before), at most ``timeout`` [s wall] (well below the twin's
    ``--tick-timeout``: an agent that died costs its peers one such wait; :attr:`timeouts`
    counts the waits that ran out); it hands the executive the packets stamped before now
    (sorted by sender) and holds later ones for the next tick.

    radio_range: hear only packets whose sender's pose lies within this range [m] of this
    agent's own pose *at the packet's stamp* (the pose it attached to its own packet of that
    tick), decided when the packet is handed over (None: all). The decision must not be made
    on arrival: a faster peer's packet of tick t can arrive while this agent still gathers
    tick t (``SecurePort.accept`` would judge it against this agent's pose of tick t, a tick
    earlier than when it is due), so a packet near the range's edge would be heard or not
    depending on the processes' timing.
    """

    def __init__(
        self,
        port: Any,
        node: Any,
        tick_topic: str,
        names: dict[str, str],
        me: str,
        timeout: float = 0.25,
        radio_range: float | None = None,
    ):
        self.port = port
        self.names = names
        self.me = me
        self.timeout = timeout
        self.radio_range = radio_range
        self.timeouts = 0
        """Gathers that stopped waiting for a peer's packet after ``timeout`` (0 in a healthy
        lock-step: each one may hand a packet a tick late)."""
        self._reader = node.reader("/" + tick_topic, "pgswarm_msgs/msg/Tick", depth=0)
        self._held: list[Any] = []
        self._ready: list[Any] = []
        self._reported: dict[str, float] = {}
        self._newest: dict[str, float] = {}
        self._mine: list[tuple[float, float, float]] = []  # (stamp [s], x, y [m]) sent lately

    def gather(self, now: float, dt: float) -> list[tuple[str, tuple[float, float, float, float]]]:
        """Collect the packets due at ``now`` [s]; returns (sender, pose) of each, in order."""
        from pgswarm.hardware.dds import take
        from pgswarm.hardware.ros_types import stamp_seconds

        eps = 1e-6
        previous = now - dt
        deadline = time.monotonic() + self.timeout
        while True:
            for msg in take(self._reader):
                name = self.names.get(str(msg.robot))
                if name is not None and name != self.me:
                    stamp = stamp_seconds(msg.header.stamp)
                    self._reported[name] = max(self._reported.get(name, -math.inf), stamp)
            self._held.extend(self.port.receive_packets())
            # Every authenticated packet counts as heard, out of radio range too.
            for s, pose in self.port.poses.items():
                self._newest[s] = max(self._newest.get(s, -math.inf), pose[3])
            waiting = [
                n
                for n, s in self._reported.items()
                if s >= previous - dt - eps and self._newest.get(n, -math.inf) < previous - eps
            ]
            if not waiting:
                break
            if time.monotonic() > deadline:
                self.timeouts += 1
                break
            time.sleep(0.0002)
        due = [p for p in self._held if p.pose is None or p.pose[3] < now - eps]
        self._held = [p for p in self._held if not (p.pose is None or p.pose[3] < now - eps)]
        if self.radio_range is not None:
            due = [p for p in due if self._in_range(p.pose)]
        self._mine = [m for m in self._mine if m[0] >= previous - dt - eps]
        due.sort(key=lambda p: (p.sender, p.counter))
        self._ready = [p.message for p in due]
        return [(p.sender, p.pose) for p in due if p.pose is not None]

    def _in_range(self, pose: tuple[float, float, float, float] | None) -> bool:
        """Whether a sender at ``pose`` (x, y, yaw, stamp) was within range of this agent at
        that stamp (this agent's pose then; its current one if it sent nothing then)."""
        if self.radio_range is None:
            return True
        if pose is None:
            return False  # no pose, no range: as ``_within``
        here = next((m[1:] for m in self._mine if abs(m[0] - pose[3]) < 1e-6), None)
        if here is None:
            x, y = self.port.pose()[:2] if self.port.pose is not None else (math.nan, math.nan)
            here = (x, y)
        return math.hypot(pose[0] - here[0], pose[1] - here[1]) <= self.radio_range

    def send(self, msg: Any) -> None:
        self.port.send(msg)
        if self.port.pose is not None:
            x, y, _yaw, stamp = self.port.pose()
            self._mine.append((float(stamp), float(x), float(y)))

    def receive(self) -> list[Any]:
        out, self._ready = self._ready, []
        return out


def _within(pose: Any, range_m: float) -> Any:
    """A packet filter: the sender's pose is within ``range_m`` [m] of ours (a radio's range)."""

    def accept(packet: Any) -> bool:
        if packet.pose is None:
            return False
        x, y = pose()[:2]
        return math.hypot(packet.pose[0] - x, packet.pose[1] - y) <= range_m

    return accept
