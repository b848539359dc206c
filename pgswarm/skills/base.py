"""Base skills of a differential-drive robot: go-to-pose, drive with local avoidance, wander.

Pure geometry over a pose *estimate*, a neighbour table and a static map; the output is a base
twist (v [m/s], w [rad/s]) that a caller sends through :meth:`pgswarm.robot.Robot.set_base_twist`
(whose backend ramps it within the acceleration limits: the twin's TwinRobot ramps the wheels;
the Kobuki's controller does on hardware). Nothing here knows a world or a backend.

Local avoidance (:class:`LocalPlanner`), one control period at a time:

- the goal direction is bent by repulsion from neighbours (discs of the robot's radius at their
  broadcast positions), arena walls and forbidden boxes (filled target rows: a robot must not
  drive over bricks it placed), each acting within a range of the gap between footprints;
- right-hand rule: a neighbour ahead adds a push to the robot's right, so two robots that meet
  head-on both veer right and pass each other;
- speed is capped by the free gap ahead (the robot stops ``safety`` [m] short of a footprint),
  so that in the worst case it waits rather than touches;
- deadlock breaking: a robot that made no progress toward its goal for ``stuck_time`` [s] backs
  off for a random time (randomised by its own seeded Generator, so neighbours desynchronise),
  then detours to its right for ``detour_time`` [s] before heading for the goal again.

:func:`go_to_pose` is the unicycle controller used for docking (precise final pose, no
avoidance): turn to the goal point, drive, turn to the goal heading.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pgswarm.core.geometry import wrap  # re-exported
from pgswarm.errors import ConfigError
from pgswarm.facts import BASE_RADIUS
from pgswarm.scenario import Region

__all__ = [
    "Box",
    "DriveConfig",
    "LocalPlanner",
    "Wanderer",
    "go_to_pose",
    "wrap",
]

Box = tuple[float, float, float, float]
"""An axis-aligned rectangle the robot's footprint must stay out of: (x_lo, y_lo, x_hi, y_hi) [m]."""


@dataclass(frozen=True)
class DriveConfig:
    """Numbers of the base skills.

    radius: footprint radius [m] (:data:`pgswarm.facts.BASE_RADIUS`, the Kobuki bumper); max_linear [m/s], max_angular [rad/s]:
    cruise limits (within pgswarm.robot.BASE_LIMITS); k_heading: heading gain [1/s];
    safety: least gap kept to another footprint or a wall [m]; neighbour_range: gap below which a
    neighbour repels [m]; wall_range: gap below which a wall or box repels [m]; k_repel,
    k_right: weights of repulsion and of the right-hand push; brake: speed per metre of free gap
    ahead [1/s]; stuck_time: time without ``progress`` [m] toward the goal before backing off
    [s]; backoff_time: (min, max) random back-off duration [s]; backoff_speed: [m/s];
    detour_time: duration of the right-hand detour after a back-off [s]; detour_angle: (min,
    max) detour angle off the goal direction [rad].
    """

    radius: float = BASE_RADIUS
    max_linear: float = 0.3
    max_angular: float = 1.5
    k_heading: float = 2.5
    safety: float = 0.06
    neighbour_range: float = 0.5
    wall_range: float = 0.15
    k_repel: float = 1.5
    k_right: float = 1.2
    brake: float = 1.5
    stuck_time: float = 3.0
    progress: float = 0.05
    backoff_time: tuple[float, float] = (0.6, 1.8)
    backoff_speed: float = 0.12
    detour_time: float = 2.5
    detour_angle: tuple[float, float] = (math.radians(50), math.radians(100))


def _box_vector(p: np.ndarray, box: Box) -> tuple[np.ndarray, float]:
    """Vector from the nearest point of ``box`` to p (2,) and its length [m] (0 inside)."""
    nearest = np.array([min(max(p[0], box[0]), box[2]), min(max(p[1], box[1]), box[3])])
    d = p - nearest
    return d, float(math.hypot(d[0], d[1]))


