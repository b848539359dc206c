"""The fast 2D flat world: a MASON-style continuous space of disc robots and point bricks.

Built from a :class:`pgswarm.scenario.Layout`: bricks of four colours scattered in the field
(seeded), target areas of slots against the wall, robots as discs of the LoCoBot's radius that
never overlap, and an external sensor near the drop-off. One :meth:`FlatWorld.step` moves every
robot at once (numpy, vectorised over robots); behaviours talk to the world only through
:class:`FlatRobot`, the flat world's implementation of :class:`pgswarm.core.skills.Skills`,
which records per-robot intents that the next step applies in one batch.

Model (one tick = ``dt`` = 0.2 s by default):
- A robot moves at most ``max_speed`` [m/s] (0.3 m/s, a LoCoBot's base) toward its commanded
  point; its heading (the camera's direction) follows its direction of travel, turning at most
  ``max_turn_rate`` [rad/s]. A robot that makes no progress for a while detours sideways.
- Local avoidance: robots within ``avoid_range`` [m] of contact push each other's commanded
  velocity apart, with a sideways bias so that head-on pairs pass right-to-right.
- Hard separation: after a move, overlapping pairs are pushed apart along their centre line
  (so crowds slide past each other), each displacement is capped at ``max_speed * dt``, and any
  pair still overlapping has its moves halved, then undone. So robots never overlap, never
  move faster than ``max_speed`` and stay inside the arena walls.
- Bricks are points, not obstacles (Duplo bricks are small next to a LoCoBot). A brick lies on
  the floor, sits in one slot of an area, or is held by one robot.
- The camera sees bricks within ``sense_range`` [m] and ``fov`` [rad] of the heading; slots of an
  area within ``sense_range`` are seen as free or occupied (the camera can pan). The arm reaches
  ``reach`` [m] from the robot's centre; a pick takes ``pick_ticks`` and fails with probability
  ``p_pick_fail``; a place or put-down takes ``place_ticks``.
- Perception and localisation are exact (fidelity "flat": the pose and sightings a real robot
  would estimate, without noise).

Everything random draws from one numpy Generator seeded at construction, in robot order.
"""

from __future__ import annotations

import math
from bisect import bisect_left, bisect_right
from dataclasses import dataclass, field

import numpy as np

from pgswarm.core.events import Delivery, SkillEvent, SkillEventKind, delivery_of
from pgswarm.core.geometry import wrap
from pgswarm.core.skills import FIELD, SLOT_FREE, SLOT_OCCUPIED, SLOT_UNSEEN, Sighting
from pgswarm.core.status import Status
from pgswarm.errors import ConfigError, PgswarmError, choices
from pgswarm.facts import BASE_RADIUS as LOCOBOT_RADIUS  # re-exported: base radius [m]
from pgswarm.scenario import BRICK_COLORS, Layout, Region

__all__ = ["LOCOBOT_RADIUS", "FlatConfig", "FlatRobot", "FlatWorld", "WorldError"]


_HALT, _DRIVE, _WANDER = 0, 1, 2
_NO_ACT, _PICK, _PLACE, _PUT = 0, 1, 2, 3
_FLOOR, _SLOT, _HELD = 0, 1, 2
_WANDER_PATIENCE = 150  # ticks before a wander waypoint is given up
_STUCK_TICKS = 15  # ticks of little progress before a detour
_DETOUR_TICKS = 20  # length of a detour [ticks]
_COLUMN_WIDTH = 0.5  # width of the brick columns that sightings scan [m]
_DETOUR_COS, _DETOUR_SIN = math.cos(math.radians(70)), math.sin(math.radians(70))


def _view_box(
    x: float, y: float, ch: float, sh: float, range_m: float, fov: float
) -> tuple[float, float, float, float]:
    """Axis-aligned box (x0, y0, x1, y1) [m] around the camera's view from (x, y) [m] facing
    the unit direction (ch, sh): the sector of radius ``range_m`` [m] and angle ``fov`` [rad]
    (the whole disc for fov >= pi), grown by a margin of 1e-6 m, far more than the rounding
    of this box or of the exact per-brick tests, so no brick those accept lies outside."""
    margin = 1e-6
    r = range_m
    if fov >= math.pi:
        return x - r - margin, y - r - margin, x + r + margin, y + r + margin
    c, s = math.cos(fov / 2), math.sin(fov / 2)
    # The sector's corners: the apex and the ends of its arc (the direction turned by -+fov/2).
    ax, ay = x + r * (ch * c + sh * s), y + r * (sh * c - ch * s)
    bx, by = x + r * (ch * c - sh * s), y + r * (sh * c + ch * s)
    x0, x1 = min(x, ax, bx), max(x, ax, bx)
    y0, y1 = min(y, ay, by), max(y, ay, by)
    # The arc reaches its extreme along an axis where that axis' direction is in the sector.
    if ch >= c:
        x1 = x + r
    if -ch >= c:
        x0 = x - r
    if sh >= c:
        y1 = y + r
    if -sh >= c:
        y0 = y - r
    return x0 - margin, y0 - margin, x1 + margin, y1 + margin


class WorldError(PgswarmError):
    """A request the flat world cannot honour (unknown robot, duplicate id, no free space)."""


