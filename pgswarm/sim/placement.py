"""Seeded, non-overlapping initial placement of robots and bricks in a layout's field.

Each object is a disc in the floor plane (its footprint's bounding circle); a placement keeps
every pair of discs ``clearance`` apart and every disc inside the field. Robots are placed first
(largest first makes the rejection sampling converge), then bricks, colour by colour in the
order given, each with a uniformly random yaw. An attempt that gets stuck starts over (up to 50
times) with the generator's next draws. Only ``numpy.random.Generator(PCG64(seed))`` draws
are used, in a fixed order, so a seed gives the same placement on every machine.

Spare robots (robots that may join a running twin) are not placed in the field: :func:`park`
lines them up outside the arena, south of its south wall, with no random draws (a placement
with spares draws exactly what the same placement without them draws).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from pgswarm.errors import ConfigError
from pgswarm.scenario import Region

__all__ = ["PARK_GAP", "PARK_SPACING", "Placement", "park", "place"]

_TRIES_PER_OBJECT = 500
_RESTARTS = 50
PARK_GAP = 2.0
"""Parked spares stand this far [m] south of the arena's south wall (out of the robots' way,
and well beyond the 0.3 m high wall for their cameras)."""
PARK_SPACING = 0.6
"""Centre distance of neighbouring parked spares [m] (LoCoBot footprint 0.36 m across)."""


class _CrowdedError(Exception):
    """One placement attempt got stuck (the next attempt starts over)."""


@dataclass(frozen=True)
class Placement:
    """Poses in the floor plane. robots: (N, 3) x, y [m], yaw [rad]; bricks: name -> (3,) same;
    colours: brick name -> its colour (one of BRICK_COLORS); spares: (K, 3) parked spare robots
    outside the arena (see :func:`park`; empty unless asked for)."""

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


def park(arena: tuple[float, float], count: int, spacing: float = PARK_SPACING) -> np.ndarray:
    """(count, 3) poses x, y [m], yaw [rad] of ``count`` parked spare robots: one row centred on
    x = 0, :data:`PARK_GAP` south of the south wall of an arena ``arena`` (width, depth) [m]
    centred on the origin, ``spacing`` [m] apart, facing north (yaw pi / 2). Deterministic.

    Raises:
        ConfigError: a negative count or a spacing that is not positive.
    """
    if count < 0:
        raise ConfigError(f"spare robots must be >= 0, got {count}")
    if not spacing > 0:
        raise ConfigError(f"parking spacing must be > 0 [m], got {spacing}")
    out = np.zeros((count, 3))
    out[:, 0] = (np.arange(count) - (count - 1) / 2) * spacing
    out[:, 1] = -arena[1] / 2 - PARK_GAP
    out[:, 2] = np.pi / 2
    return out
