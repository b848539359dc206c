"""RobotSkills: the behaviours' :class:`~pgswarm.behaviors.skills.Skills` for ONE robot.

Built over the one robot interface (:class:`pgswarm.robot.Robot`), a pose source, a brick source
and the arm skills of :mod:`pgswarm.grasp`, so the same collect() that runs in the flat world
runs on the twin (and, later, on hardware). Nothing here asks which backend it talks to: the
sources are handed in, and their ``perception`` name (``oracle``, ``camera`` or ``truth``) is
recorded in :attr:`RobotSkills.perception`.

Skills, one control period per call:

- :meth:`drive_to`, :meth:`wander`: :class:`~pgswarm.skills.base.LocalPlanner` over the pose
  estimate, the :class:`~pgswarm.skills.neighbours.NeighbourTable` (neighbours' broadcast
  estimates), the arena walls and the target rows this robot has seen bricks in (forbidden).
- :meth:`visible_bricks`: the brick source's observations within ``sense_range`` and the
  camera's horizontal field of view, not held (centre below ``floor_z_max``).
- :meth:`pick`: halt, then :class:`~pgswarm.grasp.Pick` with :class:`SideApproach` (the base
  squares up so the fingers close across the brick's short side, the stable grasp; other seen
  bricks are obstacles). A brick in a target row is picked like a place in reverse: the base
  docks square to the row (facing the wall, the brick dead ahead of the waist), grasps from
  there and backs off before turning; driving round a brick against the wall would sweep the
  arm into it. A brick lying on its side (19.2 mm across, less than the closed gripper) is
  taken across its long side, end face to end face, and placed on its side; one whose end
  points at a wall within ``wall_tip`` (a finger cannot get between them) is first tipped
  onto its flat face (:class:`~pgswarm.grasp.TipOver`, docked facing the wall); one standing
  on its end (no top-down grasp holds it) is tipped over the same way first. A brick
  within ``wall_pick`` of an arena wall is picked the same way as one in a row, facing the
  wall; in a corner the docked base turns toward the side wall (the arm reaching out
  sideways) and reaches up to ``corner_skew`` off square, so it stands clear of both walls;
  the grasp point keeps ``wall_grasp_clearance`` from every wall (off the brick's centre for
  one lying against a wall), so the gripper link clears it.
  Physics grasp: the brick is held by friction only. While a brick is
  held the base turns and accelerates more gently (``carry_*``), so it does not swing round.
- :meth:`place` judges a release by the finger gap; if the fingers lost the brick late in the
  descent but a new brick is now seen in the row, the brick was delivered into the area (off
  its slot) and the place succeeds.

Deviation (documented in :class:`SkillsConfig`): with the short-side grasp a placed brick lies
*across* its row (long axis toward the wall), its centre on the slot, moved toward the field by
up to 12 mm so as to clear the wall behind area1; the long-side grasp that would lay it along
the row skews in the fingers in physics (measured 68 mm gap for the 63.6 mm side).
- :meth:`place`: dock (go-to-pose: facing the area's wall side, the slot dead ahead of the waist
  at ``place_reach``), :class:`~pgswarm.grasp.Place`, :class:`~pgswarm.grasp.Retreat`, back off.
- :meth:`put_down`: place in front of the robot on the floor, retreat, back off.
- :meth:`holding`: the colour picked while the finger gap says a brick is between the fingers.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Generator, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from pgswarm.core.bricks import (
    LYING_Z_MAX,
    PERCEPTION_LEVELS,
    BrickEstimate,
    BrickObservation,
    BrickSource,
    PoseSource,
)
from pgswarm.core.events import SkillEvent, SkillEventKind
from pgswarm.core.geometry import wrap
from pgswarm.core.skills import FIELD, SLOT_FREE, SLOT_OCCUPIED, SLOT_UNSEEN, Sighting
from pgswarm.core.status import Status
from pgswarm.errors import ConfigError, choices
from pgswarm.facts import ARM_JOINTS, BASE_RADIUS
from pgswarm.grasp import (
    ARM_BASE,
    BRICK_SIZE,
    Approach,
    ArmKinematics,
    ArmSkill,
    Carry,
    GraspConfig,
    Pick,
    Place,
    Ready,
    Retreat,
    TipOver,
    grasp_skew,
    grasp_width,
    on_its_end,
    on_its_side,
)
from pgswarm.robot import Robot
from pgswarm.scenario import Area, Layout, Region
from pgswarm.skills.base import Box, DriveConfig, LocalPlanner, Wanderer, go_to_pose
from pgswarm.skills.neighbours import NeighbourTable

__all__ = [
    "PERCEPTION_LEVELS",
    "BrickObservation",
    "BrickSource",
    "PoseSource",
    "RobotSkills",
    "SideApproach",
    "SkillsConfig",
]


HELD_RADIUS = 0.04
"""A brick seen within this of the tool point while holding one is the held brick [m] (the
nearest other slot's centre is 75 mm away, across the rows)."""


@dataclass(frozen=True)
class SkillsConfig:
    """Numbers of RobotSkills.

    reach: distance from the robot's centre within which pick and place targets count as in
    reach [m] (the Approach / docking then square up); sense_range: camera range [m]; fov:
    horizontal field of view used for brick sightings [rad]; floor_z_max: a brick whose centre
    is higher is held, not on the floor [m]; slot_tolerance: a brick centre within this of a slot
    centre occupies it [m]; slot_footprint: (along the row, across it) half-extents [m] of the
    box round a slot centre within which a brick counts as sitting in that slot (for
    ``seat_margin``; footprints of bricks lying across the row overlap when their centres are
    nearer than 31.8 mm along it); place_reach: slot distance from the waist axis when docked [m];
    dock_timeout, settle_time: [s]; backoff: distance reversed after a place [m]; row_margin:
    a filled row's forbidden box is the area grown by this [m]; carry_angular: yaw rate limit
    while holding a brick [rad/s]; carry_accel: (linear [m/s^2], angular [rad/s^2]) ramp
    limits while holding one; wall_pick: a brick this near an arena wall is picked facing the
    wall, as one in a row [m]; long_side_grasp: grasp across the long side
    (:class:`SideApproach`, with ``max_skew`` [rad]) so placed bricks lie along a row;
    off by default: in physics the fingers skew a long-side grasp (measured: 68 mm gap for
    the 63.6 mm side) and the brick swings round when the base turns. With the default
    short-side grasp a placed brick lies across its row, its centre on the slot, moved toward
    the field where needed to keep ``wall_clearance`` [m] from the wall behind.
    """

    reach: float = 0.35
    sense_range: float = 1.5
    fov: float = math.radians(90.0)
    floor_z_max: float = 0.06
    lying_z_max: float = LYING_Z_MAX
    """A brick whose centre is higher than this [m] (but below ``floor_z_max``) is not lying on
    the floor: it rests on another brick or stands on its end. It is seen and can be picked,
    but never counts as seated in a row (pgswarm.core.bricks.LYING_Z_MAX, which the pick
    also uses to set such a brick down flat)."""
    slot_tolerance: float = 0.03
    slot_footprint: tuple[float, float] = (0.035, 0.05)
    occupancy_range: float = 1.0
    """A brick seen farther than this [m] does not make a slot occupied (``slot_states``): the
    pose error (about 1.5 deg) moves it by several cm there."""
    place_reach: float = 0.15
    dock_timeout: float = 25.0
    settle_time: float = 0.4
    backoff: float = 0.15
    row_margin: float = 0.03
    long_side_grasp: bool = False
    max_skew: float = math.radians(8.0)
    wall_clearance: float = 0.01
    wall_pick: float = 0.1
    wall_grasp_clearance: float = 0.021
    """A pick grasps no nearer an arena wall than this [m]: the gripper link (15 mm deep
    either side of the tool point) plus the pose estimate's error; measured, a brick on its
    side touching the north wall was missed 5 times in 5 with the link against the wall."""
    corner_clearance: float = 0.02
    """A base docking to pick next to a wall keeps this gap from the walls beside it [m]
    (:meth:`RobotSkills._facing`: in a corner it turns toward the side wall)."""
    corner_skew: float = math.radians(20.0)
    """Largest angle off the wall normal at which a pick docked in a corner reaches its brick
    [rad] (:meth:`RobotSkills._facing`)."""
    wall_tip: float = 0.2
    """A brick on its side whose long axis points at a wall (within 45 deg of its normal) and
    whose centre is this near it [m] is tipped flat first (:class:`~pgswarm.grasp.TipOver`,
    docked facing the wall), then picked as a flat one: across its length one finger cannot
    get between its end and the wall, and an approach from along the wall puts the base
    through it (measured: an end 1 and 3 cm off the wall, 0 of 3 picked in 240 s)."""
    carry_angular: float = 0.7
    carry_accel: tuple[float, float] = (0.4, 1.5)
    pick_reach_margin: float = 0.05
    """A pick is refused when the brick's estimate is farther than ``reach`` plus this from the
    robot's centre [m]."""
    place_reach_margin: float = 0.1
    """A place is refused when the slot is farther than ``reach`` plus this from the robot's
    centre [m]."""
    carry_margin: float = 0.01
    """Gap kept around a carried brick's far end, beyond the footprint, from walls and
    neighbours [m]."""
    area_margin: float = 0.002
    """An area's rectangle is grown by this [m] on every side when deciding which area holds a
    point (as the twin world's sensor does)."""
    sighting_lifetime: float = 20.0
    """A row counts as seen full only when every slot was seen occupied within this [s]
    (:attr:`pgswarm.core.skills.Skills.sighting_lifetime`): bricks are pushed off rows and
    robots tidy them away, unseen by the others."""
    row_apron: float = 0.05
    """A brick within this of an area's rectangle (in the gap between two rows, or just in front
    of a row) is attributed to the nearest such area, not to the floor [m]: it was pushed or
    dropped out of that row, and taking it counts as taking it out of the row."""
    row_memory: float = 10.0
    """A brick picked where it looks just off every row counts as taken from the row it was
    seen in within this long [s] (the pick's own look moved it by the pose error)."""
    seat_margin: float = 0.015
    """A brick attributed to an area is seated there unless it lies clearly off it: its centre
    outside the area's rectangle grown by this [m], or outside every slot's ``slot_footprint``
    box grown by this. Only then is it misplaced (``Sighting.seated`` False). The margin covers
    the error of a position estimate (the pose error moves every brick seen by 1-3 cm), so
    that bricks sitting well are not taken out and put back for nothing."""
    landed_inset: float = 0.005
    """A placed brick counts as delivered only when seen seated with the rectangle and the slot
    boxes shrunk by this [m] (seen from the docked pose, the estimate is good to about 1 cm):
    one that lands near an edge is not counted, and the robot that let it fall tidies it."""
    obstacle_range: float = 0.6
    """Bricks seen within this distance of the robot's centre are obstacles for the Approach of
    a pick [m]."""
    dock_position_tolerance: float = 0.008
    """Docking at a slot ends when the base is this near its goal position [m]..."""
    dock_heading_tolerance: float = math.radians(1.5)
    """... and this near its goal heading [rad]."""
    backoff_timeout: float = 6.0
    """Longest drive of the back-off after a place [s]."""
    backoff_position_tolerance: float = 0.02
    """The back-off ends when the base is this near its goal position [m]..."""
    backoff_heading_tolerance: float = math.radians(10)
    """... and this near its goal heading [rad]."""
    watch_fov_margin: float = math.radians(10)
    """``row_view`` counts a row only with every slot this far inside the field of view [rad]
    (a brick at the edge of the image is cut off or missed)."""
    watch_clearance: float = 0.2
    """``row_view`` counts a row only when no neighbour's broadcast position lies within this
    of the line of sight to one of its slots [m] (a LoCoBot's base is 0.35 m across)."""


class SideApproach(Approach):
    """An :class:`~pgswarm.grasp.Approach` that grasps the brick across a chosen side.

    The 4-DOF arm cannot turn a held brick, so the grasp decides how the brick lies when placed.
    ``side='short'`` (the default of RobotSkills): fingers across the 31.8 mm side, the stable
    grasp; the brick is held and placed with its long axis along the arm. ``side='long'``: across
    the 63.6 mm side, long axis across the arm, i.e. along a target row when the robot docks
    facing the wall. Of the four square headings only the two giving that side are tried, then
    those headings turned by 10 and 20 deg (a skewed grasp; one already in reach within 20 deg
    is taken as it is); if none is clear (the brick is too near to drive round), it drives first to a waypoint 25 cm
    farther out on one of those headings' lines (the next round drives straight in), or, when
    even that path is blocked and the brick is within 35 cm, backs off 15 cm straight (if no
    brick lies behind) so that the next round can; failing that, the parent's choice stands.

    Args:
        side: 'short' or 'long'; others: as :class:`~pgswarm.grasp.Approach`.
    """

    def __init__(self, *args: Any, side: str = "short", **kwargs: Any):
        super().__init__(*args, **kwargs)
        if side not in ("short", "long"):
            raise ConfigError(f"grasp side '{side}'; sides: short, long", key="side")
        self.side = side

    def goal(
        self, est: BrickEstimate, obstacles: Sequence[tuple[float, float]] = ()
    ) -> tuple[float, float, float] | None:
        """Base goal (x, y [m], heading [rad]) in the robot frame, or None when the brick is
        already square, across the chosen side and in reach."""
        r = math.hypot(est.x - ARM_BASE[0], est.y - ARM_BASE[1])
        bearing = math.atan2(est.y - ARM_BASE[1], est.x - ARM_BASE[0])
        in_reach = self.reach_range[0] <= r <= self.reach_range[1]
        in_reach &= abs(bearing) <= math.radians(60)
        long_side = self.side == "long"
        right_side = grasp_width(est) == BRICK_SIZE[1 if long_side else 0]
        skew = grasp_skew(est)
        if skew <= self.max_skew and in_reach and right_side:
            return None
        best: tuple[float, tuple[float, float, float]] | None = None
        offset = math.pi / 2 if long_side else 0.0
        square = (wrap(est.yaw + offset), wrap(est.yaw + offset + math.pi))
        skewed = [wrap(h + d) for h in square for d in _SKEW_STEPS]
        # Square headings first; when other bricks block every square pose, a skewed one
        # (grasps up to ~30 deg off square still hold, see pgswarm.grasp.skills).
        for tier, headings in enumerate((square, skewed)):
            if tier == 1 and in_reach and right_side and skew <= max(_SKEW_STEPS):
                return None  # no clear square pose, and this skew is as good as a detour gets
            for heading in headings:
                for reach in (self.reach, self.reach - 0.02, self.reach + 0.02):
                    back = reach + ARM_BASE[0]
                    gx, gy = est.x - back * math.cos(heading), est.y - back * math.sin(heading)
                    path = ((0.0, 0.0), (gx, gy))
                    if _segment_distance((est.x, est.y), *path) < self.footprint:
                        continue
                    if any(
                        _segment_distance(p, *path) - self.footprint
                        < min(self.clearance, math.hypot(*p) - self.footprint - 0.002)
                        for p in obstacles
                    ):
                        continue
                    cost = abs(wrap(heading - bearing)) + 3.0 * math.hypot(gx, gy)
                    if best is None or cost < best[0]:
                        best = (cost, (gx, gy, heading))
            if best is not None:
                return best[1]
        # Too near to drive straight round the brick: a waypoint farther out on the wanted
        # heading's line first (the next round then drives straight in).
        for heading in (wrap(est.yaw + offset), wrap(est.yaw + offset + math.pi)):
            back = self.reach + ARM_BASE[0] + 0.25
            wx, wy = est.x - back * math.cos(heading), est.y - back * math.sin(heading)
            path = ((0.0, 0.0), (wx, wy))
            if _segment_distance((est.x, est.y), *path) < self.footprint + 0.02:
                continue
            if any(_segment_distance(p, *path) < self.footprint for p in obstacles):
                continue
            cost = math.hypot(wx, wy)
            if best is None or cost < best[0]:
                best = (cost, (wx, wy, heading))
        if best is not None:
            return best[1]
        near = math.hypot(est.x, est.y) < 0.35
        if near and not any(p[0] < 0 and math.hypot(*p) < 0.4 for p in obstacles):
            return (-0.15, 0.0, 0.0)  # back off straight; the next round has room to go round
        return super().goal(est, obstacles)


_SKEW_STEPS = tuple(math.radians(d) for d in (-10.0, 10.0, -20.0, 20.0))
"""Heading offsets off square tried when no square approach pose is clear [rad]."""


def _segment_distance(
    p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]
) -> float:
    """Distance of point p from the segment a-b [m]."""
    dx, dy = b[0] - a[0], b[1] - a[1]
    length2 = dx * dx + dy * dy
    t = 0.0
    if length2 > 0:
        t = max(0.0, min(1.0, ((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / length2))
    return math.hypot(p[0] - a[0] - t * dx, p[1] - a[1] - t * dy)


class _Action:
    """A multi-tick skill in progress: a key (what was asked) and a generator of statuses."""

    def __init__(self, key: tuple[object, ...], program: Callable[[], Generator[None, None, bool]]):
        self.key = key
        self.program = program()  # yields None while running, returns success


class RobotSkills:
    """:class:`pgswarm.behaviors.skills.Skills` for one robot.

    Args:
        robot: the robot (any backend).
        layout: the map (arena, field, areas).
        pose_source, brick_source: perception; their ``perception`` names must agree.
        neighbours: this robot's neighbour table (fed by the radio).
        rng: this robot's Generator (wander waypoints, back-off times).
        dt: control period [s] (the time between calls).
        drive, config, grasp: the numbers of the base, these and the arm skills.
        kinematics: the arm's IK (shareable between robots of one thread).
    """

    def __init__(
        self,
        robot: Robot,
        layout: Layout,
        pose_source: PoseSource,
        brick_source: BrickSource,
        neighbours: NeighbourTable,
        rng: np.random.Generator,
        dt: float = 0.05,
        drive: DriveConfig | None = None,
        config: SkillsConfig | None = None,
        grasp: GraspConfig | None = None,
        kinematics: ArmKinematics | None = None,
    ):
        if pose_source.perception != brick_source.perception:
            raise ConfigError(
                f"pose source '{pose_source.perception}' and brick source "
                f"'{brick_source.perception}' use different perception levels",
                key="perception",
            )
        if pose_source.perception not in PERCEPTION_LEVELS:
            raise ConfigError(
                f"unknown perception '{pose_source.perception}'; levels: "
                f"{choices(PERCEPTION_LEVELS)}",
                key="perception",
            )
        self.robot = robot
        self.layout = layout
        self.poses = pose_source
        self.bricks = brick_source
        self.perception = pose_source.perception
        self.neighbours = neighbours
        self.rng = rng
        self.dt = dt
        self.drive = drive or DriveConfig()
        self.config = config or SkillsConfig()
        self.grasp = grasp or GraspConfig()
        self.kin = kinematics or ArmKinematics()
        self.planner = LocalPlanner(layout.arena, rng, self.drive)
        self.wanderer = Wanderer(layout.arena, self.drive.radius, rng)
        self._regions: dict[str, Region] = {FIELD: layout.field, **layout.areas}
        self._slots = {name: layout.areas[name].slots() for name in layout.area_order}
        self._filled: dict[str, None] = {}  # areas seen holding a brick (forbidden to drive on)
        self._uncounted: set[int] = set()  # bricks this robot let fall off a row, not delivered
        # brick handle -> (row, robot time [s]) of its latest sighting attributed to a row
        self._row_seen: dict[int, tuple[str, float]] = {}
        self._action: _Action | None = None
        self._pick: Pick | None = None
        self._held: str | None = None
        self._last_twist = (0.0, 0.0)
        self.events: list[SkillEvent] = []  # append-only; see pgswarm.core.events

    # --------------------------------------------------------------- protocol

    @property
    def reach(self) -> float:
        """Pick/place distance from the robot's centre [m]."""
        return self.config.reach

    @property
    def sighting_lifetime(self) -> float | None:
        """SkillsConfig.sighting_lifetime [s]."""
        return self.config.sighting_lifetime

    def pose(self) -> tuple[float, float, float]:
        """The pose estimate (x [m], y [m], heading [rad])."""
        return self.poses.pose()

    def drive_to(self, x: float, y: float, tolerance: float) -> Status:
        """One tick toward (x, y) [m] with local avoidance; SUCCESS (halted) within tolerance."""
        self._cancel()
        pose = self.pose()
        if math.hypot(x - pose[0], y - pose[1]) <= tolerance:
            self._twist(0.0, 0.0)
            return Status.SUCCESS
        self._steer(pose, (x, y))
        return Status.RUNNING

    def wander(self, region: str) -> None:
        """One tick of wandering in the region (areas grown by the reach)."""
        self._cancel()
        reg = self.region(region)
        grow = 0.0 if region == FIELD else self.config.reach
        pose = self.pose()
        box = self.wanderer.bounds(reg, grow)
        wp = self.wanderer.waypoint_for(pose, box, self._boxes(), self.dt)
        self._steer(pose, wp)

    def halt(self) -> None:
        """Zero twist this tick (a multi-tick arm skill in progress is abandoned)."""
        self._cancel()
        self._twist(0.0, 0.0)

    def visible_bricks(self, colour: str | None = None) -> list[Sighting]:
        """Bricks seen now, nearest first (range, field of view, not held)."""
        x, y, h = self.pose()
        cfg = self.config
        cos_half = math.cos(cfg.fov / 2)
        out = []
        held = self._held_at()
        for ob in self.bricks.observe():
            if ob.z > cfg.floor_z_max or (colour is not None and ob.colour != colour):
                continue
            if held is not None and math.hypot(ob.x - held[0], ob.y - held[1]) <= HELD_RADIUS:
                continue  # the brick in the gripper, lowered near the floor
            dx, dy = ob.x - x, ob.y - y
            dist = math.hypot(dx, dy)
            if dist > cfg.sense_range or dx * math.cos(h) + dy * math.sin(h) < cos_half * dist:
                continue
            area = self._row_of(ob.x, ob.y)
            seated = True
            if area is not None:
                self._remember_row(ob.handle, area)
                self._filled[area] = None
                # A brick this robot let fall off a row is its own to tidy, however it looks.
                seated = (
                    ob.handle not in self._uncounted
                    and ob.z <= cfg.lying_z_max
                    and self._seated(area, ob.x, ob.y, cfg.seat_margin)
                )
            out.append(Sighting(ob.handle, ob.colour, ob.x, ob.y, dist, area, seated))
        out.sort(key=lambda s: (s.distance, s.handle))
        return out

    def pick(self, handle: int) -> Status:
        """Grasp brick ``handle`` (multi-tick; physics grasp by friction)."""
        key = ("pick", handle)
        if self._action is None or self._action.key != key:
            self._cancel()
            est = self.bricks.estimate(handle)
            if self.holding() is not None or est is None:
                return Status.FAILURE
            cfg = self.config
            if (
                math.hypot(est.x, est.y) > cfg.reach + cfg.pick_reach_margin
                or est.z > cfg.floor_z_max
            ):
                return Status.FAILURE
            self._action = _Action(key, lambda: self._pick_program(handle))
        return self._advance()

    def holding(self) -> str | None:
        """Colour of the brick in the gripper (the finger gap still says it is there), or None."""
        if self._held is not None and self._pick is not None and not self._pick.holding():
            self._note("dropped", colour=self._held)
            self._held = None
            self._pick = None
        return self._held

    def place(self, area: str, slot: int) -> Status:
        """Place the held brick into slot ``slot`` of ``area`` (dock, place, retreat, back off)."""
        key = ("place", area, slot)
        if self._action is None or self._action.key != key:
            self._cancel()
            slots = self.slots(area)
            if self.holding() is None or not 0 <= slot < len(slots):
                return Status.FAILURE
            x, y, _ = self.pose()
            sx, sy = slots[slot]
            if math.hypot(sx - x, sy - y) > self.config.reach + self.config.place_reach_margin:
                return Status.FAILURE
            if self.slot_states(area)[slot] == SLOT_OCCUPIED:
                return Status.FAILURE
            self._action = _Action(key, lambda: self._place_program(area, slot))
        return self._advance()

    def put_down(self) -> Status:
        """Put the held brick on the floor in front of the robot, retreat and back off."""
        key = ("put_down",)
        if self._action is None or self._action.key != key:
            self._cancel()
            if self.holding() is None:
                return Status.FAILURE
            self._action = _Action(key, self._put_down_program)
        return self._advance()

    def region(self, name: str) -> Region:
        """A region of the map ('field' or an area)."""
        if name not in self._regions:
            raise ConfigError(
                f"unknown region '{name}'; regions: {choices(list(self._regions))}", key="region"
            )
        return self._regions[name]

    def areas(self) -> tuple[str, ...]:
        """Names of the layout's areas, in its order."""
        return self.layout.area_order

    def slots(self, area: str) -> np.ndarray:
        """(capacity, 2) slot centres of an area [m]."""
        if area not in self._slots:
            raise ConfigError(
                f"unknown area '{area}'; areas: {choices(self.layout.area_order)}", key="area"
            )
        return self._slots[area]

    def slot_states(self, area: str, colour: str | None = None) -> np.ndarray:
        """(capacity,) int8: slots within sense range seen free or occupied, others unseen;
        with ``colour``, only a brick of that colour occupies a slot."""
        slots = self.slots(area)
        x, y, _ = self.pose()
        cfg = self.config
        seen = np.hypot(slots[:, 0] - x, slots[:, 1] - y) <= cfg.sense_range
        occupied = np.zeros(len(slots), bool)
        unsure = np.zeros(len(slots), bool)
        held = self._held_at()
        for ob in self.bricks.observe():
            if held is not None and math.hypot(ob.x - held[0], ob.y - held[1]) <= HELD_RADIUS:
                continue  # its own brick, held low over the slot, does not occupy it
            # A brick occupies slots of the row it is attributed to only (a neighbour row's
            # brick seen a few cm off must not fill this row's slots), and only when seen from
            # within occupancy_range: from farther, the pose error is too large to tell which
            # slot it is in, and the slot is reported unseen rather than occupied.
            if ob.z > cfg.floor_z_max or self._row_of(ob.x, ob.y) != area:
                continue
            if colour is not None and ob.colour != colour:
                continue
            hit = np.hypot(slots[:, 0] - ob.x, slots[:, 1] - ob.y) <= cfg.slot_tolerance
            # A brick standing on its end or resting on another does not fill a slot (the
            # world's sensor does not count it) but is in the way: the slot is unsure.
            lying = ob.z <= cfg.lying_z_max
            if lying and math.hypot(ob.x - x, ob.y - y) <= cfg.occupancy_range:
                occupied |= hit
            else:
                unsure |= hit
        out = np.full(len(slots), SLOT_UNSEEN, np.int8)
        out[seen & occupied] = SLOT_OCCUPIED
        out[seen & ~occupied & ~unsure] = SLOT_FREE
        if np.any(seen & occupied):
            self._filled[area] = None
        return out

    @property
    def counts_rows(self) -> bool:
        """True: the camera (or oracle) counts a row it sees whole (:meth:`row_view`)."""
        return True

    def row_view(self, area: str) -> dict[str, int] | None:
        """{colour: n} of the bricks seen lying in ``area`` now (attributed to it as
        ``visible_bricks`` does: the nearest row within ``row_apron``, so the pose error does
        not move a brick out of its row's count; one pushed a little off its row still counts),
        or None unless the whole row is seen well: every slot within ``occupancy_range``,
        ``watch_fov_margin`` inside the field of view, and no neighbour within
        ``watch_clearance`` of the line of sight to it. The held brick is not counted; one this
        robot let fall off a row is (it lies there). Unlike ``visible_bricks`` this marks no
        row as filled (no effect on driving)."""
        slots = self.slots(area)
        x, y, h = self.pose()
        cfg = self.config
        dx, dy = slots[:, 0] - x, slots[:, 1] - y
        dist = np.hypot(dx, dy)
        if np.any(dist > cfg.occupancy_range) or np.any(dist < 1e-6):
            return None
        cos_in = math.cos(max(0.0, cfg.fov / 2 - cfg.watch_fov_margin))
        if np.any(dx * math.cos(h) + dy * math.sin(h) < cos_in * dist):
            return None
        for nx, ny in self.neighbours.positions(self.robot.time()):
            # distance from the neighbour to each segment robot -> slot
            t = np.clip(((nx - x) * dx + (ny - y) * dy) / dist**2, 0.0, 1.0)
            gap = np.hypot(x + t * dx - nx, y + t * dy - ny)
            if np.any(gap < cfg.watch_clearance):
                return None
        out: dict[str, int] = {}
        held = self._held_at()
        for ob in self.bricks.observe():
            if ob.z > cfg.lying_z_max or self._row_of(ob.x, ob.y) != area:
                continue
            if held is not None and math.hypot(ob.x - held[0], ob.y - held[1]) <= HELD_RADIUS:
                continue
            out[ob.colour] = out.get(ob.colour, 0) + 1
        return out

    # ---------------------------------------------------------------- helpers

    def _remember_row(self, handle: int, area: str) -> None:
        """Note that brick ``handle`` was seen in ``area`` now (for a pick's ``row_memory``);
        entries older than that are dropped now and then (a camera's track ids keep coming)."""
        now = self.robot.time()
        self._row_seen[handle] = (area, now)
        if len(self._row_seen) > 256:
            keep = now - self.config.row_memory
            self._row_seen = {h: e for h, e in self._row_seen.items() if e[1] >= keep}

    def _twist(self, v: float, w: float) -> None:
        """Send a base twist; while holding a brick, ramp it within the gentler carry limits
        (a fast turn swings the brick round in the fingers)."""
        cfg = self.config
        if self._held is not None:
            pv, pw = self._last_twist
            dv, dw = cfg.carry_accel[0] * self.dt, cfg.carry_accel[1] * self.dt
            w = max(-cfg.carry_angular, min(cfg.carry_angular, w))
            v = pv + max(-dv, min(dv, v - pv))
            w = pw + max(-dw, min(dw, w - pw))
        self._last_twist = (v, w)
        self.robot.set_base_twist(v, w)

    def _note(
        self,
        kind: SkillEventKind,
        detail: str = "",
        *,
        colour: str | None = None,
        area: str | None = None,
        slot: int | None = None,
        brick: int | None = None,
    ) -> None:
        """Append a skill event at the robot's time now."""
        event = SkillEvent(round(self.robot.time(), 3), kind, colour, area, slot, brick, detail)
        self.events.append(event)

    def _boxes(self) -> list[Box]:
        """The rows seen holding a brick, grown by ``row_margin``, as forbidden boxes. A row
        whose slots are all within sense range and which holds no brick now is free again (a
        brick shoved into it may have been taken out)."""
        if self._filled:
            x, y, _ = self.pose()
            cfg = self.config
            occupied = {
                self._row_of(ob.x, ob.y) for ob in self.bricks.observe() if ob.z <= cfg.floor_z_max
            }
            for name in list(self._filled):
                slots = self._slots[name]
                in_range = bool(
                    np.all(np.hypot(slots[:, 0] - x, slots[:, 1] - y) <= cfg.sense_range)
                )
                if in_range and name not in occupied:
                    del self._filled[name]
        m = self.config.row_margin
        out = []
        for name in self.layout.area_order:
            if name in self._filled:
                a = self.layout.areas[name]
                lo, hi = a.low - m, a.high + m
                out.append((float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1])))
        return out

    def _steer(self, pose: tuple[float, float, float], goal: tuple[float, float]) -> None:
        # A carried brick sticks out of the footprint at the height of the walls and of other
        # robots' arms: keep it clear of them, so that the robot can still turn in place
        # wherever it stops and a neighbour does not knock the brick out of the fingers.
        carried = math.hypot(*self.grasp.carry[:2]) + BRICK_SIZE[1] / 2 + self.config.carry_margin
        margin = max(0.0, carried - self.drive.radius) if self._held is not None else 0.0
        self.planner.wall_margin = margin
        self.planner.neighbour_margin = margin
        v, w = self.planner.command(
            pose, goal, self.neighbours.positions(self.robot.time()), self._boxes(), self.dt
        )
        self._twist(v, w)

    def _area_of(self, x: float, y: float) -> str | None:
        return self.layout.area_at(x, y, self.config.area_margin)

    def _slots_hit(self, area: str, x: float, y: float, grow: float = 0.0) -> np.ndarray:
        """(capacity,) bool: the slots of ``area`` that a brick centred at (x, y) [m] occupies
        (its centre in a slot's ``slot_footprint`` box grown by ``grow`` [m], axes along and
        across the row)."""
        slots = self._slots[area]
        size = self.layout.areas[area].size
        along, across = (v + grow for v in self.config.slot_footprint)
        dx, dy = np.abs(slots[:, 0] - x), np.abs(slots[:, 1] - y)
        if size[0] < size[1]:  # a row along y
            dx, dy = dy, dx
        return (dx < along) & (dy < across)

    def _held_at(self) -> tuple[float, float] | None:
        """World (x, y) [m] of the tool point while a brick is held (the pose estimate and the
        arm's joint angles), else None: a brick seen there is the one in the gripper."""
        if self._held is None:
            return None
        joints = self.robot.joint_states().position
        tool, _ = self.kin.fk(np.array([joints[j] for j in ARM_JOINTS]))
        x, y, h = self.pose()
        c, s = math.cos(h), math.sin(h)
        return (x + c * tool[0] - s * tool[1], y + s * tool[0] + c * tool[1])

    def _row_of(self, x: float, y: float) -> str | None:
        """The row a brick at (x, y) [m] belongs to as far as the robot can tell: the nearest
        area within ``row_apron`` (see SkillsConfig), or None for the floor."""
        return self.layout.area_near(x, y, self.config.row_apron)

    def _cancel(self) -> None:
        """Drop the skill in progress; closing its program runs its ``finally`` clauses (a
        pick ends its grasp session there)."""
        if self._action is not None:
            action, self._action = self._action, None
            action.program.close()
            self.planner.reset()

    def _advance(self) -> Status:
        assert self._action is not None
        try:
            next(self._action.program)
        except StopIteration as done:
            self._action = None
            self.planner.reset()
            return Status.SUCCESS if done.value else Status.FAILURE
        return Status.RUNNING

    def _run_skill(self, skill: ArmSkill) -> Generator[None, None, bool]:
        while skill.tick() is Status.RUNNING:
            yield
        return skill.status is Status.SUCCESS

    def _settle(self) -> Generator[None, None, None]:
        for _ in range(max(1, round(self.config.settle_time / self.dt))):
            self._twist(0.0, 0.0)
            yield

    def _pick_program(self, handle: int) -> Generator[None, None, bool]:
        """Pick brick ``handle`` inside a grasp session of the brick source: begun before the
        program's first estimate, ended however the program ends (success, failure, an
        exception, or ``close()`` when the skill is cancelled)."""
        self.bricks.begin_grasp(handle)
        try:
            return (yield from self._pick_steps(handle))
        finally:
            self.bricks.end_grasp()

    def _pick_steps(self, handle: int) -> Generator[None, None, bool]:
        yield from self._settle()
        seen = next((o for o in self.bricks.observe() if o.handle == handle), None)
        # A brick in a row, or against a wall, is picked docked square to it (as for a
        # place): the arm reaches straight in and never sweeps into the wall or along the
        # row; the pick then grasps from where the base stands. ``docked`` says where. One
        # on its side is the exception (below).
        docked: str | None = None
        normal: np.ndarray | None = None
        row = None if seen is None else self._row_of(seen.x, seen.y)  # the brick's row, if any
        if seen is not None and row is None:
            # Near a row's edge the pose error (1-3 cm) moves a brick in and out of the row's
            # apron: one seen in a row moments ago is still that row's (its pick a removal).
            last = self._row_seen.get(handle)
            if last is not None and self.robot.time() - last[1] <= self.config.row_memory:
                row = last[0]
        lying_max = self.config.lying_z_max
        if seen is not None and on_its_end(seen.local):
            # Standing on its end: tip it over first, facing the wall near it (or the way the
            # robot looks at it); then it is picked as it lies.
            x, y, _ = self.pose()
            ahead = np.array([seen.x - x, seen.y - y])
            ahead /= max(float(np.hypot(*ahead)), 1e-9)
            wall = self._wall_near(seen.x, seen.y)
            seen = yield from self._tip_over(handle, seen, ahead if wall is None else wall, True)
            if seen is None:
                return False
        sideways = seen is not None and on_its_side(seen.local) and seen.z <= lying_max
        if sideways and seen is not None and (wall := self._pointing_at_wall(seen)) is not None:
            seen = yield from self._tip_over(handle, seen, wall, False)
            if seen is None:
                return False
            sideways = on_its_side(seen.local) and seen.z <= lying_max
        if seen is not None and not sideways:
            # (one on its side on the floor needs its long side across the fingers: the
            # approach drives round to grasp it so, in a row too: one lying across a row is
            # reached from along the row, the base over the rows in front, which a fill keeps
            # empty. One resting on another, or on its end, is docked for as before.)
            if row is not None:
                docked, normal = row, self._row_normal(self.layout.areas[row])
            elif (wall := self._wall_near(seen.x, seen.y)) is not None:
                docked, normal = "the wall", wall
        if seen is not None and normal is not None:
            if not (yield from self._dock_facing(normal, np.array([seen.x, seen.y]))):
                self._note(
                    "pick_failed",
                    f"could not dock at {docked}",
                    colour=seen.colour,
                    area=row,
                    brick=handle,
                )
                return False
            yield from self._settle()

        def estimate() -> BrickEstimate | None:
            return self.bricks.estimate(handle)

        def obstacles() -> list[tuple[float, float]]:
            out = []
            for ob in self.bricks.observe():
                near = math.hypot(ob.local.x, ob.local.y) < self.config.obstacle_range
                if ob.handle != handle and ob.z <= self.config.floor_z_max and near:
                    out.append((ob.local.x, ob.local.y))
            return out

        first = estimate()
        tipped = first is not None and on_its_side(first)
        approach = (
            None
            if docked is not None
            else SideApproach(
                self.robot,
                self.kin,
                estimate,
                self.grasp,
                self.dt,
                obstacles=obstacles,
                max_skew=self.config.max_skew,
                side="long" if self.config.long_side_grasp or tipped else "short",
                rounds=4,
            )
        )
        pick = Pick(
            self.robot,
            self.kin,
            estimate,
            self.grasp,
            self.dt,
            approach=approach,
            carry=docked is None,  # docked: back off before the arm swings round
            keep_clear=self._clear_of_walls,
        )
        ok = yield from self._run_skill(pick)
        if docked is not None:
            yield from self._back_off()  # clear of the row or wall before the arm swings
            if ok:
                ok = yield from self._run_skill(
                    Carry(self.robot, self.kin, pick, self.grasp, self.dt)
                )
        colour = next((o.colour for o in self.bricks.observe() if o.handle == handle), "?")
        if ok:
            self._pick = pick
            self._held = colour
            uncounted = handle in self._uncounted
            self._uncounted.discard(handle)
            self._note(
                "picked",
                f"in {pick.attempts_used} attempt(s), width {(pick.width or 0) * 1e3:.1f} mm, "
                + (f"from {docked}" if approach is None else f"approached {approach.moved}")
                + (" (one it let fall off a row)" if uncounted else ""),
                colour=colour,
                area=None if uncounted else row,
                brick=handle,
            )
        else:
            self._uncounted.discard(handle)  # it is for whoever finds it next, as it looks
            self._note(
                "pick_failed",
                f"{pick.failure}: {pick.detail}",
                colour=colour,
                area=row,
                brick=handle,
            )
            yield from self._run_skill(Retreat(self.robot, self.kin, self.grasp, self.dt))
        return ok

    def _clear_of_walls(self, point: np.ndarray) -> np.ndarray:
        """A grasp point (3,) in the robot frame [m] moved, where needed, to keep the gripper
        link ``wall_grasp_clearance`` [m] from every arena wall (by the pose estimate): a brick
        lying against a wall is grasped off its centre, the pads on its ends still."""
        x, y, h = self.pose()
        c, s = math.cos(h), math.sin(h)
        world = np.array([x + c * point[0] - s * point[1], y + s * point[0] + c * point[1]])
        limit = np.asarray(self.layout.arena, float) / 2 - self.config.wall_grasp_clearance
        shift = np.clip(world, -limit, limit) - world
        if not shift.any():
            return point
        local = np.array([c * shift[0] + s * shift[1], -s * shift[0] + c * shift[1]])
        return np.array([point[0] + local[0], point[1] + local[1], point[2]])

    def _pointing_at_wall(self, seen: BrickObservation) -> np.ndarray | None:
        """(2,) outward normal of the wall within ``wall_tip`` [m] of brick ``seen`` that its
        long axis points at (within 45 deg), or None."""
        half = np.asarray(self.layout.arena, float) / 2
        yaw = seen.local.yaw + self.pose()[2]  # the long axis in the world
        along_x = abs(math.cos(yaw)) >= abs(math.sin(yaw))
        gaps = (
            [half[0] - seen.x, half[0] + seen.x]
            if along_x
            else [half[1] - seen.y, half[1] + seen.y]
        )
        k = int(np.argmin(gaps))
        if gaps[k] > self.config.wall_tip:
            return None
        return np.array(
            [[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0], [0.0, -1.0]][k + (0 if along_x else 2)]
        )

    def _tip_over(
        self, handle: int, seen: BrickObservation, normal: np.ndarray, on_end: bool
    ) -> Generator[None, None, BrickObservation | None]:
        """Dock facing along ``normal`` (a wall's, or the way to the brick) with the brick
        dead ahead, tip it over (:class:`TipOver`: a brick on its side onto its flat face,
        ``on_end``: one standing on its end onto a side or face), and return how it is seen
        now (None, after a ``pick_failed`` note: no dock, or lost)."""
        if not (yield from self._dock_facing(normal, np.array([seen.x, seen.y]))):
            self._note(
                "pick_failed",
                "could not dock to tip it over",
                colour=seen.colour,
                brick=handle,
            )
            return None
        yield from self._settle()

        def obstacles() -> list[tuple[float, float]]:
            out = [
                (ob.local.x, ob.local.y)
                for ob in self.bricks.observe()
                if ob.handle != handle and ob.z <= self.config.floor_z_max
            ]
            # and the nearest point of each wall (a sweep toward a side wall in a corner)
            x, y, h = self.pose()
            c, s = math.cos(h), math.sin(h)
            half = np.asarray(self.layout.arena, float) / 2
            for wx, wy in (
                (half[0], seen.y),
                (-half[0], seen.y),
                (seen.x, half[1]),
                (seen.x, -half[1]),
            ):
                dx, dy = wx - x, wy - y
                out.append((c * dx + s * dy, -s * dx + c * dy))
            return out

        tip = TipOver(
            self.robot,
            self.kin,
            lambda: self.bricks.estimate(handle),
            self.grasp,
            self.dt,
            obstacles=obstacles,
            standing=on_end,
        )
        ok = yield from self._run_skill(tip)
        yield from self._settle()
        after = next((o for o in self.bricks.observe() if o.handle == handle), None)
        if on_end:
            flat = after is not None and after.z <= self.config.lying_z_max
        else:
            flat = after is not None and not on_its_side(after.local)
        self._note(
            "tipped" if ok and flat else "tip_failed",
            ("tipped over, off its end" if on_end else "tipped flat")
            if ok and flat
            else (
                f"{tip.failure}: {tip.detail}"
                if not ok
                else ("still on its end" if on_end else "still on its side")
                if after
                else "lost from view"
            ),
            colour=seen.colour,
            brick=handle,
        )
        if after is None:
            self._note(
                "pick_failed", "lost from view after tipping", colour=seen.colour, brick=handle
            )
        return after

    def _row_normal(self, area: Area) -> np.ndarray:
        """(2,) unit vector across the area's long side, away from the field."""
        field = np.asarray(self.layout.field.center)
        centre = np.asarray(area.center)
        if area.size[0] >= area.size[1]:
            return np.array([0.0, 1.0 if centre[1] >= field[1] else -1.0])
        return np.array([1.0 if centre[0] >= field[0] else -1.0, 0.0])

    def _wall_near(self, x: float, y: float) -> np.ndarray | None:
        """(2,) outward unit normal of the arena wall within ``wall_pick`` [m] of (x, y) [m]
        (the nearest, in a corner), or None."""
        half = np.asarray(self.layout.arena, float) / 2
        gaps = [half[0] - x, half[0] + x, half[1] - y, half[1] + y]
        k = int(np.argmin(gaps))
        if gaps[k] > self.config.wall_pick:
            return None
        return [
            np.array([1.0, 0.0]),
            np.array([-1.0, 0.0]),
            np.array([0.0, 1.0]),
            np.array([0.0, -1.0]),
        ][k]

    def _facing(self, normal: np.ndarray, xy: np.ndarray) -> tuple[float, float, float]:
        """Base pose with the waist ``place_reach`` behind ``xy`` (2,) [m] along ``normal``
        (2,), so the arm reaches ``xy`` along ``normal``: facing along it, or, in a corner
        (the base would come nearer a side wall than its radius plus ``corner_clearance``),
        turned toward that wall by as little as keeps it clear (15 deg steps, up to 90 deg:
        then the arm reaches out to the side), and if that is not enough, reaching ``xy``
        skewed by up to ``corner_skew`` [rad] from ``normal`` (grasps up to ~30 deg off square
        still hold: pgswarm.grasp). No pose clear of the walls: the square one."""
        cfg = self.config
        normal = np.asarray(normal, float)
        xy = np.asarray(xy, float)
        ahead = math.atan2(normal[1], normal[0])
        half = np.asarray(self.layout.arena, float) / 2 - BASE_RADIUS - cfg.corner_clearance
        skews = (0.0, cfg.corner_skew / 2, -cfg.corner_skew / 2, cfg.corner_skew, -cfg.corner_skew)
        turns = (0.0, *(sign * k * math.radians(15) for k in range(1, 7) for sign in (1, -1)))
        for skew in skews:
            reach = ahead + skew
            waist = xy - cfg.place_reach * np.array([math.cos(reach), math.sin(reach)])
            for turn in turns:
                h = reach + turn
                centre = waist - ARM_BASE[0] * np.array([math.cos(h), math.sin(h)])
                if np.all(np.abs(centre) <= half):
                    return (float(centre[0]), float(centre[1]), float(wrap(h)))
        centre = xy - (cfg.place_reach + ARM_BASE[0]) * normal
        return (float(centre[0]), float(centre[1]), ahead)

    def _dock_facing(self, normal: np.ndarray, xy: np.ndarray) -> Generator[None, None, bool]:
        """Dock at :meth:`_facing` for reaching ``xy`` along ``normal``, the arm ready
        (:class:`~pgswarm.grasp.Ready`) toward it: before driving when the base will face along
        ``normal`` (the arm ahead never sweeps sideways into the wall), after docking when it
        is turned in a corner (then ahead of the base would be the side wall). False: the
        dock timed out."""
        goal = self._facing(normal, xy)
        # turned: the brick is not dead ahead of the docked base (more than the skew allows)
        x, y, h = goal
        bearing = math.atan2(float(xy[1]) - y, float(xy[0]) - x) - h
        turned = abs(wrap(bearing)) > self.config.corner_skew + 1e-6
        free = self.holding() is None
        if free and not turned:
            ready = Ready(self.robot, self.kin, self.grasp, self.dt, self.config.place_reach)
            yield from self._run_skill(ready)
        if not (yield from self._dock(goal)):
            return False
        if free and turned:
            x, y, h = self.pose()
            dx, dy = float(xy[0]) - x, float(xy[1]) - y
            local = (math.cos(h) * dx + math.sin(h) * dy, -math.sin(h) * dx + math.cos(h) * dy)
            bearing = math.atan2(local[1] - ARM_BASE[1], local[0] - ARM_BASE[0])
            yield from self._run_skill(
                Ready(self.robot, self.kin, self.grasp, self.dt, 0.09, bearing=bearing)
            )
        return True

    def _dock_pose(self, area: Area, slot_xy: np.ndarray) -> tuple[float, float, float]:
        """Base pose that puts ``slot_xy`` dead ahead of the waist at ``place_reach``, facing
        away from the field across the area's long side."""
        return self._facing(self._row_normal(area), slot_xy)

    def _bricks_in_rows(self) -> dict[int, tuple[str, bool]]:
        """The bricks seen on the floor in a row now: handle -> (the row it is attributed to,
        see ``_row_of``; whether it is clearly seated there, ``landed_inset``)."""
        out = {}
        for ob in self.bricks.observe():
            if ob.z <= self.config.floor_z_max and (row := self._row_of(ob.x, ob.y)) is not None:
                lying = ob.z <= self.config.lying_z_max
                seated = lying and self._seated(row, ob.x, ob.y, -self.config.landed_inset)
                out[ob.handle] = (row, seated)
        return out

    def _seated(self, area: str, x: float, y: float, margin: float) -> bool:
        """Whether a brick seen centred at (x, y) [m] sits in ``area``: its centre inside the
        area's rectangle and inside one of its slots' ``slot_footprint`` boxes, both grown by
        ``margin`` [m] (negative: shrunk)."""
        inside = (
            self.layout.area_near(x, y, margin) == area
            if margin >= 0
            else self.layout.area_at(x, y, margin) == area
        )
        return inside and bool(np.any(self._slots_hit(area, x, y, margin)))

    def _clear_of_wall(self, slot_xy: np.ndarray, heading: float) -> np.ndarray:
        """Place point for a slot: moved back along the docking heading [rad] so that a
        brick held along the arm (long axis radial) keeps ``wall_clearance`` from the wall."""
        if self.config.long_side_grasp:
            return np.asarray(slot_xy, float)
        n = np.array([math.cos(heading), math.sin(heading)])
        half = np.asarray(self.layout.arena, float) / 2
        reach_out = BRICK_SIZE[1] / 2 + self.config.wall_clearance
        limit = float(np.abs(n) @ half) - reach_out  # wall position along n, minus the brick
        along = float(np.asarray(slot_xy) @ n)
        shift = max(0.0, along - limit)
        return np.asarray(slot_xy, float) - shift * n

    def _dock(self, goal: tuple[float, float, float]) -> Generator[None, None, bool]:
        """Go-to-pose without avoidance, waiting while a neighbour is too close ahead."""
        t = 0.0
        while True:
            pose = self.pose()
            cfg = self.config
            v, w, arrived = go_to_pose(
                pose, goal, cfg.dock_position_tolerance, cfg.dock_heading_tolerance
            )
            if arrived:
                self._twist(0.0, 0.0)
                return True
            if v > 0 and self._blocked(pose):
                v = 0.0
            self._twist(v, w)
            yield
            t += self.dt
            if t > self.config.dock_timeout:
                self._twist(0.0, 0.0)
                return False

    def _blocked(self, pose: tuple[float, float, float]) -> bool:
        x, y, h = pose
        for nx, ny in self.neighbours.positions(self.robot.time()):
            dx, dy = nx - x, ny - y
            d = math.hypot(dx, dy)
            if d - 2 * self.drive.radius < self.drive.safety and (
                dx * math.cos(h) + dy * math.sin(h) > 0
            ):
                return True
        return False

    def _back_off(self) -> Generator[None, None, None]:
        x, y, h = self.pose()
        d = self.config.backoff
        goal = (x - d * math.cos(h), y - d * math.sin(h), h)
        t = 0.0
        cfg = self.config
        while t < cfg.backoff_timeout:
            v, w, arrived = go_to_pose(
                self.pose(), goal, cfg.backoff_position_tolerance, cfg.backoff_heading_tolerance
            )
            if arrived:
                break
            self._twist(v, w)
            yield
            t += self.dt
        self._twist(0.0, 0.0)

    def _place_program(self, area: str, slot: int) -> Generator[None, None, bool]:
        slot_xy = self.slots(area)[slot]
        goal = self._dock_pose(self.layout.areas[area], slot_xy)
        if not (yield from self._dock(goal)):
            self._note("place_failed", "could not dock", colour=self._held, area=area, slot=slot)
            return False
        yield from self._settle()
        if self.slot_states(area)[slot] == SLOT_OCCUPIED:
            self._note("place_failed", "occupied", colour=self._held, area=area, slot=slot)
            return False
        x, y, h = self.pose()
        target = self._clear_of_wall(slot_xy, goal[2])
        dx, dy = float(target[0]) - x, float(target[1]) - y
        local = (math.cos(h) * dx + math.sin(h) * dy, -math.sin(h) * dx + math.cos(h) * dy)
        before = self._bricks_in_rows()
        colour = self._held
        ok = yield from self._release(local)
        new = {h: v for h, v in self._bricks_in_rows().items() if h not in before}
        landed = any(v == (area, True) for v in new.values())
        if not landed:
            # A new brick seen in the rows but not seated in this one (it bounced into a gap,
            # out in front, or into the next row) was not delivered: it is not counted, so
            # taking it again is not a removal either (see ``_pick_steps``).
            self._uncounted.update(new)
        if not ok and self._held is None and landed:
            # The fingers lost the brick late in the descent, but the camera now sees a brick
            # seated in the row that was not there before: delivered.
            ok = True
            self._note(
                "slipped_into_row",
                f"the brick landed in slot {slot}'s row",
                colour=colour,
                area=area,
                slot=slot,
            )
        elif ok and not landed:
            ok = False  # released, but no new brick is seen seated in the row
            self._note(
                "missed_row",
                "no new brick seen seated in the row" + (" (one landed off it)" if new else ""),
                colour=colour,
                area=area,
                slot=slot,
            )
        self._note("placed" if ok else "place_failed", colour=colour, area=area, slot=slot)
        return ok

    def _put_down_program(self) -> Generator[None, None, bool]:
        yield from self._settle()
        colour = self._held
        ok = yield from self._release((ARM_BASE[0] + self.config.place_reach, 0.0))
        self._note("put_down" if ok else "put_down_failed", colour=colour, area=FIELD)
        return ok

    def _release(self, local: tuple[float, float]) -> Generator[None, None, bool]:
        place = Place(self.robot, self.kin, local, self._pick, self.grasp, self.dt)
        ok = yield from self._run_skill(place)
        if not ok:
            self._note("release_failed", f"{place.failure}: {place.detail}", colour=self._held)
        if not ok and self._pick is not None and self._pick.holding():
            return False  # still holding (IK failed or timeout): keep the brick
        self._held = None
        self._pick = None
        yield from self._run_skill(Retreat(self.robot, self.kin, self.grasp, self.dt))
        yield from self._back_off()
        return ok
