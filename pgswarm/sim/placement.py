"""Seeded, non-overlapping initial placement of robots and bricks in a layout's field.

Each object is a disc in the floor plane (its footprint's bounding circle); a placement keeps
every pair of discs ``clearance`` apart and every disc inside the field. Robots are placed first
(largest first makes the rejection sampling converge), then bricks, colour by colour in the
order given, each with a uniformly random yaw. An attempt that gets stuck starts over (up to 50
times) with the generator's next draws. Only ``numpy.random.Generator(PCG64(seed))`` draws
are used, in a fixed order, so a seed gives the same placement on every machine.

Spare robots (robots that may join a running twin) are not placed in the field: they stand in
the garage (:class:`Garage`, :func:`garage`), a row of slots outside the arena east of its
east wall, with a lane between the row and the wall that leads to the entry gate; no random
draws (a placement with spares draws exactly what the same placement without them draws).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from pgswarm.errors import ConfigError
from pgswarm.scenario import Region

__all__ = ["Garage", "Placement", "garage", "place"]

_TRIES_PER_OBJECT = 500
_RESTARTS = 50
GARAGE_LANE_GAP = 0.07
"""Gap [m] between a robot driving along the garage lane and the east wall's outer face."""
GARAGE_ROW_GAP = 0.1
"""Gap [m] between a robot in the lane and the robots standing in the garage row."""
GARAGE_SLOT_GAP = 0.12
"""Gap [m] between neighbouring garage slots' footprints."""
GATE_PLAY = 0.08
"""Play [m] on each side of a robot's footprint in the entry gate's gap."""
THRESHOLD_GAP = 0.1
"""A robot that entered stops this far [m] inside the east wall (footprint edge to wall)."""


@dataclass(frozen=True)
class Garage:
    """Where spare robots wait outside the arena, and the way in (world frame, metres).

    slots: (S, 3) x, y [m], yaw [rad] (facing west, toward the arena) of the garage slots, one
    row east of the east wall, nearest the gate first; lane_x: x of the lane between the row
    and the wall; gate: (centre y, width) of the gap in the east wall; mouth: (x, y) in the lane
    in front of the gap; threshold: (x, y) just inside the gap, where a robot that entered
    stops; wall_x: the east wall's inner face; outer_x: its outer face; radius: the robot
    footprint radius the garage is laid out for.
    """

    slots: np.ndarray
    lane_x: float
    gate: tuple[float, float]
    mouth: tuple[float, float]
    threshold: tuple[float, float]
    wall_x: float
    outer_x: float
    radius: float


def garage(
    arena: tuple[float, float],
    wall_thickness: float,
    slots: int,
    radius: float,
    gate_y: float = 0.0,
) -> Garage:
    """The garage of an arena ``arena`` (width, depth) [m] centred on the origin, for robots
    of footprint radius ``radius`` [m]: the gate's gap (2 radius + 2 :data:`GATE_PLAY` wide)
    is centred at y = ``gate_y`` of the east wall; the lane runs :data:`GARAGE_LANE_GAP` east of
    the wall's outer face; ``slots`` slots stand in a row :data:`GARAGE_ROW_GAP` east of the
    lane, :data:`GARAGE_SLOT_GAP` apart, centred on the gate, ordered nearest the gate first
    (ties: south first). Deterministic.

    Raises:
        ConfigError: fewer than one slot, or a radius that is not positive.
    """
    if slots < 1:
        raise ConfigError(f"a garage needs at least 1 slot, got {slots}")
    if not radius > 0:
        raise ConfigError(f"robot radius must be > 0 [m], got {radius}")
    wall_x = arena[0] / 2
    outer_x = wall_x + wall_thickness
    lane_x = outer_x + GARAGE_LANE_GAP + radius
    row_x = lane_x + 2 * radius + GARAGE_ROW_GAP
    pitch = 2 * radius + GARAGE_SLOT_GAP
    ys = gate_y + (np.arange(slots) - (slots - 1) / 2) * pitch
    order = np.argsort(np.abs(ys - gate_y) + 1e-6 * (ys - gate_y), kind="stable")
    out = np.zeros((slots, 3))
    out[:, 0] = row_x
    out[:, 1] = ys[order]
    out[:, 2] = np.pi
    return Garage(
        slots=out,
        lane_x=float(lane_x),
        gate=(float(gate_y), float(2 * radius + 2 * GATE_PLAY)),
        mouth=(float(lane_x), float(gate_y)),
        threshold=(float(wall_x - THRESHOLD_GAP - radius), float(gate_y)),
        wall_x=float(wall_x),
        outer_x=float(outer_x),
        radius=float(radius),
    )