@dataclass(frozen=True)
class FlatConfig:
    """Physical constants of the flat world.

    dt: tick [s]; radius: robot disc radius [m]; max_speed: [m/s]; max_turn_rate: [rad/s];
    avoid_range: gap between discs below which avoidance acts [m]; sense_range: camera range [m];
    fov: camera horizontal field of view [rad]; reach: arm reach from the centre [m];
    pick_ticks, place_ticks: durations [ticks]; p_pick_fail: probability a grasp fails.
    """

    dt: float = 0.2
    radius: float = LOCOBOT_RADIUS
    max_speed: float = 0.3
    max_turn_rate: float = 2.0
    avoid_range: float = 0.12
    sense_range: float = 1.5
    fov: float = math.radians(90.0)
    reach: float = 0.35
    pick_ticks: int = 5
    place_ticks: int = 3
    p_pick_fail: float = 0.0
    waypoint_tolerance: float = 0.15
    """A wandering robot whose centre is within this of its waypoint has reached it [m]."""
    stuck_fraction: float = 0.3
    """A driving robot that moves less than this fraction of its commanded step in a tick makes
    little progress (``_STUCK_TICKS`` such ticks start a detour) [1]."""
    put_gap: float = 0.05
    """A brick put down (not in a slot) lands this far ahead of the robot's disc [m]."""


@dataclass
class _Agents:
    """Per-robot arrays, one row per robot ever added (rows of removed robots stay, unused)."""

    ids: list[str] = field(default_factory=list)
    alive: list[bool] = field(default_factory=list)
    pos: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    heading: np.ndarray = field(default_factory=lambda: np.zeros(0))
    mode: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int8))
    goal: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    region: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    waypoint: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    wp_age: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    wp_region: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    stuck: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    detour: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))

    def grow(self, n: int) -> None:
        """Append n rows (zeros, halted, no waypoint)."""
        self.pos = np.concatenate([self.pos, np.zeros((n, 2))])
        self.heading = np.concatenate([self.heading, np.zeros(n)])
        self.mode = np.concatenate([self.mode, np.zeros(n, np.int8)])
        self.goal = np.concatenate([self.goal, np.zeros((n, 2))])
        self.region = np.concatenate([self.region, np.zeros(n, np.int64)])
        self.waypoint = np.concatenate([self.waypoint, np.zeros((n, 2))])
        self.wp_age = np.concatenate([self.wp_age, np.zeros(n, np.int64)])
        self.wp_region = np.concatenate([self.wp_region, np.full(n, -1, np.int64)])
        self.stuck = np.concatenate([self.stuck, np.zeros(n, np.int64)])
        self.detour = np.concatenate([self.detour, np.zeros(n, np.int64)])


