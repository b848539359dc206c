"""Scenario files: ``scenarios/<name>/`` with ``domain.pddl``, ``problem.pddl``, ``scenario.yaml``.

The YAML holds what is not PDDL: the mappings (M_act, M_pred; validated by the executive) and one
or more *layouts*, the physical arrangement of a world (arena, field, target areas and their
slots, brick counts, AprilTags, external sensor). Both the flat 2D world and the MuJoCo twin build
themselves from a :class:`Layout`.

World frame of a layout: origin at the arena centre on the floor, x to the right, y toward the
target wall (the "north" wall), z up; metres and radians throughout.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from pgswarm.errors import ConfigError, choices

__all__ = [
    "BRICK_COLORS",
    "SCENARIOS_DIR",
    "Area",
    "Layout",
    "Region",
    "Scenario",
    "SensorSpec",
    "TagSpec",
    "available_scenarios",
    "load_scenario",
]

SCENARIOS_DIR = Path(__file__).resolve().parent.parent / "scenarios"
BRICK_COLORS = ("red", "yellow", "green", "white")


@dataclass(frozen=True)
class Region:
    """An axis-aligned rectangle on the floor. center: (2,) [m]; size: (2,) full extents [m]."""

    center: tuple[float, float]
    size: tuple[float, float]

    @property
    def low(self) -> np.ndarray:
        """(2,) lower-left corner [m]."""
        return np.asarray(self.center) - np.asarray(self.size) / 2

    @property
    def high(self) -> np.ndarray:
        """(2,) upper-right corner [m]."""
        return np.asarray(self.center) + np.asarray(self.size) / 2

    def contains(self, xy: np.ndarray) -> np.ndarray:
        """Whether points lie inside. xy: (..., 2) [m] -> (...,) bool."""
        xy = np.asarray(xy)
        return np.all((xy >= self.low) & (xy <= self.high), axis=-1)


@dataclass(frozen=True)
class Area(Region):
    """A target row that holds ``capacity`` bricks in evenly spaced slots along its long side."""

    name: str = ""
    capacity: int = 0

    def slots(self) -> np.ndarray:
        """(capacity, 2) slot centres [m], spread along the longer side of the area."""
        cx, cy = self.center
        w, h = self.size
        t = (np.arange(self.capacity) + 0.5) / self.capacity - 0.5
        if w >= h:
            return np.stack([cx + t * w, np.full(self.capacity, cy)], axis=1)
        return np.stack([np.full(self.capacity, cx), cy + t * h], axis=1)


@dataclass(frozen=True)
class TagSpec:
    """An AprilTag (tag36h11) on a wall.

    position: (3,) centre of the tag [m]; facing: (2,) unit normal of the tag face in the floor
    plane, pointing into the arena; size: edge of the black square [m].
    """

    id: int
    position: tuple[float, float, float]
    facing: tuple[float, float]
    size: float

    def frame(self) -> np.ndarray:
        """(3, 3) rotation world <- tag: columns are the tag's x (right, seen from the front),
        y (up) and z (out of the face, into the arena) axes, OpenCV's marker convention."""
        normal = np.array([self.facing[0], self.facing[1], 0.0])
        up = np.array([0.0, 0.0, 1.0])
        right = np.cross(up, normal)
        return np.stack([right, up, normal], axis=1)

    def corners_world(self) -> np.ndarray:
        """(4, 3) corners of the black square in the world [m], OpenCV's marker order seen from
        the front: top-left, top-right, bottom-right, bottom-left."""
        h = self.size / 2
        local = np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]])
        return np.asarray(self.position) + local @ self.frame().T


@dataclass(frozen=True)
class SensorSpec:
    """An external sensor near the drop-off that counts bricks per colour in the target areas.

    position: (2,) [m]; range: agents within this distance receive its reports [m].
    """

    position: tuple[float, float]
    range: float


@dataclass(frozen=True)
class Layout:
    """The physical arrangement of one world of a scenario (see the module docstring for frames)."""

    name: str
    arena: tuple[float, float]
    wall_height: float
    field: Region
    areas: dict[str, Area]
    area_order: tuple[str, ...]
    bricks: dict[str, int]
    robots: int
    tags: tuple[TagSpec, ...]
    sensor: SensorSpec | None

    def area_sizes(self) -> dict[str, int]:
        """Capacity of each area, by name (the sizes the completion criteria use)."""
        return {name: area.capacity for name, area in self.areas.items()}


