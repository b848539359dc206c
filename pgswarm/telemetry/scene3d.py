"""The run as a Foxglove 3D scene (``foxglove_msgs/msg/SceneUpdate`` entities, in frame ``map``).

Static entities (``arena``: floor outline, walls, areas coloured by their brick colour with
their names, AprilTags) and dynamic ones (one ``robot/<id>`` per robot: a cylinder of the base
radius with a heading arrow and its id; ``bricks``: every brick as a box of the Duplo 2x4 size).
Values are plain dicts for the CDR encoder; sizes [m], colours (r, g, b, a) in 0..1.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from pgswarm.facts import BASE_RADIUS
from pgswarm.telemetry import ros

__all__ = ["BRICK_SIZE", "dynamic_entities", "static_entities"]

BRICK_SIZE = (0.0318, 0.0636, 0.0192)
"""Duplo 2x4 body (x, y, z) [m] (../shared/reference/locobot_px100.md)."""

_IDENTITY = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}


def _color(rgba: Sequence[float]) -> dict[str, float]:
    return {"r": float(rgba[0]), "g": float(rgba[1]), "b": float(rgba[2]), "a": float(rgba[3])}


def _pose(x: float, y: float, z: float, q: Mapping[str, float] = _IDENTITY) -> dict[str, Any]:
    return {"position": {"x": float(x), "y": float(y), "z": float(z)}, "orientation": dict(q)}


def _cube(
    x: float,
    y: float,
    z: float,
    size: Sequence[float],
    rgba: Sequence[float],
    q: Mapping[str, float] = _IDENTITY,
) -> dict[str, Any]:
    return {
        "pose": _pose(x, y, z, q),
        "size": {"x": float(size[0]), "y": float(size[1]), "z": float(size[2])},
        "color": _color(rgba),
    }


def _text(x: float, y: float, z: float, text: str, size: float = 0.08) -> dict[str, Any]:
    return {
        "pose": _pose(x, y, z),
        "billboard": True,
        "font_size": size,
        "scale_invariant": False,
        "color": _color((1.0, 1.0, 1.0, 1.0)),
        "text": text,
    }


def _entity(stamp: float, entity_id: str, **parts: list[dict[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {
        "timestamp": ros.time_msg(stamp),
        "frame_id": "map",
        "id": entity_id,
        "lifetime": {"sec": 0, "nanosec": 0},
        "frame_locked": False,
        "metadata": [],
    }
    for key in ("arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"):
        out[key] = parts.get(key, [])
    return out


_AREA_RGBA = {
    "red": (0.85, 0.1, 0.1, 0.35),
    "yellow": (0.95, 0.8, 0.1, 0.35),
    "green": (0.1, 0.7, 0.2, 0.35),
    "white": (0.9, 0.9, 0.9, 0.35),
}


def static_entities(stamp: float, layout: Any) -> list[dict[str, Any]]:
    """The arena of ``layout`` (a :class:`pgswarm.scenario.Layout`): floor, walls, areas, tags."""
    ax, ay = (float(v) for v in layout.arena)
    wall = float(getattr(layout, "wall_height", 0.1) or 0.1)
    grey = (0.55, 0.55, 0.6, 1.0)
    cubes = [_cube(0.0, 0.0, -0.005, (ax, ay, 0.01), (0.25, 0.25, 0.28, 1.0))]
    for x, y, sx, sy in (
        (0, ay / 2, ax, 0.02),
        (0, -ay / 2, ax, 0.02),
        (ax / 2, 0, 0.02, ay),
        (-ax / 2, 0, 0.02, ay),
    ):
        cubes.append(_cube(x, y, wall / 2, (sx, sy, wall), grey))
    texts = []
    for name in layout.area_order:
        area = layout.areas[name]
        colour = getattr(area, "color", None) or getattr(area, "colour", None)
        rgba = _AREA_RGBA.get(str(colour), (0.4, 0.6, 0.9, 0.35))
        (cx, cy), (sx, sy) = area.center, area.size
        cubes.append(_cube(cx, cy, 0.001, (sx, sy, 0.002), rgba))
        texts.append(_text(cx, cy, 0.12, name))
    for tag in layout.tags:
        yaw = math.atan2(tag.facing[1], tag.facing[0])
        cubes.append(
            _cube(
                tag.position[0],
                tag.position[1],
                tag.position[2],
                (0.005, tag.size, tag.size),
                (0.95, 0.95, 0.95, 1.0),
                ros.quaternion(yaw),
            )
        )
        texts.append(
            _text(
                tag.position[0], tag.position[1], tag.position[2] + tag.size, f"tag {tag.id}", 0.05
            )
        )
    return [_entity(stamp, "arena", cubes=cubes, texts=texts)]


def dynamic_entities(
    stamp: float,
    robots: Mapping[str, Sequence[float]],
    bricks: Sequence[Mapping[str, Any]],
    brick_rgba: Mapping[str, Sequence[float]],
) -> list[dict[str, Any]]:
    """Robots (id -> (x, y, yaw) [m, m, rad]) and bricks (dicts with color, position (3,) [m],
    quat (w, x, y, z)) as entities."""
    out = []
    for rid, (x, y, yaw) in robots.items():
        q = ros.quaternion(float(yaw))
        cylinder = {
            "pose": _pose(x, y, 0.06, q),
            "size": {"x": 2 * BASE_RADIUS, "y": 2 * BASE_RADIUS, "z": 0.12},
            "bottom_scale": 1.0,
            "top_scale": 1.0,
            "color": _color((0.2, 0.35, 0.8, 0.9)),
        }
        arrow = {
            "pose": _pose(x, y, 0.13, q),
            "shaft_length": BASE_RADIUS,
            "shaft_diameter": 0.02,
            "head_length": 0.06,
            "head_diameter": 0.05,
            "color": _color((1.0, 0.6, 0.1, 1.0)),
        }
        out.append(
            _entity(
                stamp,
                f"robot/{rid}",
                cylinders=[cylinder],
                arrows=[arrow],
                texts=[_text(x, y, 0.3, rid)],
            )
        )
    cubes = []
    for b in bricks:
        p, qw = b["position"], b["quat"]
        q = {"w": float(qw[0]), "x": float(qw[1]), "y": float(qw[2]), "z": float(qw[3])}
        cubes.append(
            _cube(
                p[0],
                p[1],
                p[2],
                BRICK_SIZE,
                brick_rgba.get(str(b["color"]), (0.5, 0.5, 0.5, 1.0)),
                q,
            )
        )
    out.append(_entity(stamp, "bricks", cubes=cubes))
    return out
