"""TwinWorld: a MuJoCo Scene with N TwinRobots, each with a RobotSkills, stepped together.

The twin's counterpart of :class:`pgswarm.flat.FlatWorld` for a runner: build it from a
layout, get each robot's skills (:meth:`TwinWorld.robot`), let behaviours tick them, then
:meth:`TwinWorld.step` applies every robot's commands and advances the physics by one control
period (``control_period`` [s], ``round(control_period / 0.002)`` physics steps of 2 ms).

After each step the world plays the radio for the local planners: every robot's *pose estimate*
(what it would broadcast; ground truth only at perception ``truth``, with the fitted noise at
``oracle``) goes into the neighbour table of each robot within ``radio_range``.

Perception (named, recorded in :attr:`TwinWorld.perception` and every RobotSkills):

- ``oracle``: ground truth through the TwinRobot's explicitly named accessors
  (``oracle_pose``, ``oracle_brick``) plus the noise model fitted from the camera pipeline
  (pgswarm/perception/noise_model.yaml; :mod:`pgswarm.sim.oracle_sources`), for large swarms;
- ``truth``: the same ground truth without noise (debugging, tests that mean ground truth);
- ``camera``: the robot's own camera (:mod:`pgswarm.perception.camera_sources`): pose from wheel
  odometry fused with AprilTag fixes, bricks from the shipped detector and depth, picks aimed
  by the grasp estimator; one detector is loaded and shared by the robots. About 15x slower
  in wall time than ``oracle`` (rendering and detection).

Grasping is physics only (friction holds the brick; nothing is attached).

The world's own sensor (like the flat world's): :meth:`area_counts` counts the bricks resting in
each area from their true poses; :meth:`agents_near` says who is within the sensor's range.
:meth:`remove_robot` takes a robot out of the run: it is halted and carried out of the arena (a
brick it held is put back in the field, as an operator would; see below), and it no longer
broadcasts, senses or counts. TwinWorld implements :class:`pgswarm.world.World`; deliveries are
counted from the robots' typed skill events (:func:`pgswarm.core.events.delivery_of`).
:meth:`remove_from_areas` is the adaptability experiment's disturbance, as in the flat world.

Robots that join (:meth:`add_robot`; the robustness experiment's churn, ``agents+N``): the
scene is compiled once, so a world that may gain robots is built with ``spares`` spare robots
(at most :data:`MAX_SPARES`) standing in the garage outside the arena (a row of slots east of
the east wall, :func:`pgswarm.sim.placement.garage`), asleep at rest, and the east wall gets an
entry gate (a mocap box that sinks into the floor; :mod:`pgswarm.sim.arena`). A robot in the
garage is no part of the run: it is not in :attr:`robot_ids`, :meth:`positions` or
:meth:`agents_near`, it neither broadcasts nor is heard, and it has no skills. :meth:`add_robot`
takes the garage robot nearest the gate and gives it a fresh agent id (``r<N>``, ``r<N+1>``, ...:
an id is never reused, so a newcomer's tokens cannot be taken for a removed robot's; a robot body
that joins again gets a new id), fresh odometry, perception sources and skills; from then on it
is in the run (heard, avoided) but *entering* (:attr:`entering`): the world drives it with the
base skills' go-to-pose controller on its own pose estimate (with camera perception: its wheel
odometry from the known slot, as no tag is in view outside the arena), from its slot along the lane to the
gate's mouth, waits there until the spot just inside the gate (the garage's ``threshold``) is
clear of robots and bricks and no other robot uses the gate, opens the gate, drives through to
the threshold and stops: it has entered (:attr:`entries`, :attr:`joins`), and its executive may
start (the runner ticks no agent while its robot enters). The gate closes as soon as nothing is
in its gap. A robot never touches a brick on the way in (the way is checked clear first; it
halts while another robot is close ahead).

:meth:`remove_robot` takes a robot out of the run (in the field, or still entering): it is halted,
a brick it held is put back in the field, and an operator carries it to a free garage slot with
its arm folded (:meth:`pgswarm.sim.scene.Scene.park_robot`), where it can join again. Worlds
without spares have no garage: a removed robot is parked off the arena to the east. Every
operator act and gate movement is logged in :attr:`acts` (tick, what, robot).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from pgswarm.core.bricks import (
    PERCEPTION_LEVELS,
    BrickSource,
    PerceptionLevel,
    PoseSource,
)
from pgswarm.core.events import Delivery, delivery_of
from pgswarm.errors import ConfigError, PgswarmError, choices
from pgswarm.facts import BRICK_REST_Z
from pgswarm.grasp import ArmKinematics, GraspConfig
from pgswarm.scenario import BRICK_COLORS, Layout
from pgswarm.sim.arena import GATE_SPEED
from pgswarm.sim.oracle_sources import (
    OracleBricks,
    OraclePose,
    TruthBricks,
    TruthPose,
    load_noise_model,
    oracle_sources,
)
from pgswarm.sim.scene import Scene, SceneOptions, build_scene
from pgswarm.sim.twin_robot import TwinRobot, step_robots
from pgswarm.skills import (
    DriveConfig,
    NeighbourTable,
    RobotSkills,
    SkillsConfig,
    go_to_pose,
    wrap,
)

__all__ = [
    "MAX_SPARES",
    "EntryConfig",
    "OracleBricks",
    "OraclePose",
    "TruthBricks",
    "TruthPose",
    "TwinWorld",
    "TwinWorldConfig",
    "TwinWorldError",
]


@dataclass(frozen=True)
class TwinWorldConfig:
    """Tolerances of the twin world's own sensor and of its scripted brick moves."""

    rest_z_max: float = 0.03
    """A brick whose centre is at most this high [m] rests on the floor (counts in an area);
    higher, it is held or stacked."""
    area_margin: float = 0.002
    """An area's rectangle is grown by this [m] on every side when deciding which area holds a
    brick's centre."""
    held_range: float = 0.1
    """A brick off the floor within this distance [m] of a robot's ``ee_gripper`` site is the
    one it holds."""
    spot_clearance: float = 0.3
    """Least distance [m] from a random field spot (a moved brick) to every robot."""
    spot_edge: float = 0.05
    """Random field spots keep this far in from the field's edges [m]."""
    spot_draws: int = 100
    """Draws of a random field spot before the last one is taken as it is."""
    drop_lift: float = 1e-4
    """A brick put on the floor starts this far [m] above resting (it settles without
    penetrating the floor)."""