@dataclass(frozen=True)
class Scenario:
    """A scenario folder, loaded and validated.

    mappings is the raw ``mappings`` section; the executive validates it (it owns its schema).
    """

    name: str
    directory: Path
    domain_path: Path
    problem_path: Path
    summary: str
    mappings: Mapping[str, Any]
    layouts: dict[str, Layout]
    default_layout: str
    raw: Mapping[str, Any] = field(repr=False)

    def layout(self, name: str | None = None) -> Layout:
        """The named layout (the scenario's default when None)."""
        key = self.default_layout if name is None else name
        if key not in self.layouts:
            raise ConfigError(
                f"no layout '{key}'; layouts: {choices(self.layouts)}",
                self.directory / "scenario.yaml",
                "layouts",
            )
        return self.layouts[key]


def available_scenarios(root: Path = SCENARIOS_DIR) -> list[str]:
    """Names of the scenario folders under root."""
    if not root.is_dir():
        return []
    return sorted(p.name for p in root.iterdir() if (p / "domain.pddl").is_file())


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load ``scenarios/<name>`` (by name) or a scenario folder (by path).

    Raises:
        ConfigError: unknown scenario, missing file, or a bad key (named with its dotted path).
    """
    candidate = Path(name_or_path)
    directory = candidate if candidate.is_dir() else SCENARIOS_DIR / str(name_or_path)
    if not directory.is_dir():
        raise ConfigError(
            f"unknown scenario '{name_or_path}'; scenarios: {choices(available_scenarios())}",
            directory,
        )
    path = directory / "scenario.yaml"
    if not path.is_file():
        raise ConfigError("scenario.yaml is missing", path)
    try:
        # libyaml's safe loader when PyYAML has it: the same documents, ~7x faster to parse.
        raw = yaml.load(path.read_text(), Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    except yaml.YAMLError as exc:
        raise ConfigError(f"not valid YAML: {exc}", path) from exc
    reader = _Reader(path)
    root = reader.mapping(raw, "")
    planning = reader.mapping(root.get("planning", {}), "planning")
    domain = directory / reader.text(planning.get("domain", "domain.pddl"), "planning.domain")
    problem = directory / reader.text(planning.get("problem", "problem.pddl"), "planning.problem")
    for key, p in (("planning.domain", domain), ("planning.problem", problem)):
        if not p.is_file():
            raise ConfigError(f"file not found: {p}", path, key)
    layouts_raw = reader.mapping(root.get("layouts"), "layouts")
    if not layouts_raw:
        raise ConfigError("at least one layout is required", path, "layouts")
    layouts = {
        name: reader.layout(name, spec, f"layouts.{name}") for name, spec in layouts_raw.items()
    }
    default = reader.text(root.get("default_layout", next(iter(layouts))), "default_layout")
    if default not in layouts:
        raise ConfigError(
            f"'{default}' is not a layout; layouts: {choices(layouts)}", path, "default_layout"
        )
    return Scenario(
        name=reader.text(root.get("name", directory.name), "name"),
        directory=directory,
        domain_path=domain,
        problem_path=problem,
        summary=reader.text(root.get("summary", ""), "summary"),
        mappings=reader.mapping(root.get("mappings", {}), "mappings"),
        layouts=layouts,
        default_layout=default,
        raw=root,
    )


class _Reader:
    """Typed access to YAML values with errors that name the file and the dotted key."""

    def __init__(self, path: Path):
        self.path = path

    def fail(self, key: str, detail: str) -> ConfigError:
        return ConfigError(detail, self.path, key)

    def mapping(self, value: Any, key: str) -> dict[str, Any]:
        if value is None:
            raise self.fail(key or "<root>", "is required")
        if not isinstance(value, dict):
            raise self.fail(key or "<root>", f"expected a mapping, got {type(value).__name__}")
        return value

    def text(self, value: Any, key: str) -> str:
        if not isinstance(value, str):
            raise self.fail(key, f"expected a string, got {value!r}")
        return value

    def number(self, value: Any, key: str, positive: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(key, f"expected a number, got {value!r}")
        if positive and value <= 0:
            raise self.fail(key, f"must be > 0, got {value!r}")
        return float(value)

    def count(self, value: Any, key: str) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or value < 0:
            raise self.fail(key, f"expected a non-negative integer, got {value!r}")
        return value

    def vector(self, value: Any, key: str, n: int) -> tuple[float, ...]:
        if not isinstance(value, list | tuple) or len(value) != n:
            raise self.fail(key, f"expected a list of {n} numbers, got {value!r}")
        return tuple(self.number(v, f"{key}[{i}]") for i, v in enumerate(value))

    def region(self, value: Any, key: str) -> Region:
        spec = self.mapping(value, key)
        center = self.vector(spec.get("center"), f"{key}.center", 2)
        size = self.vector(spec.get("size"), f"{key}.size", 2)
        if min(size) <= 0:
            raise self.fail(f"{key}.size", f"extents must be > 0, got {list(size)}")
        return Region((center[0], center[1]), (size[0], size[1]))

    def layout(self, name: str, value: Any, key: str) -> Layout:
        spec = self.mapping(value, key)
        known = {"arena", "wall_height", "field", "areas", "bricks", "robots", "tags", "sensor"}
        unknown = set(spec) - known
        if unknown:
            raise self.fail(f"{key}.{sorted(unknown)[0]}", f"unknown key; keys: {choices(known)}")
        arena_spec = self.mapping(spec.get("arena"), f"{key}.arena")
        ax, ay = self.vector(arena_spec.get("size"), f"{key}.arena.size", 2)
        half = np.array([ax, ay]) / 2
        field_region = self.region(spec.get("field"), f"{key}.field")
        areas: dict[str, Area] = {}
        for area_name, area_spec in self.mapping(spec.get("areas"), f"{key}.areas").items():
            akey = f"{key}.areas.{area_name}"
            region = self.region(area_spec, akey)
            capacity = self.count(self.mapping(area_spec, akey).get("capacity"), f"{akey}.capacity")
            areas[area_name] = Area(region.center, region.size, area_name, capacity)
        for rkey, region in [(f"{key}.field", field_region)] + [
            (f"{key}.areas.{n}", a) for n, a in areas.items()
        ]:
            if np.any(region.low < -half) or np.any(region.high > half):
                raise self.fail(rkey, f"lies outside the arena of size {[ax, ay]}")
        bricks_spec = self.mapping(spec.get("bricks"), f"{key}.bricks")
        bricks = {c: self.count(n, f"{key}.bricks.{c}") for c, n in bricks_spec.items()}
        bad = set(bricks) - set(BRICK_COLORS)
        if bad:
            raise self.fail(
                f"{key}.bricks.{sorted(bad)[0]}",
                f"unknown colour; colours: {choices(BRICK_COLORS)}",
            )
        tags = []
        for i, tag in enumerate(spec.get("tags", []) or []):
            tkey = f"{key}.tags[{i}]"
            t = self.mapping(tag, tkey)
            fx, fy = self.vector(t.get("facing"), f"{tkey}.facing", 2)
            norm = float(np.hypot(fx, fy))
            if norm == 0:
                raise self.fail(f"{tkey}.facing", "must be a non-zero vector")
            px, py, pz = self.vector(t.get("position"), f"{tkey}.position", 3)
            tags.append(
                TagSpec(
                    id=self.count(t.get("id"), f"{tkey}.id"),
                    position=(px, py, pz),
                    facing=(fx / norm, fy / norm),
                    size=self.number(t.get("size"), f"{tkey}.size", positive=True),
                )
            )
        ids = [t.id for t in tags]
        if len(ids) != len(set(ids)):
            raise self.fail(f"{key}.tags", f"tag ids must be unique, got {ids}")
        sensor = None
        if spec.get("sensor") is not None:
            s = self.mapping(spec["sensor"], f"{key}.sensor")
            sx, sy = self.vector(s.get("position"), f"{key}.sensor.position", 2)
            sensor = SensorSpec((sx, sy), self.number(s.get("range"), f"{key}.sensor.range", True))
        return Layout(
            name=name,
            arena=(ax, ay),
            wall_height=self.number(spec.get("wall_height", 0.3), f"{key}.wall_height", True),
            field=field_region,
            areas=areas,
            area_order=tuple(areas),
            bricks=bricks,
            robots=self.count(spec.get("robots", 4), f"{key}.robots"),
            tags=tuple(tags),
            sensor=sensor,
        )
