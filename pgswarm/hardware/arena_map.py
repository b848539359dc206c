"""The fleet's arena for perception: the measured AprilTag map and the arena size of the fleet file.

On real robots the tags' world poses are the lab's measured ones (``arena.tag_map`` of the fleet
file, e.g. ``hardware/arena_tags.yaml``; format: :mod:`pgswarm.perception.tag_map`), not the
scenario layout's. :func:`fleet_arena` reads and checks the map and gives the two things a
robot's perception uses:

- the :class:`~pgswarm.perception.tag_map.TagMap` of the measured corners (the AprilTag pose
  fixes, :class:`~pgswarm.perception.pipeline.PerceptionPipeline`), exactly as measured;
- the scenario layout with the fleet's arena size and the map's tags as
  :class:`~pgswarm.scenario.TagSpec` (centre, horizontal facing, size: where the gaze looks for
  tags and what the skills' map holds), so nothing of the robot's side sees the layout's tags.

Checks (a :class:`ConfigError` names the file, the key and the valid values): the map file
reads and parses (:meth:`TagMap.load`); every size is positive, every corner finite, each
tag's corners form a square of its ``size`` (within :data:`SQUARE_TOLERANCE`); the map's
``layout`` (when the file names one) is the fleet's; the fleet's ``arena.size`` is the
layout's (within 1 cm); and the tag map fits the arena: every corner within the walls (grown by
:data:`WALL_TOLERANCE`), at most :data:`MAX_TAG_HEIGHT` up, each tag facing into the arena.
"""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from pgswarm.errors import ConfigError
from pgswarm.perception.tag_map import TagMap
from pgswarm.scenario import Layout, TagSpec

__all__ = [
    "MAX_TAG_HEIGHT",
    "SQUARE_TOLERANCE",
    "WALL_TOLERANCE",
    "check_tag_map",
    "fleet_arena",
    "layout_with_tags",
]

SQUARE_TOLERANCE = 0.005
"""How far [m] a tag's edges and diagonals may be from a square of its ``size``."""
WALL_TOLERANCE = 0.03
"""How far [m] outside the arena's inner wall faces a tag corner may lie (the wall's paint,
a measuring error)."""
MAX_TAG_HEIGHT = 2.0
"""Highest a tag corner may be [m] above the floor."""


def check_tag_map(tag_map: TagMap, arena: tuple[float, float], path: Path, fleet: Path) -> None:
    """Raise a :class:`ConfigError` unless every tag of ``tag_map`` (read from ``path``) is a
    square of its size that lies within the arena ``arena`` (x, y [m], centred on the origin;
    the fleet file ``fleet``'s ``arena.size``) and faces into it."""
    half = np.asarray(arena, float) / 2.0
    for tag_id in sorted(tag_map.corners):
        key = f"tags[id {tag_id}]"
        c = np.asarray(tag_map.corners[tag_id], float)
        size = tag_map.sizes[tag_id]
        if not (math.isfinite(size) and size > 0):
            raise ConfigError(f"size must be a positive number [m], got {size!r}", path, key)
        if not np.all(np.isfinite(c)):
            raise ConfigError("corners must be finite numbers [m]", path, key)
        edges = np.linalg.norm(c - np.roll(c, -1, axis=0), axis=1)
        diagonals = np.linalg.norm(c[:2] - c[2:], axis=1)
        if np.max(np.abs(edges - size)) > SQUARE_TOLERANCE or np.max(
            np.abs(diagonals - size * math.sqrt(2))
        ) > SQUARE_TOLERANCE * math.sqrt(2):
            raise ConfigError(
                f"the corners are not a {size * 1000:.0f} mm square (edges "
                f"{[round(float(e) * 1000, 1) for e in edges]} mm; valid: within "
                f"{SQUARE_TOLERANCE * 1000:.0f} mm of size, in the order top-left, top-right, "
                "bottom-right, bottom-left seen facing the tag)",
                path,
                key + ".corners",
            )
        outside = np.abs(c[:, :2]) - half
        if np.max(outside) > WALL_TOLERANCE or np.min(c[:, 2]) < -WALL_TOLERANCE:
            raise ConfigError(
                f"tag {tag_id} (corners x {c[:, 0].min():.3f}..{c[:, 0].max():.3f}, y "
                f"{c[:, 1].min():.3f}..{c[:, 1].max():.3f}, z {c[:, 2].min():.3f} m) lies outside "
                f"the arena of {fleet} (arena.size {list(arena)} m: x within +-{half[0]:g}, y "
                f"within +-{half[1]:g} m, +{WALL_TOLERANCE * 100:g} cm, z >= 0)",
                path,
                key + ".corners",
            )
        if np.max(c[:, 2]) > MAX_TAG_HEIGHT:
            raise ConfigError(
                f"tag {tag_id} reaches z = {np.max(c[:, 2]):.3f} m; valid: at most "
                f"{MAX_TAG_HEIGHT:g} m above the floor",
                path,
                key + ".corners",
            )
        normal = _normal(tag_map, tag_id)
        inward = -np.asarray(c.mean(axis=0)[:2])
        if np.linalg.norm(normal[:2]) < 0.5 or float(normal[:2] @ inward) <= 0.0:
            raise ConfigError(
                f"tag {tag_id} faces {np.round(normal, 3).tolist()}, not into the arena (the "
                "corners' order must be top-left, top-right, bottom-right, bottom-left seen "
                "facing the tag, on a roughly vertical tag)",
                path,
                key + ".corners",
            )