def _outside(
    goal: np.ndarray, boxes: Sequence[Box], clearance: float, inner: np.ndarray
) -> np.ndarray:
    """``goal`` (2,) [m] moved out of every box grown by ``clearance`` [m], to the nearest edge
    of the grown box that lies within ``inner`` (2,) [m] (the half extents the footprint's
    centre can reach): a goal on a filled row becomes the point in front of it, never one
    beside it out of reach or behind it against the wall."""
    g = goal.copy()
    for box in boxes:
        lo = np.array([box[0], box[1]]) - clearance
        hi = np.array([box[2], box[3]]) + clearance
        if not (lo[0] < g[0] < hi[0] and lo[1] < g[1] < hi[1]):
            continue
        best: tuple[float, int, float] | None = None
        for k in range(2):
            for edge in (lo[k], hi[k]):
                if abs(edge) > inner[k]:
                    continue  # that side of the box is against a wall
                d = abs(edge - g[k])
                if best is None or d < best[0]:
                    best = (d, k, float(edge))
        if best is not None:
            g[best[1]] = best[2]
    return g


class LocalPlanner:
    """Drive toward a point with local avoidance; one call per control period.

    Args:
        arena: (width, height) of the walled arena centred on the origin [m].
        rng: this robot's own Generator (back-off durations, detour angles).
        config: the skill numbers.
    """

    def __init__(
        self,
        arena: tuple[float, float],
        rng: np.random.Generator,
        config: DriveConfig | None = None,
    ):
        self.config = config or DriveConfig()
        self.half = (float(arena[0]) / 2, float(arena[1]) / 2)
        self.rng = rng
        self.backoffs = 0
        self.wall_margin = 0.0
        """Extra clearance kept from the walls only [m]: something the robot carries sticks out
        of its footprint above the floor (rows and bricks lie below it; walls do not)."""
        self.neighbour_margin = 0.0
        """Extra gap kept from other robots [m] (what this robot carries sticks out)."""
        self._goal: tuple[float, float] | None = None
        self._best = math.inf
        self._since_progress = 0.0
        self._backoff = 0.0
        self._backoff_turn = 0.0
        self._detour = 0.0
        self._detour_angle = 0.0

    def reset(self) -> None:
        """Forget the progress bookkeeping (a new goal, or after docking)."""
        self._goal = None
        self._best = math.inf
        self._since_progress = 0.0
        self._backoff = 0.0
        self._detour = 0.0

    def _walls(self, p: np.ndarray) -> list[tuple[np.ndarray, float]]:
        """(unit normal into the arena, gap [m]) of each wall, for the footprint grown by
        ``wall_margin``."""
        r = self.config.radius + self.wall_margin
        hx, hy = self.half
        return [
            (np.array([1.0, 0.0]), p[0] + hx - r),
            (np.array([-1.0, 0.0]), hx - p[0] - r),
            (np.array([0.0, 1.0]), p[1] + hy - r),
            (np.array([0.0, -1.0]), hy - p[1] - r),
        ]

    def command(
        self,
        pose: tuple[float, float, float],
        goal: tuple[float, float],
        neighbours: Sequence[tuple[float, float]],
        boxes: Sequence[Box],
        dt: float,
    ) -> tuple[float, float]:
        """The twist for this control period.

        pose: own estimate (x [m], y [m], heading [rad]); goal: (x, y) [m]; neighbours: (x, y)
        [m] of other robots; boxes: forbidden rectangles; dt: control period [s].
        Returns (v [m/s], w [rad/s]).
        """
        cfg = self.config
        p = np.array(pose[:2], float)
        heading = float(pose[2])
        inner = (
            np.array(self.half) - cfg.radius - self.wall_margin - 0.03
        )  # beyond a wall: its foot
        g = np.clip(np.asarray(goal, float), -inner, inner)
        g = _outside(g, boxes, cfg.radius + 0.03, inner)
        if self._goal is None or math.hypot(g[0] - self._goal[0], g[1] - self._goal[1]) > 0.05:
            self._goal = (float(g[0]), float(g[1]))
            self._best = math.inf
            self._since_progress = 0.0
        to_goal = g - p
        dist = float(math.hypot(*to_goal))
        if dist < self._best - cfg.progress:
            self._best = dist
            self._since_progress = 0.0
        else:
            self._since_progress += dt
        fwd = np.array([math.cos(heading), math.sin(heading)])
        near = [np.asarray(q, float) - p for q in neighbours]
        reach = 2 * cfg.radius + self.neighbour_margin
        near = [r for r in near if math.hypot(*r) - reach < cfg.neighbour_range + 0.3]

        # Back-off: reverse (if clear behind) while turning, for a random time.
        if self._backoff > 0:
            self._backoff -= dt
            clear_back = self._gap_toward(p, -fwd, near, boxes) > cfg.safety + 0.02
            v = -cfg.backoff_speed if clear_back else 0.0
            if self._backoff <= 0:
                self._detour = cfg.detour_time
                self._best = math.inf
                self._since_progress = 0.0
            return v, self._backoff_turn
        if self._since_progress > cfg.stuck_time and dist > 0.05:
            self.backoffs += 1
            self._backoff = float(self.rng.uniform(*cfg.backoff_time))
            self._backoff_turn = float(self.rng.uniform(-0.8, 0.8))
            self._detour_angle = float(self.rng.uniform(*cfg.detour_angle))
            self._since_progress = 0.0
            return 0.0, 0.0

        u = to_goal / max(dist, 1e-9)
        if self._detour > 0:
            self._detour -= dt
            a = -self._detour_angle  # to the right of the goal direction
            c, s = math.cos(a), math.sin(a)
            u = np.array([c * u[0] - s * u[1], s * u[0] + c * u[1]])
        push = np.zeros(2)
        for r in near:
            d = float(math.hypot(*r))
            gap = d - reach
            if gap >= cfg.neighbour_range:
                continue
            rhat = r / max(d, 1e-9)
            weight = ((cfg.neighbour_range - gap) / cfg.neighbour_range) ** 2
            ahead = float(rhat @ u)
            push -= cfg.k_repel * weight * rhat * max(ahead, 0.2)
            if ahead > -0.2:
                push += cfg.k_right * weight * np.array([rhat[1], -rhat[0]])
        # Static obstacles repel within wall_range, but never beyond the goal's own gap to them
        # (a goal in front of a wall or a filled row must stay reachable).
        obstacles = [
            (n, gap, goal_gap)
            for (n, gap), (_, goal_gap) in zip(self._walls(p), self._walls(g), strict=True)
        ]
        for box in boxes:
            vec, d = _box_vector(p, box)
            if d > 1e-9:
                obstacles.append((vec / d, d - cfg.radius, _box_vector(g, box)[1] - cfg.radius))
        for normal, gap, goal_gap in obstacles:
            reach = min(cfg.wall_range, max(goal_gap, 0.0))
            if gap >= reach:
                continue
            into = float(u @ normal)
            weight = (reach - max(gap, 0.0)) / cfg.wall_range
            if into < 0:  # heading into the obstacle: slide along it
                push -= into * normal * (0.5 + weight)
            push += 0.5 * cfg.k_repel * weight * weight * normal
        want = u + push
        target = math.atan2(want[1], want[0])
        err = wrap(target - heading)
        w = max(-cfg.max_angular, min(cfg.max_angular, cfg.k_heading * err))
        v = cfg.max_linear * max(0.0, math.cos(err)) ** 2
        v = min(v, 0.8 * dist + 0.03)
        free = self._gap_toward(p, fwd, near, [], walls=False)
        v = min(v, max(0.0, cfg.brake * (free - cfg.safety)))
        static = self._gap_toward(p, fwd, [], boxes)  # walls and boxes do not move: less margin
        v = min(v, max(0.0, cfg.brake * (static - 0.02)))
        return v, w

    def _gap_toward(
        self,
        p: np.ndarray,
        direction: np.ndarray,
        near: Sequence[np.ndarray],
        boxes: Sequence[Box],
        walls: bool = True,
    ) -> float:
        """Free gap [m] between the footprint and the nearest thing within +-70 deg of
        ``direction`` (unit (2,)): neighbours' footprints (``near``, offsets [m]), boxes and,
        if ``walls``, the arena walls."""
        cfg = self.config
        cos_cone = math.cos(math.radians(70))
        best = math.inf
        for r in near:
            d = float(math.hypot(*r))
            if d > 1e-9 and float(r @ direction) >= cos_cone * d:
                best = min(best, d - 2 * cfg.radius - self.neighbour_margin)
        for normal, gap in self._walls(p) if walls else []:
            if float(-normal @ direction) >= cos_cone:
                best = min(best, gap)
        for box in boxes:
            vec, d = _box_vector(p, box)
            if d > 1e-9 and float(-vec @ direction) >= cos_cone * d:
                best = min(best, d - cfg.radius)
        return best