class FlatWorld:
    """A flat world of robots and bricks built from a layout.

    Args:
        layout: arena, field, areas with slots, brick counts, sensor.
        seed: seeds the world's numpy Generator (brick scatter, spawn points, wander, grasps).
        config: physical constants (defaults: LoCoBot PX100, dt 0.2 s).
        bricks_per_colour: override the layout's brick counts (same number of each colour of the
            layout), or None for the layout's counts.
        robots: robots to add at random free spots of the field (ids a0, a1, ...).
    """

    def __init__(
        self,
        layout: Layout,
        seed: int,
        config: FlatConfig | None = None,
        bricks_per_colour: int | None = None,
        robots: int = 0,
    ):
        self.layout = layout
        self.config = cfg = config or FlatConfig()
        self.rng = np.random.default_rng(seed)
        self.tick = 0
        self.deliveries: list[Delivery] = []
        half = np.asarray(layout.arena, float) / 2
        self._lo = -half + cfg.radius
        self._hi = half - cfg.radius
        # Regions robots can use: 0 = field, 1.. = areas in layout order; wander boxes are the
        # regions grown by the arm's reach and clipped to where a robot centre can be.
        self.region_names: tuple[str, ...] = (FIELD, *layout.area_order)
        self._regions: dict[str, Region] = {FIELD: layout.field, **layout.areas}
        boxes = []
        for name in self.region_names:
            reg = self._regions[name]
            grow = 0.0 if name == FIELD else cfg.reach
            lo = np.maximum(reg.low - grow, self._lo)
            hi = np.minimum(reg.high + grow, self._hi)
            boxes.append(np.concatenate([lo, np.maximum(hi, lo)]))
        self._boxes = np.asarray(boxes)  # (R, 4) lo_x, lo_y, hi_x, hi_y
        self._slots = {name: layout.areas[name].slots() for name in layout.area_order}
        self._slot_lists = {name: s.tolist() for name, s in self._slots.items()}
        self.slot_brick = {name: np.full(len(s), -1, np.int64) for name, s in self._slots.items()}
        # Bricks.
        counts = dict(layout.bricks)
        if bricks_per_colour is not None:
            counts = dict.fromkeys(counts, bricks_per_colour)
        colours = [c for c in BRICK_COLORS for _ in range(counts.get(c, 0))]
        self.brick_colour = np.array([BRICK_COLORS.index(c) for c in colours], np.int64)
        m = len(colours)
        self.brick_xy = self._field_points(m)
        self.brick_state = np.full(m, _FLOOR, np.int8)
        self.brick_area = np.full(m, -1, np.int64)  # index into layout.area_order when in a slot
        self.brick_slot = np.full(m, -1, np.int64)
        self.brick_holder = np.full(m, -1, np.int64)  # robot row holding or grasping it
        self._visible_cache: dict[
            int, tuple[np.ndarray, np.ndarray, np.ndarray, list[int], list[str], list[str | None]]
        ] = {}
        self._vis_columns: dict[
            int,
            tuple[list[list[float]], list[list[float]], list[list[int]]],
        ] = {}
        # Brick columns for sightings: every x a brick can have (it lies in the arena or is
        # clipped to it), with a column of margin on each side.
        self._col_base = math.floor(-half[0] / _COLUMN_WIDTH) - 1
        self._n_cols = math.floor(half[0] / _COLUMN_WIDTH) - self._col_base + 2
        # Robots.
        self._a = _Agents()
        self._pair_cache: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._rows: dict[str, int] = {}
        self._alive_rows = np.zeros(0, np.int64)
        self._pos_list: list[list[float]] = []
        self._heading_list: list[float] = []
        self._held: list[int] = []
        self._events: list[list[SkillEvent]] = []  # per robot row, append-only
        self._act_kind: list[int] = []
        self._act_target: list[tuple[int, int]] = []
        self._act_timer: list[int] = []
        self._act_touched: list[bool] = []
        self._acting: dict[int, None] = {}  # rows with a pick/place in progress, in start order
        self._next_id = 0
        for _ in range(robots):
            self.add_robot()

    # ----------------------------------------------------------------- robots

    @property
    def dt(self) -> float:
        """One tick [s]."""
        return self.config.dt

    @property
    def fidelity(self) -> str:
        """'flat': exact perception and localisation, kinematic motion, scripted grasps."""
        return "flat"

    @property
    def can_add_robots(self) -> bool:
        """Robots may join at any tick."""
        return True

    @property
    def robot_ids(self) -> list[str]:
        """Ids of the robots now in the world, in the order they were added."""
        return [self._a.ids[r] for r in self._alive_rows.tolist()]

    def add_robot(self) -> str:
        """Add a robot at a random free spot of the field; returns its id (a0, a1, ...).

        Raises:
            WorldError: no free spot was found.
        """
        while f"a{self._next_id}" in self._rows or f"a{self._next_id}" in self._a.ids:
            self._next_id += 1
        robot_id = f"a{self._next_id}"
        self._next_id += 1
        self.add_agent(robot_id)
        return robot_id

    def add_agent(self, agent_id: str, xy: tuple[float, float] | None = None) -> FlatRobot:
        """Add a robot with a chosen id at xy [m] (None: a random free spot in the field), for
        scripted set-ups; returns its skills.

        Raises:
            WorldError: the id is taken, or no free spot was found.
        """
        if agent_id in self._rows:
            raise WorldError(f"robot '{agent_id}' already exists; robots: {self.robot_ids}")
        if xy is None:
            xy = self._free_spot()
        elif self._overlaps(np.asarray(xy, float)):
            raise WorldError(f"robot '{agent_id}' at {tuple(xy)} would overlap another robot")
        row = len(self._a.ids)
        self._a.grow(1)
        self._a.ids.append(agent_id)
        self._a.alive.append(True)
        self._a.pos[row] = np.clip(np.asarray(xy, float), self._lo, self._hi)
        self._a.heading[row] = self.rng.uniform(-math.pi, math.pi)
        self._held.append(-1)
        self._events.append([])
        self._act_kind.append(_NO_ACT)
        self._act_target.append((-1, -1))
        self._act_timer.append(0)
        self._act_touched.append(False)
        self._rows[agent_id] = row
        self._reindex()
        return FlatRobot(self, row)

    def remove_robot(self, robot_id: str) -> None:
        """Take a robot out of the world; a brick it held goes back to a random spot in the field.

        Raises:
            WorldError: unknown robot.
        """
        row = self._row(robot_id)
        self._cancel_action(row)
        brick = self._held[row]
        if brick >= 0:
            self._held[row] = -1
            self.brick_holder[brick] = -1
            self.brick_state[brick] = _FLOOR
            self.brick_xy[brick] = self._field_points(1)[0]
            self._bricks_moved()
        self._a.alive[row] = False
        del self._rows[robot_id]
        self._reindex()

    def robot(self, robot_id: str) -> FlatRobot:
        """The skills of a robot in the world."""
        return FlatRobot(self, self._row(robot_id))

    def positions(self) -> dict[str, tuple[float, float]]:
        """Positions of the robots now in the world, by id [m]."""
        pos = self._pos_list
        return {aid: (pos[r][0], pos[r][1]) for aid, r in self._rows.items()}

    def agents_near(self, xy: tuple[float, float], range_m: float) -> list[str]:
        """Ids of the robots within range_m [m] of xy [m] (for an external sensor)."""
        rows = self._alive_rows
        if rows.size == 0:
            return []
        d2 = np.sum((self._a.pos[rows] - np.asarray(xy)) ** 2, axis=1)
        return [self._a.ids[r] for r in rows[d2 <= range_m**2].tolist()]

    def held_colour(self, agent_id: str) -> str | None:
        """Colour of the brick the robot holds (ground truth, for drawing and statistics)."""
        brick = self._held[self._row(agent_id)]
        return None if brick < 0 else BRICK_COLORS[self.brick_colour[brick]]

    def set_pose(self, agent_id: str, x: float, y: float, heading: float | None = None) -> None:
        """Put a robot at (x, y) [m] facing heading [rad] (None: unchanged); for scripted set-ups.

        Raises:
            WorldError: unknown robot, or the spot overlaps another robot.
        """
        row = self._row(agent_id)
        others = self._alive_rows[self._alive_rows != row]
        d2 = np.sum((self._a.pos[others] - (x, y)) ** 2, axis=1)
        if np.any(d2 < (2 * self.config.radius) ** 2):
            raise WorldError(f"robot '{agent_id}' at {(x, y)} would overlap another robot")
        self._a.pos[row] = np.clip((x, y), self._lo, self._hi)
        if heading is not None:
            self._a.heading[row] = heading
        self._reindex()

    def set_brick(self, handle: int, x: float, y: float) -> None:
        """Put a brick on the floor at (x, y) [m] (out of any slot or gripper); for set-ups."""
        if self.brick_state[handle] == _HELD:
            self._held[int(self.brick_holder[handle])] = -1
        if self.brick_state[handle] == _SLOT:
            area = self.layout.area_order[self.brick_area[handle]]
            self.slot_brick[area][self.brick_slot[handle]] = -1
        self.brick_state[handle] = _FLOOR
        self.brick_area[handle] = -1
        self.brick_slot[handle] = -1
        self.brick_holder[handle] = -1
        self.brick_xy[handle] = (x, y)
        self._bricks_moved()

    def pose_of(self, agent_id: str) -> tuple[float, float, float]:
        """Ground-truth pose (x [m], y [m], heading [rad]) of a robot (for drawing and tests)."""
        row = self._row(agent_id)
        return (*self._pos_list[row], self._heading_list[row])  # type: ignore[return-value]

    # ----------------------------------------------------------------- bricks

    def area_counts(self) -> dict[tuple[str, str], int]:
        """Ground truth: bricks of each colour in each area's slots, {(area, colour): n}."""
        out = {(a, c): 0 for a in self.layout.area_order for c in BRICK_COLORS}
        for name, slots in self.slot_brick.items():
            for b in slots[slots >= 0].tolist():
                out[(name, BRICK_COLORS[self.brick_colour[b]])] += 1
        return out

    def remove_from_areas(self, colour: str, areas: tuple[str, ...] | None = None) -> int:
        """Take every brick of a colour out of the areas' slots and scatter it in the field.

        Models the adaptability experiment's disturbance. Returns the number of bricks moved.
        """
        self._check_colour(colour)
        ci = BRICK_COLORS.index(colour)
        names = self.layout.area_order if areas is None else areas
        moved: list[int] = []
        for name in names:
            slots = self.slot_brick[self._check_area(name)]
            for s in range(len(slots)):
                b = int(slots[s])
                if b >= 0 and self.brick_colour[b] == ci:
                    slots[s] = -1
                    moved.append(b)
        if moved:
            idx = np.asarray(moved)
            self.brick_state[idx] = _FLOOR
            self.brick_area[idx] = -1
            self.brick_slot[idx] = -1
            self.brick_xy[idx] = self._field_points(len(moved))
            self._bricks_moved()
        return len(moved)

    def bricks(self) -> list[tuple[str, float, float, str]]:
        """Ground truth of every brick: (colour, x [m], y [m], where) with where one of
        'floor', 'held' or an area name (for drawing and tests)."""
        out = []
        for b in range(len(self.brick_colour)):
            state = int(self.brick_state[b])
            if state == _HELD:
                x, y = self._pos_list[int(self.brick_holder[b])]
                where = "held"
            else:
                x, y = self.brick_xy[b].tolist()
                where = "floor" if state == _FLOOR else self.layout.area_order[self.brick_area[b]]
            out.append((BRICK_COLORS[self.brick_colour[b]], x, y, where))
        return out

    # ------------------------------------------------------------------- step

    def step(self) -> None:
        """Advance one tick: apply every robot's intent at once, then cancel abandoned grasps."""
        cfg = self.config
        a = self._a
        rows = self._alive_rows
        n = rows.size
        self.tick += 1
        if self._acting:
            for r in list(self._acting):
                if not self._act_touched[r]:
                    self._cancel_action(r)
                self._act_touched[r] = False
        if n == 0:
            return
        # With every row alive (no robot removed yet) rows is 0..n-1: whole arrays (views)
        # instead of gathers and scatters, with the same values.
        sel: slice | np.ndarray = slice(None) if n == len(a.ids) else rows
        p = a.pos[sel]
        mode = a.mode[sel]
        # Wander waypoints: new ones where missing, reached, stale or in another region.
        wandering = mode == _WANDER
        if wandering.any():
            w = rows[wandering]
            age = a.wp_age[w] + 1
            a.wp_age[w] = age
            off = a.waypoint[w] - p[wandering]
            ox, oy = off[:, 0], off[:, 1]
            reached = ox * ox + oy * oy < self.config.waypoint_tolerance**2
            region = a.region[w]
            renew = (a.wp_region[w] != region) | reached | (age > _WANDER_PATIENCE)
            if renew.any():
                wr = w[renew]
                reg = region[renew]
                box = self._boxes[reg]
                u = self.rng.random((wr.size, 2))
                a.waypoint[wr] = box[:, :2] + u * (box[:, 2:] - box[:, :2])
                a.wp_region[wr] = reg
                a.wp_age[wr] = 0
            target = np.where(wandering[:, None], a.waypoint[sel], a.goal[sel])
        else:
            target = a.goal[sel]
        v = target - p
        vx, vy = v[:, 0], v[:, 1]
        dist = np.hypot(vx, vy)
        moving = mode != _HALT
        speed = np.minimum(cfg.max_speed, dist / cfg.dt)
        speed[~moving] = 0.0
        v *= (speed / np.maximum(dist, 1e-12))[:, None]
        # Neighbour pairs (i < j, row-major) within the avoidance range, and at least every
        # pair that could touch after this tick's moves (each robot moves at most max_speed *
        # dt).
        contact = 2 * cfg.radius
        if n > 1:
            iu, ju = self._pairs(n)
            px, py = p[:, 0], p[:, 1]
            dx = px[iu] - px[ju]
            dy = py[iu] - py[ju]
            cutoff = contact + max(cfg.avoid_range, 2 * cfg.max_speed * cfg.dt) + 1e-6
            near = dx * dx + dy * dy < cutoff * cutoff
            pi_, pj_ = iu[near], ju[near]
        else:
            pi_ = pj_ = np.zeros(0, np.int64)
        if pi_.size:
            # Local avoidance: push apart, plus a sideways share (rotate -90 deg) so that
            # head-on pairs pass right-to-right.
            ex = dx[near]
            ey = dy[near]
            d = np.maximum(np.hypot(ex, ey), 1e-9)
            wgt = np.clip((contact + cfg.avoid_range - d) / cfg.avoid_range, 0.0, 1.0) / d
            fx = wgt * (ex + 0.5 * ey)
            fy = wgt * (ey - 0.5 * ex)
            gain = cfg.max_speed * moving
            vx += gain * (np.bincount(pi_, fx, n) - np.bincount(pj_, fx, n))
            vy += gain * (np.bincount(pi_, fy, n) - np.bincount(pj_, fy, n))
        # A robot that has not made progress for a while detours sideways for a few ticks.
        detour = a.detour[sel]
        dsel = detour != 0
        if dsel.any():
            c, sn = _DETOUR_COS, _DETOUR_SIN * np.sign(detour[dsel])
            dvx, dvy = vx[dsel], vy[dsel]
            vx[dsel] = c * dvx - sn * dvy
            vy[dsel] = sn * dvx + c * dvy
            a.detour[sel] = detour - np.sign(detour)
        vs = np.hypot(vx, vy)
        v *= (np.minimum(vs, cfg.max_speed) / np.maximum(vs, 1e-12))[:, None]
        new = np.minimum(np.maximum(p + v * cfg.dt, self._lo), self._hi)
        if pi_.size:
            new = self._separate(p, new, pi_, pj_)
        mx = new[:, 0] - p[:, 0]
        my = new[:, 1] - p[:, 1]
        moved = np.hypot(mx, my)
        stuck = a.stuck[sel] + 1
        stuck[~(moving & (moved < cfg.stuck_fraction * speed * cfg.dt))] = 0
        start = stuck > _STUCK_TICKS
        if start.any():
            start &= a.detour[sel] == 0
            if start.any():
                sign = np.where(self.rng.random(int(start.sum())) < 0.5, -1, 1)
                a.detour[rows[start]] = sign * _DETOUR_TICKS
                stuck[start] = 0
        a.stuck[sel] = stuck
        # Heading follows the direction of travel, turning at most max_turn_rate.
        h = a.heading[sel]
        want = np.arctan2(my, mx)
        err = wrap(want - h)
        max_turn = cfg.max_turn_rate * cfg.dt
        turn = np.minimum(np.maximum(err, -max_turn), max_turn)
        turn[moved <= 1e-6] = 0.0
        a.pos[sel] = new
        a.heading[sel] = wrap(h + turn)
        a.mode[sel] = _HALT
        self._pos_list = a.pos.tolist()
        self._heading_list = a.heading.tolist()

    def _pairs(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """Every pair (i, j) of 0..n-1 with i < j, row-major: (k,), (k,) int64 (cached per n)."""
        got = self._pair_cache.get(n)
        if got is None:
            iu, ju = np.triu_indices(n, 1)
            got = self._pair_cache[n] = (iu.astype(np.int64), ju.astype(np.int64))
        return got

    def _separate(
        self, old: np.ndarray, new: np.ndarray, pi_: np.ndarray, pj_: np.ndarray
    ) -> np.ndarray:
        """Resolve overlaps after a move. old, new: (n, 2) [m]; pi_, pj_: (k,) candidate pairs (i < j).

        Overlapping pairs are pushed apart along their centre line (so a crowd can slide past
        itself), each robot's displacement is then limited to max_speed * dt, and any pair still
        overlapping has its moves halved, then undone. The old positions do not overlap, so
        undoing every offending move always terminates.
        """
        n = len(new)
        cfg = self.config
        contact = 2 * cfg.radius
        contact2 = contact * contact - 1e-12
        for _ in range(3):
            ex = new[pi_, 0] - new[pj_, 0]
            ey = new[pi_, 1] - new[pj_, 1]
            d2 = ex * ex + ey * ey
            over = d2 < contact2
            if not over.any():
                return new
            oi, oj = pi_[over], pj_[over]
            d = np.maximum(np.sqrt(d2[over]), 1e-9)
            push = (contact - d) / (2 * d) * 1.02
            px, py = push * ex[over], push * ey[over]
            new[:, 0] += np.bincount(oi, px, n) - np.bincount(oj, px, n)
            new[:, 1] += np.bincount(oi, py, n) - np.bincount(oj, py, n)
            new = np.clip(new, self._lo, self._hi)
        step = new - old
        length = np.hypot(step[:, 0], step[:, 1])
        limit = cfg.max_speed * cfg.dt
        too_far = length > limit
        if too_far.any():
            new[too_far] = old[too_far] + step[too_far] * (limit / length[too_far])[:, None]
        halved = np.zeros(n, bool)
        for _ in range(2 * n + 2):
            ex = new[pi_, 0] - new[pj_, 0]
            ey = new[pi_, 1] - new[pj_, 1]
            over = ex * ex + ey * ey < contact2
            if not over.any():
                return new
            bad = np.zeros(n, bool)
            bad[pi_[over]] = True
            bad[pj_[over]] = True
            first = bad & ~halved
            again = bad & halved
            new[first] = 0.5 * (old[first] + new[first])
            new[again] = old[again]
            halved |= first
        return old

    # --------------------------------------------------------- robot requests

    def _row(self, agent_id: str) -> int:
        if agent_id not in self._rows:
            raise WorldError(f"no robot '{agent_id}'; robots: {self.robot_ids}")
        return self._rows[agent_id]

    def _reindex(self) -> None:
        self._alive_rows = np.asarray(sorted(self._rows.values()), np.int64)
        self._pos_list = self._a.pos.tolist()
        self._heading_list = self._a.heading.tolist()

    def _overlaps(self, xy: np.ndarray) -> bool:
        rows = self._alive_rows
        if rows.size == 0:
            return False
        d2 = np.sum((self._a.pos[rows] - xy) ** 2, axis=1)
        return bool(np.any(d2 < (2 * self.config.radius) ** 2))

    def _free_spot(self) -> tuple[float, float]:
        lo = np.maximum(self.layout.field.low, self._lo)
        hi = np.minimum(self.layout.field.high, self._hi)
        for _ in range(1000):
            xy = lo + self.rng.random(2) * (hi - lo)
            if not self._overlaps(xy):
                return (float(xy[0]), float(xy[1]))
        raise WorldError("no free spot for a new robot in the field after 1000 tries")

    def _field_points(self, m: int) -> np.ndarray:
        """m uniform random points in the field [m], (m, 2)."""
        f = self.layout.field
        return f.low + self.rng.random((m, 2)) * (f.high - f.low)

    def _check_colour(self, colour: str) -> None:
        if colour not in BRICK_COLORS:
            raise WorldError(f"unknown colour '{colour}'; colours: {choices(BRICK_COLORS)}")

    def _check_area(self, name: str) -> str:
        if name not in self.slot_brick:
            raise ConfigError(
                f"unknown area '{name}'; areas: {choices(self.layout.area_order)}",
                key="area",
            )
        return name

    def _region_index(self, name: str) -> int:
        if name not in self._regions:
            raise ConfigError(
                f"unknown region '{name}'; regions: {choices(self.region_names)}", key="region"
            )
        return self.region_names.index(name)

    def _cancel_action(self, row: int) -> None:
        kind = self._act_kind[row]
        if kind == _PICK:
            brick = self._act_target[row][0]
            if brick >= 0 and self.brick_holder[brick] == row and self.brick_state[brick] != _HELD:
                self.brick_holder[brick] = -1
        self._act_kind[row] = _NO_ACT
        self._act_target[row] = (-1, -1)
        self._act_timer[row] = 0
        self._acting.pop(row, None)

    def _bricks_moved(self) -> None:
        """Forget what was derived from brick positions and states."""
        self._visible_cache.clear()
        self._vis_columns.clear()

    def _candidates(
        self, colour: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[int], list[str], list[str | None]]:
        """Bricks not held, of a colour (-1: all): indices (k,), x (k,), y (k,) [m], and as
        Python lists their indices, colour names and areas (None: on the floor)."""
        cached = self._visible_cache.get(colour)
        if cached is None:
            mask = self.brick_state != _HELD
            if colour >= 0:
                mask &= self.brick_colour == colour
            idx = np.flatnonzero(mask)
            areas = self.layout.area_order
            in_slot = (self.brick_state[idx] == _SLOT).tolist()
            cached = (
                idx,
                self.brick_xy[idx, 0].copy(),
                self.brick_xy[idx, 1].copy(),
                idx.tolist(),
                [BRICK_COLORS[c] for c in self.brick_colour[idx].tolist()],
                [
                    areas[a] if slot else None
                    for a, slot in zip(self.brick_area[idx].tolist(), in_slot, strict=True)
                ],
            )
            self._visible_cache[colour] = cached
        return cached

    def _visible(self, row: int, colour: str | None) -> list[Sighting]:
        """Bricks of ``colour`` (None: all) in robot ``row``'s view, nearest first (ties: lower
        brick index): within ``sense_range`` of its centre and ``fov`` of its heading.

        Scans only the bricks inside the box around the camera's view (:func:`_view_box`):
        the columns of :meth:`_columns` it overlaps, in each the bricks within its y-extent
        (two bisections). The tests per brick (offset, squared distance, field of view) are
        the same arithmetic as a check of every brick, so the result is the same."""
        ci = -1 if colour is None else BRICK_COLORS.index(colour)
        cols = self._vis_columns.get(ci)
        if cols is None:
            cols = self._vis_columns[ci] = self._columns(ci)
        x, y = self._pos_list[row]
        cfg = self.config
        r2 = cfg.sense_range**2
        h = self._heading_list[row]
        ch, sh = math.cos(h), math.sin(h)
        cos_half = math.cos(cfg.fov / 2)
        x0, y0, x1, y1 = _view_box(x, y, ch, sh, cfg.sense_range, cfg.fov)
        col_ys, col_xs, col_ks = cols
        c0 = max(math.floor(x0 / _COLUMN_WIDTH) - self._col_base, 0)
        c1 = min(math.floor(x1 / _COLUMN_WIDTH) - self._col_base, len(col_ys) - 1)
        found = []
        for c in range(c0, c1 + 1):
            ys = col_ys[c]
            if not ys:
                continue
            lo, hi = bisect_left(ys, y0), bisect_right(ys, y1)
            if lo == hi:
                continue
            for bx, by, k in zip(col_xs[c][lo:hi], ys[lo:hi], col_ks[c][lo:hi], strict=True):
                dxk = bx - x
                dyk = by - y
                d2 = dxk * dxk + dyk * dyk
                if d2 <= r2:
                    dist = math.sqrt(d2)
                    if dxk * ch + dyk * sh >= cos_half * dist:
                        found.append((dist, k, x + dxk, y + dyk))
        if not found:
            return []
        found.sort()  # (distance, candidate): candidates are in brick order, each once
        _, _, _, handles, names, where = self._candidates(ci)
        new = tuple.__new__  # Sighting(...) without its Python-level __new__: same tuples
        return [
            new(Sighting, (handles[k], names[k], sx, sy, d, where[k], True))
            for d, k, sx, sy in found
        ]

    def _columns(self, ci: int) -> tuple[list[list[float]], list[list[float]], list[list[int]]]:
        """The candidate bricks of colour ``ci`` (-1: all) in columns ``_COLUMN_WIDTH`` [m]
        wide (column c spans x in [(c + _col_base) w, (c + _col_base + 1) w); a brick outside
        the columns goes to the nearest), each sorted by y: per column the y [m], the x [m]
        and the index into :meth:`_candidates` of its bricks. Rebuilt when bricks move."""
        _, bx, by, *_ = self._candidates(ci)
        n_cols = self._n_cols
        col = np.clip(np.floor(bx / _COLUMN_WIDTH).astype(np.int64) - self._col_base, 0, n_cols - 1)
        order = np.lexsort((np.arange(len(bx)), by, col))  # by column, then y, then index
        ends = np.searchsorted(col[order], np.arange(1, n_cols + 1)).tolist()
        ys, xs, ks = by[order].tolist(), bx[order].tolist(), order.tolist()
        starts = [0, *ends[:-1]]
        return (
            [ys[i:j] for i, j in zip(starts, ends, strict=True)],
            [xs[i:j] for i, j in zip(starts, ends, strict=True)],
            [ks[i:j] for i, j in zip(starts, ends, strict=True)],
        )

    def _in_reach(self, row: int, x: float, y: float) -> bool:
        px, py = self._pos_list[row]
        return (x - px) ** 2 + (y - py) ** 2 <= self.config.reach**2

    def _pick(self, row: int, brick: int) -> Status:
        self._act_touched[row] = True
        self._a.mode[row] = _HALT
        if not (self._act_kind[row] == _PICK and self._act_target[row][0] == brick):
            self._cancel_action(row)
            m = len(self.brick_colour)
            if (
                self._held[row] >= 0
                or not 0 <= brick < m
                or self.brick_state[brick] == _HELD
                or self.brick_holder[brick] >= 0
                or not self._in_reach(row, *self.brick_xy[brick].tolist())
            ):
                return Status.FAILURE
            self.brick_holder[brick] = row
            self._act_kind[row] = _PICK
            self._acting[row] = None
            self._act_target[row] = (brick, -1)
            self._act_timer[row] = self.config.pick_ticks
        self._act_timer[row] -= 1
        if self._act_timer[row] > 0:
            return Status.RUNNING
        self._act_kind[row] = _NO_ACT
        self._acting.pop(row, None)
        if self.rng.random() < self.config.p_pick_fail:
            self.brick_holder[brick] = -1
            self._note(row, "pick_failed", brick, None, None)
            return Status.FAILURE
        source: str | None = None
        source_slot: int | None = None
        if self.brick_state[brick] == _SLOT:
            source = self.layout.area_order[self.brick_area[brick]]
            source_slot = int(self.brick_slot[brick])
            self.slot_brick[source][source_slot] = -1
        self.brick_state[brick] = _HELD
        self.brick_area[brick] = -1
        self.brick_slot[brick] = -1
        self._held[row] = brick
        self._bricks_moved()
        self._note(row, "picked", brick, source, source_slot)
        return Status.SUCCESS

    def _place(self, row: int, area: str, slot: int) -> Status:
        self._act_touched[row] = True
        self._a.mode[row] = _HALT
        ai = self.layout.area_order.index(self._check_area(area))
        key = (ai, slot)
        if not (self._act_kind[row] == _PLACE and self._act_target[row] == key):
            self._cancel_action(row)
            slots = self.slot_brick[area]
            if (
                self._held[row] < 0
                or not 0 <= slot < len(slots)
                or slots[slot] >= 0
                or not self._in_reach(row, *self._slot_lists[area][slot])
            ):
                return Status.FAILURE
            self._act_kind[row] = _PLACE
            self._acting[row] = None
            self._act_target[row] = key
            self._act_timer[row] = self.config.place_ticks
        self._act_timer[row] -= 1
        if self._act_timer[row] > 0:
            return Status.RUNNING
        self._act_kind[row] = _NO_ACT
        self._acting.pop(row, None)
        slots = self.slot_brick[area]
        brick = self._held[row]
        if slots[slot] >= 0 or brick < 0:
            return Status.FAILURE
        slots[slot] = brick
        self._held[row] = -1
        self.brick_holder[brick] = -1
        self.brick_state[brick] = _SLOT
        self.brick_area[brick] = ai
        self.brick_slot[brick] = slot
        self.brick_xy[brick] = self._slots[area][slot]
        self._bricks_moved()
        self._note(row, "placed", brick, area, slot)
        return Status.SUCCESS

    def _put_down(self, row: int) -> Status:
        self._act_touched[row] = True
        self._a.mode[row] = _HALT
        if self._act_kind[row] != _PUT:
            self._cancel_action(row)
            if self._held[row] < 0:
                return Status.FAILURE
            self._act_kind[row] = _PUT
            self._acting[row] = None
            self._act_timer[row] = self.config.place_ticks
        self._act_timer[row] -= 1
        if self._act_timer[row] > 0:
            return Status.RUNNING
        self._act_kind[row] = _NO_ACT
        self._acting.pop(row, None)
        brick = self._held[row]
        if brick < 0:
            return Status.FAILURE
        x, y = self._pos_list[row]
        h = self._heading_list[row]
        ahead = self.config.radius + self.config.put_gap
        xy = np.clip(
            [x + ahead * math.cos(h), y + ahead * math.sin(h)],
            -np.asarray(self.layout.arena) / 2,
            np.asarray(self.layout.arena) / 2,
        )
        self._held[row] = -1
        self.brick_holder[brick] = -1
        self.brick_state[brick] = _FLOOR
        self.brick_xy[brick] = xy
        self._bricks_moved()
        self._note(row, "put_down", brick, FIELD, None)
        return Status.SUCCESS

    def _note(
        self, row: int, kind: SkillEventKind, brick: int, area: str | None, slot: int | None
    ) -> None:
        """Append robot ``row``'s skill event; count the delivery it ends (if any)."""
        colour = BRICK_COLORS[self.brick_colour[brick]]
        event = SkillEvent(self.tick * self.config.dt, kind, colour, area, slot, brick)
        self._events[row].append(event)
        delivery = delivery_of(event, self._a.ids[row], self.tick)
        if delivery is not None:
            self.deliveries.append(delivery)

    def _slot_states(self, row: int, area: str, colour: str | None = None) -> np.ndarray:
        slots = self._slots[self._check_area(area)]
        x, y = self._pos_list[row]
        seen = np.sum((slots - (x, y)) ** 2, axis=1) <= self.config.sense_range**2
        bricks = self.slot_brick[area]
        occ = bricks >= 0
        if colour is not None:
            occ &= self.brick_colour[bricks] == BRICK_COLORS.index(colour)
        out = np.full(len(slots), SLOT_UNSEEN, np.int8)
        out[seen & occ] = SLOT_OCCUPIED
        out[seen & ~occ] = SLOT_FREE
        return out


class FlatRobot:
    """One robot's skills in a :class:`FlatWorld` (implements pgswarm.core.skills.Skills).

    Motion calls set the robot's intent for the world's next step; a robot whose behaviour
    issues no motion call in a tick stands still.
    """

    __slots__ = ("_row", "_world", "agent_id")

    def __init__(self, world: FlatWorld, row: int):
        self._world = world
        self._row = row
        self.agent_id = world._a.ids[row]

    @property
    def reach(self) -> float:
        """Arm reach from the robot's centre [m]."""
        return self._world.config.reach

    @property
    def events(self) -> list[SkillEvent]:
        """The robot's skill events, oldest first (append-only)."""
        return self._world._events[self._row]

    @property
    def dt(self) -> float:
        """Control period [s]: one world tick."""
        return self._world.config.dt

    @property
    def sighting_lifetime(self) -> float | None:
        """None: in the flat world a row's bricks move only by counted actions."""
        return None

    def pose(self) -> tuple[float, float, float]:
        """Pose (x [m], y [m], heading [rad]); exact in the flat world."""
        x, y = self._world._pos_list[self._row]
        return (x, y, self._world._heading_list[self._row])

    def drive_to(self, x: float, y: float, tolerance: float) -> Status:
        """One tick toward (x, y) [m]; SUCCESS (halted) once within tolerance [m]."""
        w = self._world
        px, py = w._pos_list[self._row]
        if (x - px) ** 2 + (y - py) ** 2 <= tolerance * tolerance:
            w._a.mode[self._row] = _HALT
            return Status.SUCCESS
        w._a.mode[self._row] = _DRIVE
        g = w._a.goal[self._row]
        g[0] = x
        g[1] = y
        return Status.RUNNING

    def wander(self, region: str) -> None:
        """One tick of wandering inside the named region."""
        w = self._world
        w._a.region[self._row] = w._region_index(region)
        w._a.mode[self._row] = _WANDER

    def halt(self) -> None:
        """Stand still this tick."""
        self._world._a.mode[self._row] = _HALT

    def visible_bricks(self, colour: str | None = None) -> list[Sighting]:
        """Bricks in view now (range and field of view), nearest first."""
        if colour is not None:
            self._world._check_colour(colour)
        return self._world._visible(self._row, colour)

    def pick(self, handle: int) -> Status:
        """Grasp a seen brick (multi-tick)."""
        return self._world._pick(self._row, handle)

    def holding(self) -> str | None:
        """Colour of the held brick, or None."""
        b = self._world._held[self._row]
        return None if b < 0 else BRICK_COLORS[self._world.brick_colour[b]]

    def place(self, area: str, slot: int) -> Status:
        """Place the held brick into a slot (multi-tick)."""
        return self._world._place(self._row, area, slot)

    def put_down(self) -> Status:
        """Put the held brick on the floor in front (multi-tick)."""
        return self._world._put_down(self._row)

    def region(self, name: str) -> Region:
        """A region of the map by name ('field' or an area)."""
        w = self._world
        return w._regions[w.region_names[w._region_index(name)]]

    def areas(self) -> tuple[str, ...]:
        """Names of the layout's areas, in its order."""
        return self._world.layout.area_order

    def slots(self, area: str) -> np.ndarray:
        """(capacity, 2) slot centres of an area [m]."""
        return self._world._slots[self._world._check_area(area)]

    def slot_states(self, area: str, colour: str | None = None) -> np.ndarray:
        """(capacity,) int8 slot states as seen now (SLOT_FREE / SLOT_OCCUPIED / SLOT_UNSEEN);
        with ``colour``, only a brick of that colour occupies a slot."""
        return self._world._slot_states(self._row, area, colour)

    @property
    def counts_rows(self) -> bool:
        """False: the flat world's rows change only by counted actions."""
        return False

    def row_view(self, area: str) -> dict[str, int] | None:
        """None: the flat world's rows change only by counted actions (Skills.row_view)."""
        self._world._check_area(area)
        return None