def _normal(tag_map: TagMap, tag_id: int) -> np.ndarray:
    """(3,) unit normal of a tag's face (its z axis, out of the face) in the world."""
    rotation, _centre = tag_map.pose(tag_id)
    return np.asarray(rotation[:, 2], float)


def layout_with_tags(layout: Layout, tag_map: TagMap, arena: tuple[float, float]) -> Layout:
    """``layout`` with arena size ``arena`` [m] and the tags of ``tag_map`` (centre, the
    horizontal part of the face normal, size) in place of its own, sorted by id."""
    tags = []
    for tag_id in sorted(tag_map.corners):
        normal = _normal(tag_map, tag_id)[:2]
        facing = normal / np.linalg.norm(normal)
        centre = np.asarray(tag_map.corners[tag_id], float).mean(axis=0)
        tags.append(
            TagSpec(
                id=int(tag_id),
                position=(float(centre[0]), float(centre[1]), float(centre[2])),
                facing=(float(facing[0]), float(facing[1])),
                size=float(tag_map.sizes[tag_id]),
            )
        )
    return dataclasses.replace(layout, arena=(float(arena[0]), float(arena[1])), tags=tuple(tags))


def fleet_arena(fleet: Any, layout: Layout) -> tuple[Layout, TagMap]:
    """The perception map of a fleet (:class:`pgswarm.hardware.fleet.Fleet`) working in
    ``layout``: (the layout with the fleet's arena and tags, the measured tag map).

    Raises:
        ConfigError: the fleet's ``arena.size`` is not the layout's; the tag map is missing,
            unreadable, names another layout, or does not fit the arena (see the module doc).
    """
    src: Path = fleet.source
    arena = tuple(float(v) for v in fleet.arena_size)
    if any(abs(a - b) > 0.01 for a, b in zip(arena, layout.arena, strict=True)):
        raise ConfigError(
            f"arena {list(arena)} m differs from layout {layout.name!r} "
            f"({list(layout.arena)} m); valid: the layout's size within 1 cm",
            src,
            key="arena.size",
        )
    path = Path(fleet.tag_map)
    if not path.is_file():
        raise ConfigError(f"no such tag map file {path}", src, key="arena.tag_map")
    tag_map = TagMap.load(path)
    if not tag_map.corners:
        raise ConfigError("the tag map lists no tags; valid: at least one", path, key="tags")
    try:
        named = (yaml.safe_load(path.read_text(encoding="utf-8")) or {}).get("layout")
    except (OSError, yaml.YAMLError, AttributeError):
        named = None
    if named is not None and str(named) != layout.name:
        raise ConfigError(
            f"the tag map is for layout {named!r}, the fleet works in {layout.name!r} "
            f"(fleet file {src}, key layout); valid: {layout.name!r} or no layout key",
            path,
            key="layout",
        )
    check_tag_map(tag_map, (arena[0], arena[1]), path, src)
    return layout_with_tags(layout, tag_map, (arena[0], arena[1])), tag_map
