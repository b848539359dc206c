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
:meth:`remove_robot` takes a robot out of the run: it is halted and parked off the arena (a
brick it held is put back in the field, as an operator would), and it no longer broadcasts,
senses or counts. TwinWorld implements :class:`pgswarm.world.World`; deliveries are
counted from the robots' typed skill events (:func:`pgswarm.core.events.delivery_of`).
:meth:`remove_from_areas` is the adaptability experiment's disturbance, as in the flat world.

Robots that join (:meth:`add_robot`; the robustness experiment's churn, ``agents+N``): the
scene is compiled once, so a world that may gain robots is built with ``spares`` spare robots
(at most :data:`MAX_SPARES`), parked at rest outside the arena (asleep with island sleeping;
:func:`pgswarm.sim.placement.park`). Until it joins a spare is no part of the run: it is not in
:attr:`robot_ids`, :meth:`positions` or :meth:`agents_near`, it neither broadcasts nor is heard,
and it has no skills (nothing commands it). Joining is an operator's act, as in the paper (robots
were added by hand): the next spare, with a fresh id (``r<N>``, ``r<N+1>``, ...: an id is never
reused, so a newcomer's tokens cannot be taken for a removed robot's), is put at rest at an entry
point just inside the arena (:meth:`entry_spot`: the free spot of the field nearest the south
wall's middle), facing north, with fresh odometry, perception sources and skills, and then drives
like any robot. It does not drive in through a gap in the wall (the walls have none). When the
spares are used up, :attr:`can_add_robots` is False and :meth:`add_robot` refuses.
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
from pgswarm.facts import BASE_RADIUS, BRICK_REST_Z
from pgswarm.grasp import ArmKinematics, GraspConfig
from pgswarm.scenario import BRICK_COLORS, Layout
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
)