def go_to_pose(
    pose: tuple[float, float, float],
    goal: tuple[float, float, float],
    position_tolerance: float = 0.01,
    heading_tolerance: float = math.radians(2.0),
    linear: float = 0.15,
    angular: float = 1.0,
) -> tuple[float, float, bool]:
    """Unicycle go-to-pose, one control period: returns (v [m/s], w [rad/s], arrived).

    pose, goal: (x [m], y [m], heading [rad]). Far from the goal point the robot turns toward it
    (reversing if it lies behind and near) and drives; within ``position_tolerance`` it turns to
    the goal heading; ``arrived`` once both tolerances hold.
    """
    x, y, h = pose
    dx, dy = goal[0] - x, goal[1] - y
    dist = math.hypot(dx, dy)
    if dist <= position_tolerance:
        err = wrap(goal[2] - h)
        if abs(err) <= heading_tolerance:
            return 0.0, 0.0, True
        return 0.0, max(-angular, min(angular, 2.5 * err)), False
    forward = dx * math.cos(h) + dy * math.sin(h)
    sign = -1.0 if (forward < 0 and dist < 0.25) else 1.0
    bearing = math.atan2(sign * dy, sign * dx)
    err = wrap(bearing - h)
    w = max(-angular, min(angular, 3.0 * err))
    if abs(err) > math.radians(25):
        return 0.0, w, False
    v = sign * min(linear, 1.2 * dist + 0.01) * math.cos(err)
    return v, w, False