class _CrowdedError(Exception):
    """One placement attempt got stuck (the next attempt starts over)."""


@dataclass(frozen=True)
class Placement:
    """Poses in the floor plane. robots: (N, 3) x, y [m], yaw [rad]; bricks: name -> (3,) same;
    colours: brick name -> its colour (one of BRICK_COLORS); spares: (K, 3) parked spare robots
    in the garage outside the arena (see :func:`garage`; empty unless asked for)."""

    robots: np.ndarray
    bricks: dict[str, np.ndarray]
    colours: dict[str, str]
    spares: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 3)))


def _sample(
    rng: np.random.Generator,
    region: Region,
    radius: float,
    placed: list[tuple[float, float, float]],
    clearance: float,
    what: str,
) -> tuple[float, float]:
    low = region.low + radius
    high = region.high - radius
    if np.any(low > high):
        raise ConfigError(
            f"the field {list(region.size)} m is too small for {what} of radius {radius:.3f} m"
        )
    centers = np.array([(x, y) for x, y, _ in placed]).reshape(-1, 2)
    radii = np.array([r for _, _, r in placed])
    for _ in range(_TRIES_PER_OBJECT):
        xy = rng.uniform(low, high)
        if centers.size == 0 or np.all(
            np.hypot(*(centers - xy).T) >= radii + radius + clearance - 1e-12
        ):
            return float(xy[0]), float(xy[1])
    raise _CrowdedError(what)


def place(
    field: Region,
    robots: int,
    bricks: dict[str, int],
    seed: int,
    robot_radius: float,
    brick_radius: float,
    clearance: float = 0.02,
) -> Placement:
    """Place ``robots`` robots and ``bricks`` (colour -> count) in ``field``.

    robot_radius, brick_radius: footprint bounding circles [m]; clearance: gap kept between any two
    objects [m]. Bricks are named ``<colour>_<i>``. Yaws are uniform in [-pi, pi).

    Raises:
        ConfigError: a negative count, or the field cannot hold everything.
    """
    if robots < 0 or any(n < 0 for n in bricks.values()):
        raise ConfigError(f"counts must be >= 0, got robots={robots}, bricks={bricks}")
    rng = np.random.Generator(np.random.PCG64(seed))
    stuck = ""
    for _ in range(_RESTARTS):
        try:
            return _attempt(rng, field, robots, bricks, robot_radius, brick_radius, clearance)
        except _CrowdedError as exc:
            stuck = str(exc)
    raise ConfigError(
        f"could not place {stuck} without overlap in {_RESTARTS} attempts: the field "
        f"{list(field.size)} m is too crowded for {robots} robots (radius {robot_radius:.3f} m) "
        f"and {sum(bricks.values())} bricks (radius {brick_radius:.3f} m)"
    )


def _attempt(
    rng: np.random.Generator,
    field: Region,
    robots: int,
    bricks: dict[str, int],
    robot_radius: float,
    brick_radius: float,
    clearance: float,
) -> Placement:
    placed: list[tuple[float, float, float]] = []
    robot_poses = np.zeros((robots, 3))
    for i in range(robots):
        x, y = _sample(rng, field, robot_radius, placed, clearance, f"robot r{i}")
        placed.append((x, y, robot_radius))
        robot_poses[i] = (x, y, rng.uniform(-np.pi, np.pi))
    brick_poses: dict[str, np.ndarray] = {}
    colours: dict[str, str] = {}
    for color, count in bricks.items():
        for i in range(count):
            name = f"{color}_{i}"
            colours[name] = color
            x, y = _sample(rng, field, brick_radius, placed, clearance, f"brick {name}")
            placed.append((x, y, brick_radius))
            brick_poses[name] = np.array([x, y, rng.uniform(-np.pi, np.pi)])
    return Placement(robots=robot_poses, bricks=brick_poses, colours=colours)