__all__ = [
    "MAX_SPARES",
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
    entry_robot_clearance: float = 0.45
    """Least distance [m] from an entry spot to every robot in the run (centre to centre)."""
    entry_brick_clearance: float = BASE_RADIUS + 0.05
    """Least distance [m] from an entry spot to every brick's centre (base radius + 5 cm)."""
    entry_step: float = 0.05
    """Spacing [m] of the grid of entry spots tried (nearest the south wall's middle first)."""


MAX_SPARES = 16
"""Most spare robots a twin is built with. Each is a full LoCoBot in the model: asleep, a parked
spare is still not free to step (kinematics, sensors, broad phase): with 2 robots and 4 bricks,
measured on a shared 2-core machine, the physics ran ~12-19k steps/s without spares, ~7.7k with 4
and ~3-6k with 16. A run that might add more robots gets this many, and the adds beyond them are
refused (and recorded by the runner)."""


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
        spares: spare robots parked outside the arena for :meth:`add_robot` (0 to
            :data:`MAX_SPARES`; 0: none, and the world is exactly the one without them).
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
        self.parked: dict[str, None] = {}  # robots taken out of the run (remove_robot)
        self.spares: list[str] = list(self.scene.spares)  # parked, not yet joined
        """Spare robots still parked outside the arena, in the order they will join."""
        self.entries: dict[str, tuple[float, float, float]] = {}
        """Robots that joined during the run: id -> entry pose (x [m], y [m], yaw [rad])."""
        for i, name in enumerate(self.scene.robots):
            if name not in self.scene.spares:
                self._equip(name, i)
        self._broadcast()

    def _equip(self, name: str, index: int) -> None:
        """Give scene robot ``name`` (the ``index``-th of the scene) a TwinRobot, a neighbour
        table, the perception sources of the world's level (fresh: a camera source brings its own
        new filter) and a RobotSkills; from now on it is stepped."""
        drive, skills, grasp = self._configs
        robot = TwinRobot(self.scene, name)
        table = NeighbourTable(max_age=max(1.0, 4 * self.dt))
        self.robots[name] = robot
        self._tables[name] = table
        pose: PoseSource
        bricks_seen: BrickSource
        if self._detector is not None:
            from pgswarm.perception.camera_sources import camera_sources

            pose, bricks_seen = camera_sources(robot, self.layout, self._detector)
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
        """Names of the robots in the run, r0, r1, ... in the order they joined (removed ones
        and parked spares left out)."""
        return [n for n in self.robots if n not in self.parked]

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
        """Whether a spare robot is left to join (the twin builds its robots once: only the
        ``spares`` it was built with can join)."""
        return bool(self.spares)

    @property
    def time(self) -> float:
        """Simulated time [s]."""
        return self.scene.time

    def robot(self, robot_id: str) -> RobotSkills:
        """The skills of robot ``robot_id``."""
        if robot_id not in self.skills or robot_id in self.parked:
            raise TwinWorldError(
                f"no robot '{robot_id}' in the run; robots: {choices(self.robot_ids)}"
            )
        return self.skills[robot_id]

    def add_robot(self) -> str:
        """Bring the next parked spare into the run (see the module doc); returns its id.

        The spare is put at rest at :meth:`entry_spot`, facing north, kept awake from now on,
        and given fresh odometry, perception sources and skills; the robots in the run hear
        it from this tick on. :attr:`entries` records where it entered.

        Raises:
            TwinWorldError: no spare left (the world was built with too few), or no entry spot
                is free now.
        """
        if not self.spares:
            built = len(self.scene.spares)
            raise TwinWorldError(
                f"no spare robot left to join: the twin was built with {built} (TwinWorld "
                f"spares=, at most {MAX_SPARES}){', all joined' if built else ''}; robots in "
                f"the run: {choices(self.robot_ids)}"
            )
        x, y = self.entry_spot()
        name = self.spares.pop(0)
        heading = math.pi / 2
        self.scene.keep_awake(name)
        self.scene.set_free_pose(name, x, y, heading)
        mujoco.mj_forward(self.scene.model, self.scene.data)
        self._equip(name, list(self.scene.robots).index(name))
        self.entries[name] = (x, y, heading)
        self._broadcast()
        return name

    def entry_spot(self) -> tuple[float, float]:
        """Where a joining robot enters (x [m], y [m]): the free spot nearest the middle of the
        south wall just inside the arena, i.e. nearest the point at the field's middle x one base
        radius (+2 cm) in from the field's south edge, among the points of a grid of
        ``config.entry_step`` (5 cm) over the field (inset by that margin). Free: at least
        ``config.entry_robot_clearance`` (0.45 m) from every robot in the run and
        ``config.entry_brick_clearance`` (base radius + 5 cm) from every brick's centre.

        Raises:
            TwinWorldError: no grid point is free (the message says how many were tried).
        """
        cfg = self.config
        field = self.layout.field
        margin = BASE_RADIUS + 0.02
        lo = np.asarray(field.low, float) + margin
        hi = np.maximum(np.asarray(field.high, float) - margin, lo)
        cx = float(np.clip(field.center[0], lo[0], hi[0]))
        xs = cx + cfg.entry_step * np.arange(
            -int((cx - lo[0]) / cfg.entry_step + 1e-9),
            int((hi[0] - cx) / cfg.entry_step + 1e-9) + 1,
        )
        ys = np.arange(lo[1], hi[1] + 1e-9, cfg.entry_step)
        grid = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
        home = np.array([cx, lo[1]])
        grid = grid[np.argsort(np.hypot(*(grid - home).T), kind="stable")]
        free = np.ones(len(grid), bool)
        robots = np.array(list(self.positions().values()), float).reshape(-1, 2)
        if robots.size:
            gap = np.hypot(*(grid[:, None, :] - robots[None, :, :]).transpose(2, 0, 1))
            free &= gap.min(axis=1) >= cfg.entry_robot_clearance
        bricks = np.array([self.scene.brick_pose(n)[:2] for n in self._brick_names], float)
        if bricks.size:
            gap = np.hypot(*(grid[:, None, :] - bricks[None, :, :]).transpose(2, 0, 1))
            free &= gap.min(axis=1) >= cfg.entry_brick_clearance
        if not free.any():
            raise TwinWorldError(
                f"no free entry spot for a joining robot: all {len(grid)} spots of the field "
                f"tried are within {cfg.entry_robot_clearance} m of a robot or "
                f"{cfg.entry_brick_clearance:.3f} m of a brick"
            )
        x, y = grid[int(np.argmax(free))]
        return (float(x), float(y))

    def remove_robot(self, robot_id: str) -> None:
        """Take robot ``robot_id`` out of the run: halt it, put a brick it holds back in the
        field (at a random spot 0.3 m from the other robots), park it off the arena.

        Raises:
            TwinWorldError: unknown or already removed robot.
        """
        skills = self.robot(robot_id)
        skills.halt()
        held = self._held_brick(robot_id)
        if held is not None:
            xy = self._free_field_spot(exclude=robot_id)
            self.set_brick(held, float(xy[0]), float(xy[1]), float(self._rng.uniform(-3, 3)))
        robot = self.robots[robot_id]
        robot.open_gripper()
        k = len(self.parked)
        self.parked[robot_id] = None
        self.set_pose(robot_id, self.layout.arena[0] / 2 + 2.0 + 0.6 * k, 0.0, 0.0)

    def set_pose(self, agent_id: str, x: float, y: float, heading: float) -> None:
        """Put a robot at rest at (x [m], y [m], heading [rad]) on the floor (scripted set-ups);
        resets its odometry and commands."""
        if agent_id not in self.robots:
            raise TwinWorldError(f"no robot '{agent_id}'; robots: {choices(list(self.robots))}")
        robot = self.robots[agent_id]
        self.scene.set_free_pose(agent_id, x, y, heading)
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
            x, y, _ = self.scene.robot_pose(n)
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
            self.scene.model, mujoco.mjtObj.mjOBJ_SITE, f"{agent_id}/ee_gripper"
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
        """Apply every robot's commands, step the physics one control period, broadcast."""
        step_robots(self.scene, list(self.robots.values()), self.dt)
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
        est = {n: self.skills[n].pose() for n in self.robot_ids}
        r2 = self.radio_range**2
        for n in est:
            table = self._tables[n]
            x, y, _ = est[n]
            for m, (mx, my, _) in est.items():
                if m != n and (mx - x) ** 2 + (my - y) ** 2 <= r2:
                    table.update(m, mx, my, now)

    def robot_contacts(self) -> list[tuple[str, str]]:
        """Pairs of robots whose geoms touch now (ground truth, for tests and statistics)."""
        model, data = self.scene.model, self.scene.data
        owner = {}
        for name, index in self.scene.robots.items():
            owner[index.body] = name
        root = model.body_rootid
        pairs = set()
        for k in range(data.ncon):
            c = data.contact[k]
            a = owner.get(int(root[model.geom_bodyid[c.geom1]]))
            b = owner.get(int(root[model.geom_bodyid[c.geom2]]))
            if a is not None and b is not None and a != b:
                pairs.add((min(a, b), max(a, b)))
        return sorted(pairs)