@dataclass(frozen=True)
class EntryConfig:
    """How a joining robot drives in (see the module doc)."""

    robot_clearance: float = 0.45
    """Least distance [m] from the threshold (and the way there from the gate) to every other
    robot in the run (centre to centre) before the gate opens."""
    brick_clearance: float = 0.25
    """Least distance [m] from the way in (gate mouth to threshold) to every brick's centre
    (the base's radius 0.178 m + a brick's half diagonal 0.036 m + 3.6 cm)."""
    brick_patience: float = 30.0
    """After the way in has been blocked by resting bricks alone this long [s], an operator
    puts them back in the field (a logged act: the swarm may never clear a brick outside the
    field that lies in the way)."""
    ahead_clearance: float = 0.5
    """While driving in, the robot halts while another robot's centre is this close [m] and
    within 70 deg of its heading."""
    position_tolerance: float = 0.03
    """A waypoint is reached within this distance [m]."""
    heading_tolerance: float = math.radians(4.0)
    """... and this heading error [rad]."""
    linear: float = 0.15
    """Driving speed on the way in [m/s] (go-to-pose's cap)."""
    gate_clearance: float = 0.03
    """The gate closes once no robot footprint and no brick centre is within this [m] of its
    gap's box."""


MAX_SPARES = 16
"""Most spare robots a twin is built with. Each is a full LoCoBot in the model: asleep, a parked
spare is still not free to step (kinematics, sensors, broad phase): with 2 robots and 4 bricks,
measured on a shared 2-core machine, the physics ran ~12-19k steps/s without spares, ~7.7k with 4
and ~3-6k with 16. A run that might add more robots gets this many, and the adds beyond them are
refused (and recorded by the runner)."""


@dataclass
class _Entry:
    """One robot's way in: waypoints (x, y) [m] (the last: the threshold, behind the gate) and
    how far along it is (``started``: left its slot; ``stage``: the waypoint driven to;
    ``waiting``: at the gate's mouth, for a clear way and an open gate)."""

    name: str
    body: str
    slot: int
    points: list[tuple[float, float]]
    start: tuple[float, float, float]
    """The garage slot's pose (x [m], y [m], yaw [rad]), where its odometry starts."""
    stage: int = 0
    waiting: bool = False
    blocked_since: float | None = None
    started: bool = False
    """Whether it has left its garage slot (one robot at a time is on its way in)."""

    def dead_reckoning(self, robot: TwinRobot) -> tuple[float, float, float]:
        """Where the robot believes it is on its way in (x [m], y [m], yaw [rad]): its wheel
        odometry from the known garage slot (outside the arena no tag is in view, and the
        estimators of the perception levels are made for the arena)."""
        ox, oy, oyaw = robot.odometry().pose
        x0, y0, yaw0 = self.start
        c, s = math.cos(yaw0), math.sin(yaw0)
        return (x0 + c * ox - s * oy, y0 + s * ox + c * oy, wrap(yaw0 + oyaw))

    """Since when [s] bricks alone block the way in (None: not blocked by bricks)."""


