"""The World contract over DDS: one process drives every robot of a fleet (``--world hardware``).

:class:`DdsWorld` implements :class:`pgswarm.world.World` for the ordinary runner
(``pgswarm run SCENARIO --world hardware --fleet FLEET``): one
:class:`~pgswarm.hardware.ros_robot.RosRobot` per robot of the fleet (the first ``--agents`` of
its ``robots``), each with the skills and perception a robot's own agent builds
(:func:`robot_skills`, shared with ``pgswarm agent``), the radio simulated in the process as in
the other worlds (the fleet's token topic is not used). The robots are served LoCoBots of
``pgswarm twin serve`` or real ones; nothing here knows which, but the fleet file's
``network.use_sim_time``.

Decisions (see hardware/README.md):

- **dt and stepping.** One tick is the fleet's ``safety.control_period`` [s]. With
  ``use_sim_time`` (the served twin) :meth:`DdsWorld.step` is the agents' lock-step: every robot
  reports the tick handled (``pgswarm_msgs/Tick`` with its command counts, as an agent does),
  then waits for the next ``/clock`` and the sensor messages stamped with it; a served twin that
  steps another period than ``control_period`` is refused at the first step. On real robots a
  step reports the beat (the watchdog) and sleeps the rest of the control period of wall time.
- **positions** are each robot's own estimate (its pose source: camera perception on robots, the
  twin's ground truth plus noise at ``oracle``): no world knows the truth here. The radio range
  and the external sensor's ``agents_near`` use them.
- **area_counts** are the external sensor's: the newest ``pgswarm_msgs/AreaCounts`` on the
  fleet's ``network.area_counts_topic`` (``twin serve`` publishes the twin's counts every tick;
  in lock-step a step waits for the reading of the new tick). With no such topic (a lab without
  a sensor) the counts are empty, :attr:`DdsWorld.has_area_sensor` is False and
  :attr:`DdsWorld.fidelity` (the result file's ``fidelity``) says that the goal cannot be
  verified: the run's outcome then reads ``goal_not_held``, never ``completed``.
- **can_add_robots** is False (a new robot is a new process and a new driver): churn and
  ``agents+N`` events are refused by the runner before the run.
- **remove_robot** stops the robot (zero twist) and parks it where it stands (it keeps
  reporting ticks in lock-step, so a served twin does not wait for it); a brick it held stays
  in its gripper: an operator takes it.
- **remove_from_areas** is not possible (no process moves a real brick): it raises, and
  remove-COLOUR events are refused when the world is made.

Every robot is stopped (zero twists) when the process exits (:meth:`DdsWorld.close`, also run
at exit). ``cyclonedds`` is imported by the :class:`~pgswarm.hardware.dds.DdsNode`, when the
world is made.
"""

from __future__ import annotations

import atexit
import math
import time
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from pgswarm.core.events import Delivery, delivery_of
from pgswarm.errors import ConfigError, PgswarmError, choices
from pgswarm.hardware.arena_map import fleet_arena
from pgswarm.hardware.dds import DdsNode, take
from pgswarm.hardware.fleet import Fleet, check_perception, load_fleet
from pgswarm.hardware.ros_robot import RosRobot, StaleSensorError
from pgswarm.hardware.ros_types import stamp_seconds
from pgswarm.hardware.topic_map import load_topic_map
from pgswarm.perception.tag_map import TagMap
from pgswarm.scenario import BRICK_COLORS, Layout
from pgswarm.skills import NeighbourTable, RobotSkills

__all__ = ["AREA_COUNTS_TYPE", "DdsWorld", "HardwareWorldError", "OracleView", "robot_skills"]

AREA_COUNTS_TYPE = "pgswarm_msgs/msg/AreaCounts"


class HardwareWorldError(PgswarmError):
    """What the hardware world cannot do (move bricks, add robots)."""