class Wanderer:
    """Random waypoints inside a region, driven to with a :class:`LocalPlanner`.

    A waypoint is replaced when reached (within ``tolerance`` [m]) or after ``patience`` [s].

    Args:
        arena: (width, height) [m]; radius: footprint radius [m]; rng: the robot's Generator.
    """

    def __init__(
        self,
        arena: tuple[float, float],
        radius: float,
        rng: np.random.Generator,
        tolerance: float = 0.15,
        patience: float = 20.0,
    ):
        self.half = np.array(arena, float) / 2
        self.radius = radius
        self.rng = rng
        self.tolerance = tolerance
        self.patience = patience
        self.waypoint: tuple[float, float] | None = None
        self._box: tuple[float, float, float, float] | None = None
        self._age = 0.0

    def bounds(self, region: Region, grow: float) -> tuple[float, float, float, float]:
        """Where a robot centre may wander for ``region`` grown by ``grow`` [m], clipped to
        ``radius + 0.05`` [m] inside the walls: (x_lo, y_lo, x_hi, y_hi)."""
        inner = self.half - self.radius - 0.05
        lo = np.maximum(region.low - grow, -inner)
        hi = np.minimum(region.high + grow, inner)
        if np.any(hi < lo):
            raise ConfigError(f"region at {region.center} lies outside the arena's free space")
        return (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))

    def waypoint_for(
        self,
        pose: tuple[float, float, float],
        box: tuple[float, float, float, float],
        forbidden: Sequence[Box],
        dt: float,
    ) -> tuple[float, float]:
        """The current waypoint in ``box`` (a new one if reached, stale or the box changed),
        avoiding points within a footprint of a forbidden box."""
        self._age += dt
        wp = self.waypoint
        if (
            wp is None
            or box != self._box
            or self._age > self.patience
            or math.hypot(wp[0] - pose[0], wp[1] - pose[1]) < self.tolerance
        ):
            self._box = box
            self._age = 0.0
            for _ in range(20):
                u = self.rng.random(2)
                cand = (
                    box[0] + float(u[0]) * (box[2] - box[0]),
                    box[1] + float(u[1]) * (box[3] - box[1]),
                )
                p = np.array(cand)
                if all(_box_vector(p, b)[1] > self.radius + 0.05 for b in forbidden):
                    break
            self.waypoint = cand
        assert self.waypoint is not None
        return self.waypoint