class TwinWorldError(PgswarmError):
    """A request the twin world cannot honour (unknown robot, add/remove)."""


class TwinWorld:
    """N LoCoBots and the layout's bricks in MuJoCo, with per-robot skills.

    Args:
        layout: the scenario layout.
        robots: robot count (None: the layout's).
        bricks: colour -> count (None: the layout's).
        seed: placement and per-robot Generators (robot i draws from default_rng([seed, i])).
        perception: 'oracle', 'camera' or 'truth' (see the module doc).
        control_period: time between behaviour ticks [s].
        radio_range: neighbour broadcasts reach this far [m].
        options: scene options (sleeping, arena).
        drive, skills, grasp: numbers of the base skills, RobotSkills and the arm skills.
        noise_model: the oracle's noise model file (None: the shipped
            pgswarm/perception/noise_model.yaml); used by perception 'oracle' only.
        config: tolerances of the world's sensor and brick moves (None: the defaults).
        spares: spare robots in the garage outside the arena for :meth:`add_robot` (0 to
            :data:`MAX_SPARES`; 0: none, and the world is exactly the one without them).
        entry: how joining robots drive in (None: the defaults).
    """

    def __init__(
        self,
        layout: Layout,
        robots: int | None = None,
        bricks: Mapping[str, int] | None = None,
        seed: int = 0,
        perception: PerceptionLevel = "oracle",
        control_period: float = 0.05,
        radio_range: float = 3.0,
        options: SceneOptions | None = None,
        drive: DriveConfig | None = None,
        skills: SkillsConfig | None = None,
        grasp: GraspConfig | None = None,
        noise_model: str | Path | None = None,
        config: TwinWorldConfig | None = None,
        spares: int = 0,
        entry: EntryConfig | None = None,
    ):
        if perception not in PERCEPTION_LEVELS:
            raise ConfigError(
                f"unknown perception '{perception}'; levels: {choices(PERCEPTION_LEVELS)}",
                key="perception",
            )
        if not (math.isfinite(control_period) and control_period > 0):
            raise ConfigError(
                f"control_period must be a positive number [s], got {control_period!r}",
                key="control_period",
            )
        if isinstance(spares, bool) or not isinstance(spares, int) or not 0 <= spares <= MAX_SPARES:
            raise ConfigError(
                f"spares must be an integer in 0..{MAX_SPARES}, got {spares!r}", key="spares"
            )
        self.layout = layout
        self.seed = seed
        self.config = config or TwinWorldConfig()
        self.perception = perception
        self.grasp_level = "physics"
        self.radio_range = radio_range
        self.scene: Scene = build_scene(layout, robots, bricks, seed, options, spares=spares)
        self.substeps = max(1, round(control_period / self.scene.dt))
        self.dt = self.substeps * self.scene.dt
        self.tick = 0
        self.deliveries: list[Delivery] = []
        self._brick_names = list(self.scene.bricks)
        self._kin = ArmKinematics()
        self._noise = None
        self.noise_label: str | None = None
        if perception == "oracle":
            self._noise, self.noise_label = load_noise_model(noise_model)
        self._detector = None
        if perception == "camera":
            from pgswarm.perception.detector.shipped import load_detector

            self._detector = load_detector()
        self._configs = (drive, skills, grasp)
        self.robots: dict[str, TwinRobot] = {}
        self.skills: dict[str, RobotSkills] = {}
        self._tables: dict[str, NeighbourTable] = {}
        self._read: dict[str, int] = {}  # skill events counted so far, per robot
        self._rng = np.random.default_rng([seed, 1_000_003])
        self.entry = entry or EntryConfig()
        self.removed: dict[str, str] = {}
        """Agents taken out of the run (remove_robot): id -> the robot body it drove."""
        self.spares: list[str] = list(self.scene.spares)
        """Robot bodies in the garage, in the order they will join (slot nearest the gate first)."""
        self.entering: dict[str, _Entry] = {}
        """Robots driving in (agent id -> its way in); their agents must not tick yet."""
        self.entries: dict[str, tuple[float, float, float]] = {}
        """Robots that entered during the run: id -> where they stopped inside (x [m], y [m],
        yaw [rad])."""
        self.joins: list[dict[str, object]] = []
        """One record per add_robot: id, robot (body), tick (asked), entered (tick, or None),
        at ([x, y] where it stopped inside)."""
        self.acts: list[dict[str, object]] = []
        """Operator acts and gate moves: tick, act, id, and what else applies."""
        self._body: dict[str, str] = {}  # agent id -> robot body
        self._slot: dict[str, int] = {}  # robot body in the garage -> its slot
        for k, name in enumerate(self.scene.spares):
            self._slot[name] = k
        self._next_id = len(self.scene.robots)
        self._gate_target = 0.0
        self._gate_user: str | None = None
        self._retired: dict[str, TwinRobot] = {}  # removed robots of a world without a garage
        for i, name in enumerate(self.scene.robots):
            if name not in self.scene.spares:
                self._equip(name, name, i)
        self._broadcast()

    def _equip(
        self,
        name: str,
        body: str,
        index: int,
        start: tuple[float, float, float] | None = None,
    ) -> None:
        """Make agent ``name`` drive scene robot ``body``: a TwinRobot, a neighbour table, the
        perception sources of the world's level (fresh: a camera source brings its own new
        filter, told it starts at ``start``, the garage slot, when given) and a RobotSkills,
        their random draws keyed by ``index``; from now on it is stepped."""
        drive, skills, grasp = self._configs
        robot = TwinRobot(self.scene, body)
        table = NeighbourTable(max_age=max(1.0, 4 * self.dt))
        self.robots[name] = robot
        self._body[name] = body
        self._tables[name] = table
        pose: PoseSource
        bricks_seen: BrickSource
        if self._detector is not None:
            from pgswarm.perception.camera_config import CameraPerceptionConfig
            from pgswarm.perception.camera_sources import camera_sources

            config = None if start is None else CameraPerceptionConfig(initial_pose=start)
            pose, bricks_seen = camera_sources(robot, self.layout, self._detector, config)
        elif self.perception == "oracle":
            pose, bricks_seen = oracle_sources(
                robot, self._brick_names, self.seed, index, self._noise
            )
        else:
            pose, bricks_seen = TruthPose(robot), TruthBricks(robot, self._brick_names)
        self.skills[name] = RobotSkills(
            robot,
            self.layout,
            pose,
            bricks_seen,
            table,
            np.random.default_rng([self.seed, index]),
            dt=self.dt,
            drive=drive,
            config=skills,
            grasp=grasp,
            kinematics=self._kin,
        )
        self._read[name] = 0

    # ----------------------------------------------------------------- robots

    @property
    def robot_ids(self) -> list[str]:
        """Ids of the robots in the run, r0, r1, ... in the order they joined (entering ones
        included; removed ones and the garage left out)."""
        return list(self.robots)

    @property
    def fidelity(self) -> str:
        """The twin's perception and grasp levels, e.g. 'twin (perception oracle (noise model
        noise_model.yaml sha256:0123456789ab), grasp physics)' or 'twin (perception truth,
        grasp physics)'."""
        level: str = self.perception
        if self.noise_label is not None:
            level = f"{level} ({self.noise_label})"
        return f"twin (perception {level}, grasp {self.grasp_level})"

    @property
    def can_add_robots(self) -> bool:
        """Whether a robot stands in the garage to join (the twin builds its robots once: only
        the ``spares`` it was built with, and robots removed back to the garage, can join)."""
        return bool(self.spares)

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return self.scene.time

    def robot(self, robot_id: str) -> RobotSkills:
        """The skills of robot ``robot_id``."""
        if robot_id not in self.robots:
            raise TwinWorldError(
                f"no robot '{robot_id}' in the run; robots: {choices(self.robot_ids)}"
            )
        return self.skills[robot_id]

    def add_robot(self) -> str:
        """Bring the garage robot nearest the gate into the run (see the module doc); returns
        its new agent id. It is :attr:`entering` until it has driven in; :attr:`joins` records it.

        Raises:
            TwinWorldError: the garage is empty (the world was built with too few spares, or
                they are all in the run).
        """
        if not self.spares:
            built = len(self.scene.spares)
            raise TwinWorldError(
                f"no spare robot left to join: the twin was built with {built} (TwinWorld "
                f"spares=, at most {MAX_SPARES}){', all in the run' if built else ''}; robots in "
                f"the run: {choices(self.robot_ids)}"
            )
        body = self.spares.pop(0)
        slot = self._slot.pop(body)
        name = body if body not in self._body.values() and body not in self.removed.values() else ""
        if not name:
            name = f"r{self._next_id}"
            self._next_id += 1
        x, y, yaw = (float(v) for v in self.scene.robot_pose(body))
        self.scene.keep_awake(body)
        self.scene.set_free_pose(body, x, y, yaw)  # at rest where it stands: wakes it
        mujoco.mj_forward(self.scene.model, self.scene.data)
        self._equip(name, body, int(name[1:]), start=(x, y, yaw))
        garage = self.scene.garage
        assert garage is not None  # spares imply a garage
        mx, my = garage.mouth
        ways = [(garage.lane_x, y), (mx, my), garage.threshold]
        if abs(y - my) < 1e-6:
            ways = ways[1:]
        self.entering[name] = _Entry(name, body, slot, ways, start=(x, y, yaw))
        self.joins.append(
            {"id": name, "robot": body, "tick": self.tick, "entered": None, "at": None}
        )
        self._broadcast()
        return name

    def remove_robot(self, robot_id: str) -> None:
        """Take robot ``robot_id`` out of the run (in the field, or still entering): halt it,
        put a brick it holds back in the field (at a random spot 0.3 m from the other robots),
        and have an operator carry it to a free garage slot (no garage: off the arena).

        Raises:
            TwinWorldError: unknown or already removed robot; no free garage slot.
        """
        skills = self.robot(robot_id)
        skills.halt()
        held = self._held_brick(robot_id)
        if held is not None:
            xy = self._free_field_spot(exclude=robot_id)
            self.set_brick(held, float(xy[0]), float(xy[1]), float(self._rng.uniform(-3, 3)))
            self.acts.append(
                {
                    "tick": self.tick,
                    "act": "brick put back in the field",
                    "id": robot_id,
                    "brick": self._brick_names[held],
                    "at": [round(float(v), 3) for v in xy],
                }
            )
        robot = self.robots.pop(robot_id)
        robot.open_gripper()
        body = self._body[robot_id]
        self.removed[robot_id] = body
        self.entering.pop(robot_id, None)
        if self._gate_user == robot_id:
            self._gate_user = None
        garage = self.scene.garage
        if garage is None:  # as before garages: parked off the arena, still stepped (halted)
            k = len(self.removed) - 1
            self._retired[robot_id] = robot
            self.scene.set_free_pose(body, self.layout.arena[0] / 2 + 2.0 + 0.6 * k, 0.0, 0.0)
            mujoco.mj_forward(self.scene.model, self.scene.data)
            robot.reset()
            skills.planner.reset()
            self._broadcast()
            return
        else:
            slot = self._free_slot(body)
            x, y, yaw = (float(v) for v in garage.slots[slot])
            self.scene.park_robot(body, x, y, yaw)
            del self._body[robot_id]
            self._slot[body] = slot
            self.spares.append(body)
            self.spares.sort(key=self._slot.__getitem__)
            where = f"garage slot {slot}"
        mujoco.mj_forward(self.scene.model, self.scene.data)
        self.acts.append(
            {
                "tick": self.tick,
                "act": f"operator carries it to the {where}",
                "id": robot_id,
                "robot": body,
            }
        )

    def _free_slot(self, body: str) -> int:
        """The garage slot nearest the gate whose footprint no other robot body overlaps."""
        garage = self.scene.garage
        assert garage is not None
        others = np.array(
            [self.scene.robot_pose(n)[:2] for n in self.scene.robots if n != body], float
        ).reshape(-1, 2)
        taken = set(self._slot.values())
        gap = 2 * garage.radius + 0.02
        for k, (x, y, _) in enumerate(garage.slots):
            if k in taken:
                continue
            if others.size == 0 or np.min(np.hypot(*(others - (x, y)).T)) >= gap:
                return k
        raise TwinWorldError(
            f"no free garage slot for robot '{body}' (all {len(garage.slots)} taken or blocked)"
        )

    # ----------------------------------------------------------------- entering

    def _drive_in(self) -> None:
        """One control period of every entering robot (before the physics step), and of the
        gate: see the module doc."""
        garage = self.scene.garage
        if garage is None:
            return
        cfg = self.entry
        for name, way in list(self.entering.items()):
            robot = self.robots[name]
            pose = self._entry_pose(name)
            if not way.started:  # one robot at a time leaves the garage, first asked first
                if any(other.started for other in self.entering.values()):
                    robot.set_base_twist(0.0, 0.0)
                    continue
                way.started = True
            if way.stage == len(way.points) - 1 and way.waiting:
                if self._gate_user not in (None, name) or not self._way_clear(name, way):
                    robot.set_base_twist(0.0, 0.0)
                    continue
                if self._gate_user is None:
                    self._gate_user = name
                    self._gate_target = self.scene.gate_travel
                    self.acts.append({"tick": self.tick, "act": "gate opens", "id": name})
                if self.scene.gate_depth < self._gate_target - 1e-9:
                    robot.set_base_twist(0.0, 0.0)
                    continue
                way.waiting = False
            gx, gy = way.points[way.stage]
            nxt = way.points[way.stage + 1] if way.stage + 1 < len(way.points) else None
            if nxt is None:  # the last leg's direction (into the arena)
                px, py = way.points[way.stage - 1] if way.stage else self.pose_of(name)[:2]
                heading = math.atan2(gy - py, gx - px)
            else:
                heading = math.atan2(nxt[1] - gy, nxt[0] - gx)
            v, w, arrived = go_to_pose(
                pose,
                (gx, gy, heading),
                cfg.position_tolerance,
                cfg.heading_tolerance,
                linear=cfg.linear,
            )
            if v > 0 and self._blocked_ahead(name, pose):
                v = 0.0
            robot.set_base_twist(v, w)
            if arrived:
                robot.set_base_twist(0.0, 0.0)
                way.stage += 1
                if way.stage == len(way.points) - 1:
                    way.waiting = True
                elif way.stage == len(way.points):
                    self._entered(name)
        self._move_gate()

    def _entry_pose(self, name: str) -> tuple[float, float, float]:
        """What entering robot ``name`` steers by (and broadcasts): its perception's pose at
        the oracle and truth levels; with camera perception its wheel odometry from the known
        garage slot (no tag is in view outside the arena, and the camera filter is made for
        the arena)."""
        if self.perception == "camera":
            return self.entering[name].dead_reckoning(self.robots[name])
        return self.skills[name].pose()

    def _entered(self, name: str) -> None:
        del self.entering[name]
        if self._gate_user == name:
            self._gate_user = None
        x, y, yaw = self.pose_of(name)
        self.entries[name] = (x, y, yaw)
        for record in reversed(self.joins):
            if record["id"] == name:
                record["entered"] = self.tick
                record["at"] = [round(x, 3), round(y, 3)]
                break
        self.skills[name].planner.reset()

    def _blocked_ahead(self, name: str, pose: tuple[float, float, float]) -> bool:
        """Whether another robot of the run is within ``entry.ahead_clearance`` ahead."""
        x, y, h = pose
        fwd = (math.cos(h), math.sin(h))
        cos_cone = math.cos(math.radians(70))
        for other, (ox, oy) in self.positions().items():
            if other == name:
                continue
            dx, dy = ox - x, oy - y
            d = math.hypot(dx, dy)
            if d < self.entry.ahead_clearance and dx * fwd[0] + dy * fwd[1] >= cos_cone * d:
                return True
        return False

    def _way_clear(self, name: str, way: _Entry) -> bool:
        """Whether the way from the gate's mouth to the threshold is clear: every other robot
        of the run ``entry.robot_clearance`` and every resting brick ``entry.brick_clearance``
        from it. A way blocked by resting bricks for ``entry.brick_patience`` is cleared by an
        operator, who puts those bricks back in the field (logged in :attr:`acts`)."""
        garage = self.scene.garage
        assert garage is not None
        _, my = garage.mouth
        tx, ty = garage.threshold
        points = np.stack([np.linspace(garage.outer_x, tx, 6), np.linspace(my, ty, 6)], axis=1)
        robots = np.array([xy for n, xy in self.positions().items() if n != name], float)
        crowded = False
        if robots.size:
            gap = np.hypot(
                *(points[:, None, :] - robots.reshape(-1, 2)[None, :, :]).transpose(2, 0, 1)
            )
            crowded = bool(gap.min() < self.entry.robot_clearance)
        blocking = []
        for handle, brick in enumerate(self._brick_names):
            pose = self.scene.brick_pose(brick)
            if np.min(np.hypot(*(points - pose[:2]).T)) < self.entry.brick_clearance:
                blocking.append((handle, brick, float(pose[2])))
        if not blocking:
            way.blocked_since = None
            return not crowded
        if way.blocked_since is None:
            way.blocked_since = self.time
        resting = all(z <= self.config.rest_z_max for _, _, z in blocking)
        if resting and self.time - way.blocked_since >= self.entry.brick_patience:
            for handle, brick, _ in blocking:
                xy = self._free_field_spot()
                self.set_brick(handle, float(xy[0]), float(xy[1]), float(self._rng.uniform(-3, 3)))
                self.acts.append(
                    {
                        "tick": self.tick,
                        "act": "operator clears the entry: brick put back in the field",
                        "id": name,
                        "brick": brick,
                        "at": [round(float(v), 3) for v in xy],
                    }
                )
            way.blocked_since = None
        return False

    def _gap_clear(self) -> bool:
        """Whether nothing stands in the gate's gap: no robot footprint and no brick centre
        within ``entry.gate_clearance`` of the gap's box."""
        garage = self.scene.garage
        assert garage is not None
        gy, gw = garage.gate
        lo = np.array([garage.wall_x, gy - gw / 2])
        hi = np.array([garage.outer_x, gy + gw / 2])
        margin = self.entry.gate_clearance

        def dist(p: np.ndarray) -> float:
            return float(np.hypot(*np.maximum(np.maximum(lo - p, p - hi), 0.0)))

        for n in self.scene.robots:
            if dist(self.scene.robot_pose(n)[:2]) < garage.radius + margin:
                return False
        bricks = (self.scene.brick_pose(n)[:2] for n in self._brick_names)
        return all(dist(p) >= margin + 0.04 for p in bricks)

    def _move_gate(self) -> None:
        """Move the gate one control period toward open (a robot uses it) or closed."""
        if self._gate_user is None and self._gate_target > 0 and self._gap_clear():
            self._gate_target = 0.0
            self.acts.append({"tick": self.tick, "act": "gate closes", "id": None})
        depth = self.scene.gate_depth
        if depth != self._gate_target:
            step = GATE_SPEED * self.dt
            depth += max(-step, min(step, self._gate_target - depth))
            self.scene.set_gate(depth)

    def set_pose(self, agent_id: str, x: float, y: float, heading: float) -> None:
        """Put a robot at rest at (x [m], y [m], heading [rad]) on the floor (scripted set-ups);
        resets its odometry and commands."""
        if agent_id not in self.robots:
            raise TwinWorldError(f"no robot '{agent_id}'; robots: {choices(list(self.robots))}")
        robot = self.robots[agent_id]
        self.scene.set_free_pose(robot.name, x, y, heading)
        mujoco.mj_forward(self.scene.model, self.scene.data)
        robot.reset()
        self.skills[agent_id].planner.reset()
        self._broadcast()

    def set_brick(self, handle: int, x: float, y: float, yaw: float = 0.0) -> None:
        """Put brick ``handle`` at rest on the floor at (x, y) [m], its body turned by ``yaw``
        [rad] (the long side is the body's y axis: yaw 0 lays it along the world's y)."""
        name = self._brick_names[handle]
        self.scene.set_free_pose(name, x, y, yaw, z=BRICK_REST_Z + self.config.drop_lift)
        mujoco.mj_forward(self.scene.model, self.scene.data)

    def brick_handles(self, colour: str | None = None) -> list[int]:
        """Handles of the bricks (of one colour, or all)."""
        bricks = self.scene.bricks
        return [
            i
            for i, n in enumerate(self._brick_names)
            if colour is None or bricks[n].color == colour
        ]

    def positions(self) -> dict[str, tuple[float, float]]:
        """True robot positions by name [m] (radio range, drawing, statistics)."""
        out = {}
        for n in self.robot_ids:
            x, y, _ = self.scene.robot_pose(self.robots[n].name)
            out[n] = (float(x), float(y))
        return out

    def pose_of(self, agent_id: str) -> tuple[float, float, float]:
        """True pose (x [m], y [m], yaw [rad]) of a robot (drawing, tests)."""
        x, y, yaw = self.scene.robot_pose(self.robot(agent_id).robot.name)
        return (float(x), float(y), float(yaw))

    def agents_near(self, xy: tuple[float, float], range_m: float) -> list[str]:
        """Robots within range_m [m] of xy [m] (for the external sensor)."""
        return [
            n
            for n, (x, y) in self.positions().items()
            if (x - xy[0]) ** 2 + (y - xy[1]) ** 2 <= range_m**2
        ]

    def held_colour(self, agent_id: str) -> str | None:
        """Colour of the brick the robot believes it holds."""
        return self.robot(agent_id).holding()

    # ----------------------------------------------------------------- bricks

    def area_counts(self) -> dict[tuple[str, str], int]:
        """The sensor: bricks resting (centre at most ``config.rest_z_max``, 3 cm) in each area,
        {(area, colour): n}.

        A brick counts for the first area (in layout order) whose rectangle, grown by
        ``config.area_margin`` (2 mm), holds its centre.
        """
        out = {(a, c): 0 for a in self.layout.area_order for c in BRICK_COLORS}
        for name in self._brick_names:
            pose = self.scene.brick_pose(name)
            area = self._area_of(float(pose[0]), float(pose[1]))
            if pose[2] <= self.config.rest_z_max and area is not None:
                out[(area, self.scene.bricks[name].color)] += 1
        return out

    def remove_from_areas(self, colour: str, areas: tuple[str, ...] | None = None) -> int:
        """Take every resting brick of ``colour`` out of the areas (all, or ``areas``) and put it
        at a random spot in the field at least 0.3 m from every robot (the adaptability
        experiment's disturbance). Returns the number of bricks moved."""
        if colour not in BRICK_COLORS:
            raise TwinWorldError(f"unknown colour '{colour}'; colours: {choices(BRICK_COLORS)}")
        names = areas or self.layout.area_order
        moved = 0
        for handle, name in enumerate(self._brick_names):
            if self.scene.bricks[name].color != colour:
                continue
            pose = self.scene.brick_pose(name)
            area = self._area_of(float(pose[0]), float(pose[1]))
            if pose[2] > self.config.rest_z_max or area is None or area not in names:
                continue
            xy = self._free_field_spot()
            self.set_brick(handle, float(xy[0]), float(xy[1]), float(self._rng.uniform(-3, 3)))
            moved += 1
        return moved

    def _free_field_spot(self, exclude: str | None = None) -> np.ndarray:
        """(2,) a random point of the field (``config.spot_edge``, 5 cm, in from its edges) more
        than ``config.spot_clearance`` (0.3 m) from every robot in the run but ``exclude`` (else
        the last of ``config.spot_draws`` draws) [m]."""
        cfg = self.config
        field = self.layout.field
        robots = np.array(
            [xy for n, xy in self.positions().items() if n != exclude], float
        ).reshape(-1, 2)
        xy = field.center
        for _ in range(cfg.spot_draws):
            xy = (
                field.low
                + cfg.spot_edge
                + self._rng.random(2) * (field.high - field.low - 2 * cfg.spot_edge)
            )
            if robots.size == 0 or np.min(np.hypot(*(robots - xy).T)) > cfg.spot_clearance:
                break
        return np.asarray(xy, float)

    def _held_brick(self, agent_id: str) -> int | None:
        """Handle of the brick off the floor nearest robot ``agent_id``'s gripper, if within
        ``config.held_range`` (10 cm) of it (what the robot is holding), else None."""
        site = mujoco.mj_name2id(
            self.scene.model, mujoco.mjtObj.mjOBJ_SITE, f"{self._body[agent_id]}/ee_gripper"
        )
        tip = self.scene.data.site_xpos[site]
        best, handle = self.config.held_range, None
        for i, name in enumerate(self._brick_names):
            pose = self.scene.brick_pose(name)
            d = float(np.linalg.norm(pose[:3] - tip))
            if pose[2] > self.config.rest_z_max and d < best:
                best, handle = d, i
        return handle

    def _area_of(self, x: float, y: float) -> str | None:
        return self.layout.area_at(x, y, self.config.area_margin)

    # ------------------------------------------------------------------- step

    def step(self) -> None:
        """Drive the entering robots and the gate, apply every robot's commands, step the
        physics one control period, broadcast."""
        self._drive_in()
        step_robots(self.scene, [*self.robots.values(), *self._retired.values()], self.dt)
        self.tick += 1
        self._broadcast()
        for name, skills in self.skills.items():
            events = skills.events
            for event in events[self._read[name] :]:
                delivery = delivery_of(event, name, self.tick)
                if delivery is not None:
                    self.deliveries.append(delivery)
            self._read[name] = len(events)

    def _broadcast(self) -> None:
        now = self.scene.time
        est = {
            n: self._entry_pose(n) if n in self.entering else self.skills[n].pose()
            for n in self.robot_ids
        }
        r2 = self.radio_range**2
        for n in est:
            table = self._tables[n]
            x, y, _ = est[n]
            for m, (mx, my, _) in est.items():
                if m != n and (mx - x) ** 2 + (my - y) ** 2 <= r2:
                    table.update(m, mx, my, now)

    def robot_contacts(self) -> list[tuple[str, str]]:
        """Pairs of robots whose geoms touch now (ground truth, for tests and statistics), by
        agent id (a robot in the garage by its body name)."""
        model, data = self.scene.model, self.scene.data
        agent = {body: name for name, body in self._body.items()}
        owner = {}
        for name, index in self.scene.robots.items():
            owner[index.body] = agent.get(name, name)
        root = model.body_rootid
        pairs = set()
        for k in range(data.ncon):
            c = data.contact[k]
            a = owner.get(int(root[model.geom_bodyid[c.geom1]]))
            b = owner.get(int(root[model.geom_bodyid[c.geom2]]))
            if a is not None and b is not None and a != b:
                pairs.add((min(a, b), max(a, b)))
        return sorted(pairs)