class OracleView:
    """The oracle sources' view of a RosRobot (they were written for the twin's robot): brick
    names and colours from the served twin's ground truth, the rest delegated."""

    def __init__(self, robot: RosRobot):
        from types import SimpleNamespace

        self._robot = robot
        self.name = robot.name
        self.scene = SimpleNamespace(
            bricks={n: SimpleNamespace(color=c) for n, c in robot.oracle_bricks().items()}
        )

    def __getattr__(self, item: str) -> Any:
        return getattr(self._robot, item)


def robot_skills(
    ros: RosRobot,
    layout: Layout,
    tag_map: TagMap,
    level: str,
    world_seed: int,
    index: int,
    dt: float,
    table: NeighbourTable,
    detector: Any = None,
) -> RobotSkills:
    """The skills of one robot over DDS, as its agent builds them: perception ``level``
    ('camera': AprilTags of the measured ``tag_map`` and the brick detector on the robot's own
    images; 'oracle' / 'truth': the served twin's ground truth with / without the fitted noise),
    on ``layout`` (the fleet's arena and tags: :func:`~pgswarm.hardware.arena_map.fleet_arena`).

    world_seed, index: the noise and skill generators' seeds (as the twin's); dt: the control
    period [s]; detector: a loaded brick detector to share (None: the shipped one, camera only).
    """
    pose_src: Any
    bricks_src: Any
    if level == "camera":
        from pgswarm.perception.camera_sources import CameraBricks, CameraPerception, CameraPose

        if detector is None:
            from pgswarm.perception.detector.shipped import load_detector

            detector = load_detector()
        shared = CameraPerception(ros, layout, detector)
        # The pose fixes use the measured corners exactly (the layout's TagSpecs are vertical).
        shared.tag_map = tag_map
        shared.pipeline.tag_map = tag_map
        pose_src, bricks_src = CameraPose(shared), CameraBricks(shared)
    else:
        from pgswarm.sim.oracle_sources import (
            TruthBricks,
            TruthPose,
            load_noise_model,
            oracle_sources,
        )

        view: Any = OracleView(ros)
        names = list(view.scene.bricks)
        if level == "oracle":
            noise, _label = load_noise_model(None)
            pose_src, bricks_src = oracle_sources(view, names, world_seed, index, noise)
        else:
            pose_src, bricks_src = TruthPose(view), TruthBricks(view, names)
    return RobotSkills(
        ros,
        layout,
        pose_src,
        bricks_src,
        table,
        np.random.default_rng([world_seed, index]),
        dt=dt,
    )


class DdsWorld:
    """Every robot of ``fleet`` (the first ``robots`` of it) over DDS (see the module doc).

    layout: the scenario layout of the run (its name must be the fleet's ``layout``); seed: the
    world seed (noise and skill generators, as the twin's); perception: 'camera', 'oracle' or
    'truth' (the last two only with a served twin); radio_range: the neighbour tables' range
    [m]; domain: the DDS domain (None: the fleet's); tick_timeout: lock-step, how long [s wall]
    a step waits for the next /clock before it raises :class:`StaleSensorError`.

    Raises:
        ConfigError: a bad fleet file or tag map, more robots than the fleet has, a layout or
            arena that is not the fleet's, ground truth asked of real robots, a served twin
            with other bricks than the layout's.
        StaleSensorError: a robot's (or the area sensor's) topics are silent at start-up.
    """

    def __init__(
        self,
        fleet: Fleet,
        layout: Layout,
        robots: int,
        seed: int,
        perception: str = "oracle",
        radio_range: float = 1.0,
        domain: int | None = None,
        tick_timeout: float = 20.0,
    ):
        if layout.name != fleet.layout:
            raise ConfigError(
                f"the run's layout is {layout.name!r}, the fleet's {fleet.layout!r}; valid: "
                f"--layout {fleet.layout}",
                fleet.source,
                key="layout",
            )
        entries = sorted(fleet.robots.values(), key=lambda e: e.index)
        if not 1 <= robots <= len(entries):
            raise ConfigError(
                f"{robots} robots asked; the fleet has {len(entries)}: "
                f"{choices([e.name for e in entries])}",
                fleet.source,
                key="robots",
            )
        entries = entries[:robots]
        net = fleet.network if domain is None else replace(fleet.network, domain_id=domain)
        if perception not in ("camera", "oracle", "truth"):
            raise ConfigError(
                f"perception {perception!r}; valid: 'camera', 'oracle', 'truth'", key="--perception"
            )
        check_perception(perception, fleet, net)
        self.layout, self.tag_map = fleet_arena(fleet, layout)
        self.fleet = fleet
        self.network = net
        self.perception = perception
        self.seed = seed
        self.radio_range = radio_range
        self.tick_timeout = tick_timeout
        self.deliveries: list[Delivery] = []
        self.tick = 0
        topics = (
            load_topic_map(fleet.topic_map, fleet.topic_variants)
            if fleet.topic_map is not None
            else load_topic_map(variants=fleet.topic_variants)
        )
        self.node = DdsNode(net.domain_id, net.dds_config)
        self.ros: dict[str, RosRobot] = {}
        self._closed = False
        atexit.register(self.close)
        try:
            for e in entries:
                self.ros[e.name] = RosRobot(
                    self.node,
                    e.name,
                    e.namespace,
                    topics,
                    net,
                    fleet.safety,
                    e.camera,
                    oracle=perception != "camera",
                )
            self._counts_reader: Any = None
            self._counts_topic = None
            if net.area_counts_topic is not None:
                self._counts_topic = "/" + net.area_counts_topic.strip("/")
                self._counts_reader = self.node.reader(self._counts_topic, AREA_COUNTS_TYPE)
            self._counts: dict[tuple[str, str], int] | None = None
            self._counts_stamp = -math.inf
            self._counts_seen = -math.inf  # monotonic [s] of the newest reading
            for ros in self.ros.values():
                ros.wait_ready(camera=perception == "camera")
            first = next(iter(self.ros.values()))
            self.now = first.time()
            self.t0 = self.now
            if self._counts_reader is not None:
                self._wait_counts(self.now, fleet.safety.startup_timeout)
            if perception != "camera":
                served = first.oracle_bricks()
                want = sum(self.layout.bricks.values())
                if len(served) != want:
                    raise ConfigError(
                        f"the served twin has {len(served)} bricks, layout {layout.name!r} of "
                        f"this run {want}; valid: the same scenario, layout and "
                        "--bricks-per-area in `pgswarm twin serve` and `pgswarm run`",
                        key="--bricks-per-area",
                    )
            detector = None
            if perception == "camera":
                from pgswarm.perception.detector.shipped import load_detector

                detector = load_detector()  # one detector shared by the robots
            self.dt_s = fleet.safety.control_period
            self._tables: dict[str, NeighbourTable] = {}
            self.skills: dict[str, RobotSkills] = {}
            for e in entries:
                table = NeighbourTable(max_age=max(1.0, 4 * self.dt_s))
                self._tables[e.name] = table
                self.skills[e.name] = robot_skills(
                    self.ros[e.name],
                    self.layout,
                    self.tag_map,
                    perception,
                    seed,
                    e.index,
                    self.dt_s,
                    table,
                    detector,
                )
        except BaseException:
            self.close()
            raise
        self._active: list[str] = [e.name for e in entries]
        self._parked: list[str] = []
        self._read = dict.fromkeys(self._active, 0)
        self._wall = time.monotonic()
        self._checked_dt = False

    @classmethod
    def from_options(
        cls,
        fleet_path: str | Path | None,
        scenario: str,
        layout: Layout,
        robots: int,
        seed: int,
        perception: str,
        radio_range: float,
        events: tuple[str, ...] = (),
    ) -> DdsWorld:
        """The world of a ``pgswarm run --world hardware --fleet FLEET`` (RunOptions' fields).

        Raises:
            ConfigError: no fleet file; the run's scenario is not the fleet's; remove events
                (the hardware world cannot move bricks); see the constructor.
        """
        from pgswarm.scenario import load_scenario

        if not fleet_path:
            raise ConfigError(
                "--world hardware needs --fleet FLEET (e.g. hardware/fleet_twin.yaml)",
                key="--fleet",
            )
        fleet = load_fleet(fleet_path)
        if load_scenario(fleet.scenario).name != load_scenario(scenario).name:
            raise ConfigError(
                f"the run's scenario is {scenario!r}, the fleet's {fleet.scenario!r}; valid: "
                f"{fleet.scenario!r}",
                fleet.source,
                key="scenario",
            )
        removes = [e for e in events for part in e.split(",") if part.strip().startswith("remove")]
        if removes:
            raise ConfigError(
                "the hardware world cannot take bricks out of the areas (remove-COLOUR events): "
                "an operator moves real bricks; valid here: none",
                key="--events",
            )
        return cls(fleet, layout, robots, seed, perception=perception, radio_range=radio_range)

    # ------------------------------------------------------------------ World contract
    @property
    def dt(self) -> float:
        """One tick [s]: the fleet's ``safety.control_period``."""
        return self.dt_s

    @property
    def has_area_sensor(self) -> bool:
        """Whether an external sensor reports the area counts (``network.area_counts_topic``)."""
        return self._counts_topic is not None

    @property
    def fidelity(self) -> str:
        """E.g. 'hardware (fleet twin, perception oracle, area counts from
        /pgswarm/area_counts)' or '... area counts: none (no area sensor: the goal cannot be
        verified)'."""
        counts = (
            f"area counts from {self._counts_topic}"
            if self._counts_topic is not None
            else "area counts: none (no area sensor: the goal cannot be verified)"
        )
        return f"hardware (fleet {self.fleet.name}, perception {self.perception}, {counts})"

    @property
    def can_add_robots(self) -> bool:
        """Always False: a robot joins with its own driver, not during a run."""
        return False

    @property
    def robot_ids(self) -> list[str]:
        """The fleet names of the robots in the run, in fleet order (removed ones left out)."""
        return list(self._active)

    def add_robot(self) -> str:
        """Refused: the hardware world cannot add robots during a run."""
        raise ConfigError(
            "the hardware world cannot add robots during a run (churn, agents+N); use "
            "--world flat or twin for those events",
            key="--events",
        )

    def _known(self, robot_id: str) -> None:
        if robot_id not in self._active:
            raise HardwareWorldError(
                f"unknown robot {robot_id!r}; robots in the run: {choices(self._active)}"
            )

    def remove_robot(self, robot_id: str) -> None:
        """Stop ``robot_id`` (zero twist) and park it where it stands, out of the run."""
        self._known(robot_id)
        self.ros[robot_id].set_base_twist(0.0, 0.0)
        self._active.remove(robot_id)
        self._parked.append(robot_id)

    def robot(self, robot_id: str) -> RobotSkills:
        """The skills of a robot in the run."""
        self._known(robot_id)
        return self.skills[robot_id]

    def positions(self) -> dict[str, tuple[float, float]]:
        """Each robot's own pose estimate (x, y) [m], by id (no world knows the truth here)."""
        out = {}
        for n in self._active:
            x, y, _yaw = self.skills[n].pose()
            out[n] = (float(x), float(y))
        return out

    def agents_near(self, xy: tuple[float, float], range_m: float) -> list[str]:
        """Robots whose estimate lies within ``range_m`` [m] of ``xy`` [m]."""
        return [
            n
            for n, (x, y) in self.positions().items()
            if (x - xy[0]) ** 2 + (y - xy[1]) ** 2 <= range_m**2
        ]

    def area_counts(self) -> dict[tuple[str, str], int]:
        """The external sensor's newest reading, ``{(area, colour): n}`` (every layout area and
        colour, zeros included); empty without an area sensor (see :attr:`has_area_sensor`).

        Raises:
            StaleSensorError: the sensor never reported, or (real time) its newest reading is
                older than ``safety.stale_after``.
        """
        if self._counts_reader is None:
            return {}
        self._poll_counts()
        if self._counts is None:
            raise StaleSensorError(f"no area counts received on {self._counts_topic}")
        if not self.network.use_sim_time:
            age = time.monotonic() - self._counts_seen
            if age > self.fleet.safety.stale_after:
                raise StaleSensorError(
                    f"the area counts on {self._counts_topic} are stale: last reading {age:.2f} s "
                    f"ago, limit safety.stale_after = {self.fleet.safety.stale_after} s"
                )
        return dict(self._counts)

    def remove_from_areas(self, colour: str, areas: tuple[str, ...] | None = None) -> int:
        """Not possible: no process moves a real brick (an operator does)."""
        raise HardwareWorldError(
            f"the hardware world cannot take {colour} bricks out of the areas: an operator moves "
            "real bricks (remove-COLOUR events are for --world flat or twin)"
        )

    def step(self) -> None:
        """Report the tick and advance one control period: lock-step with the served twin's
        /clock, or the rest of the period in wall time (see the module doc)."""
        everyone = [*self._active, *self._parked]
        if self.network.use_sim_time:
            for n in everyone:
                self.ros[n].beat(stamp=self.now)
            new = self.now
            for n in everyone:
                new = max(new, self.ros[n].wait_tick(timeout=self.tick_timeout))
            if not self._checked_dt:
                self._checked_dt = True
                if abs((new - self.now) - self.dt_s) > 1e-6:
                    raise ConfigError(
                        f"the served twin steps {new - self.now:.6f} s, the fleet's control "
                        f"period is {self.dt_s:g} s; valid: the twin's control period",
                        self.fleet.source,
                        key="safety.control_period",
                    )
            self.now = new
            if self._counts_reader is not None:
                self._wait_counts(self.now, self.tick_timeout)
        else:
            for n in everyone:
                self.ros[n].beat()
            spent = time.monotonic() - self._wall
            time.sleep(max(0.0, self.dt_s - spent))
            self._wall = time.monotonic()
            self.now = time.time()
        self.tick += 1
        self._broadcast()
        for name in self._active:
            events = self.skills[name].events
            for event in events[self._read[name] :]:
                delivery = delivery_of(event, name, self.tick)
                if delivery is not None:
                    self.deliveries.append(delivery)
            self._read[name] = len(events)

    def close(self) -> None:
        """Stop every robot (zero twists) and their watchdogs. Safe to call twice."""
        if self._closed:
            return
        self._closed = True
        for ros in getattr(self, "ros", {}).values():
            ros.close()

    # ------------------------------------------------------------------ internals
    def _broadcast(self) -> None:
        """Feed every neighbour table the estimates within the radio range (as the twin)."""
        est = self.positions()
        r2 = self.radio_range**2
        for n, (x, y) in est.items():
            table = self._tables[n]
            for m, (mx, my) in est.items():
                if m != n and (mx - x) ** 2 + (my - y) ** 2 <= r2:
                    table.update(m, mx, my, self.now)

    def _poll_counts(self) -> None:
        samples = take(self._counts_reader, 64)
        if not samples:
            return
        msg = samples[-1]
        counts = {(a, c): 0 for a in self.layout.area_order for c in BRICK_COLORS}
        for area, colour, n in zip(msg.areas, msg.colours, msg.counts, strict=False):
            counts[(str(area), str(colour))] = int(n)
        self._counts = counts
        self._counts_stamp = stamp_seconds(msg.header.stamp)
        self._counts_seen = time.monotonic()

    def _wait_counts(self, stamp: float, timeout: float) -> None:
        """Wait until a reading stamped ``stamp`` [s] or later arrived (lock-step; real time:
        any reading); raises :class:`StaleSensorError` after ``timeout`` [s wall]."""
        end = time.monotonic() + timeout
        while True:
            self._poll_counts()
            if self._counts is not None and (
                not self.network.use_sim_time or self._counts_stamp >= stamp - 1e-9
            ):
                return
            if time.monotonic() > end:
                raise StaleSensorError(
                    f"no area counts on {self._counts_topic} (stamped t >= {stamp:.3f} s) within "
                    f"{timeout:g} s; is the sensor (or `pgswarm twin serve`) publishing them?"
                )
            time.sleep(0.0002)
