"""Scenario files: ``scenarios/<name>/`` with ``domain.pddl``, ``problem.pddl``, ``scenario.yaml``
(the shipped ones in ``pgswarm/assets/scenarios/``, :data:`SCENARIOS_DIR`).

The YAML holds what is not PDDL: the mappings (M_act, M_pred; validated by the executive) and one
or more *layouts*, the physical arrangement of a world (arena, field, target areas and their
slots, brick counts, AprilTags, external sensor). Both the flat 2D world and the MuJoCo twin build
themselves from a :class:`Layout`.

World frame of a layout: origin at the arena centre on the floor, x to the right, y toward the
target wall (the "north" wall), z up; metres and radians throughout.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from pgswarm.assets import asset_dir
from pgswarm.errors import ConfigError, InputError, choices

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
    "slot_fit_error",
]

SCENARIOS_DIR: Path = asset_dir("scenarios")
"""The shipped scenarios, ``pgswarm/assets/scenarios/`` (found through importlib.resources, so an
installed wheel has them too); :func:`load_scenario` takes a name under it or any folder."""
BRICK_COLORS = ("red", "yellow", "green", "white")
MAX_SCENARIO_BYTES = 1024 * 1024
"""Largest scenario.yaml read [bytes] (the shipped ones are ~10 kB)."""
_ROOT_KEYS = ("name", "summary", "planning", "mappings", "default_layout", "layouts")
_PLANNING_KEYS = ("domain", "problem")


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


def slot_fit_error(area: Area) -> str | None:
    """Why a brick (:data:`~pgswarm.facts.BRICK_SIZE` footprint) does not fit one slot
    of ``area`` in either orientation, or None when it fits. A slot is the area's depth (its
    short side) by its long side divided by the capacity."""
    from pgswarm.facts import BRICK_SIZE

    long_side, depth = max(area.size), min(area.size)
    pitch = long_side / area.capacity
    short, long = sorted(BRICK_SIZE[:2])
    if (pitch >= short and depth >= long) or (pitch >= long and depth >= short):
        return None
    return (
        f"{area.capacity} slots of {pitch * 1000:.1f} x {depth * 1000:.1f} mm do not fit a "
        f"{short * 1000:.1f} x {long * 1000:.1f} mm brick; at most "
        f"{_max_slots(long_side, depth, short, long)} slots fit this area"
    )


def _max_slots(long_side: float, depth: float, short: float, long: float) -> int:
    if depth >= long:
        return int(long_side // short)
    if depth >= short:
        return int(long_side // long)
    return 0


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

    def area_at(self, x: float, y: float, margin: float = 0.0) -> str | None:
        """The first area (in ``area_order``) whose rectangle, grown by ``margin`` [m], holds
        the point (x, y) [m] (edges included), or None."""
        for name in self.area_order:
            a = self.areas[name]
            lo, hi = a.low, a.high
            if lo[0] - margin <= x <= hi[0] + margin and lo[1] - margin <= y <= hi[1] + margin:
                return name
        return None

    def area_near(self, x: float, y: float, reach: float) -> str | None:
        """The area whose rectangle is nearest the point (x, y) [m], if it lies within ``reach``
        [m] of it (inside counts as 0; ties go to the first in ``area_order``), else None.

        A brick pushed into the gap between two rows, or just out in front of a row, belongs
        to the row it came from as far as a robot can tell: the nearer one.
        """
        best, best_d = None, float("inf")
        for name in self.area_order:
            a = self.areas[name]
            lo, hi = a.low, a.high
            dx = max(lo[0] - x, 0.0, x - hi[0])
            dy = max(lo[1] - y, 0.0, y - hi[1])
            d = (dx * dx + dy * dy) ** 0.5
            if d <= reach and d < best_d:
                best, best_d = name, d
        return best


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
    """Load ``SCENARIOS_DIR/<name>`` (by name), a scenario folder, or its scenario.yaml (by path).

    Raises:
        ConfigError: unknown scenario, missing file, a file that is too large or not UTF-8,
            or a bad key (named with its dotted path).
    """
    candidate = Path(name_or_path)
    if candidate.name == "scenario.yaml" and candidate.is_file():
        candidate = candidate.parent
    directory = candidate if candidate.is_dir() else SCENARIOS_DIR / str(name_or_path)
    if not directory.is_dir():
        raise ConfigError(
            f"unknown scenario '{name_or_path}'; scenarios: {choices(available_scenarios())}",
            directory,
        )
    path = directory / "scenario.yaml"
    if not path.is_file():
        raise ConfigError("scenario.yaml is missing", path)
    raw = _read_yaml(path)
    reader = _Reader(path)
    root = reader.mapping(raw, "")
    reader.known(root, "", _ROOT_KEYS)
    planning = reader.mapping(root.get("planning", {}), "planning")
    reader.known(planning, "planning", _PLANNING_KEYS)
    domain = directory / reader.text(planning.get("domain", "domain.pddl"), "planning.domain")
    problem = directory / reader.text(planning.get("problem", "problem.pddl"), "planning.problem")
    for key, p in (("planning.domain", domain), ("planning.problem", problem)):
        if not p.is_file():
            raise ConfigError(f"file not found: {p}", path, key)
        if p.stat().st_size > MAX_SCENARIO_BYTES:
            raise ConfigError(
                f"{p} is {p.stat().st_size} bytes; the limit is {MAX_SCENARIO_BYTES}", path, key
            )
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


def _read_yaml(path: Path) -> Any:
    """The parsed YAML of a scenario file, refusing huge, non-UTF-8 or pathological text."""
    size = path.stat().st_size
    if size > MAX_SCENARIO_BYTES:
        raise ConfigError(f"file is {size} bytes; the limit is {MAX_SCENARIO_BYTES} bytes", path)
    data = path.read_bytes()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data[: exc.start].count(b"\n") + 1
        raise InputError(
            f"not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start}); save the "
            "file as UTF-8",
            path,
            line,
        ) from exc
    try:
        # libyaml's safe loader when PyYAML has it: the same documents, ~7x faster to parse.
        return yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    except yaml.YAMLError as exc:
        detail = " ".join(str(exc).split())
        raise ConfigError(f"not valid YAML: {detail}", path) from exc
    except RecursionError as exc:
        raise ConfigError("not valid YAML: nested too deeply", path) from exc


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

    def known(self, spec: Mapping[str, Any], key: str, keys: tuple[str, ...]) -> None:
        """Refuse a key of ``spec`` (the mapping at ``key``) that is not one of ``keys``."""
        for k in spec:
            if k not in keys:
                where = f"{key}.{k}" if key else str(k)
                raise self.fail(where, f"unknown key; keys: {choices(keys)}")

    def text(self, value: Any, key: str) -> str:
        if not isinstance(value, str):
            raise self.fail(key, f"expected a string, got {value!r}")
        return value

    def number(self, value: Any, key: str, positive: bool = False) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.fail(key, f"expected a number, got {value!r}")
        if not math.isfinite(value):
            raise self.fail(key, f"expected a finite number, got {value!r}")
        if positive and value <= 0:
            raise self.fail(key, f"must be > 0, got {value!r}")
        return float(value)

    def count(self, value: Any, key: str, least: int = 0, most: int = 1_000_000) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or not least <= value <= most:
            what = "a non-negative integer" if least == 0 else f"an integer >= {least}"
            raise self.fail(key, f"expected {what} (at most {most}), got {value!r}")
        return value

    def vector(self, value: Any, key: str, n: int) -> tuple[float, ...]:
        if not isinstance(value, list | tuple) or len(value) != n:
            raise self.fail(key, f"expected a list of {n} numbers, got {value!r}")
        return tuple(self.number(v, f"{key}[{i}]") for i, v in enumerate(value))

    def region(self, value: Any, key: str, extra: tuple[str, ...] = ()) -> Region:
        spec = self.mapping(value, key)
        self.known(spec, key, ("center", "size", *extra))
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
        self.known(arena_spec, f"{key}.arena", ("size",))
        ax, ay = self.vector(arena_spec.get("size"), f"{key}.arena.size", 2)
        if min(ax, ay) <= 0:
            raise self.fail(f"{key}.arena.size", f"extents must be > 0, got {[ax, ay]}")
        half = np.array([ax, ay]) / 2
        field_region = self.region(spec.get("field"), f"{key}.field")
        areas: dict[str, Area] = {}
        for area_name, area_spec in self.mapping(spec.get("areas"), f"{key}.areas").items():
            akey = f"{key}.areas.{area_name}"
            region = self.region(area_spec, akey, ("capacity",))
            capacity = self.count(
                self.mapping(area_spec, akey).get("capacity"), f"{akey}.capacity", least=1
            )
            area = Area(region.center, region.size, str(area_name), capacity)
            why = slot_fit_error(area)
            if why is not None:
                raise self.fail(f"{akey}.capacity", why)
            areas[str(area_name)] = area
        if not areas:
            raise self.fail(f"{key}.areas", "at least one area is required")
        for rkey, region in [(f"{key}.field", field_region)] + [
            (f"{key}.areas.{n}", a) for n, a in areas.items()
        ]:
            if np.any(region.low < -half) or np.any(region.high > half):
                raise self.fail(rkey, f"lies outside the arena of size {[ax, ay]}")
        placed = [("field", field_region)] + [(n, a) for n, a in areas.items()]
        for i, (name_a, a) in enumerate(placed):
            for name_b, b in placed[:i]:
                if np.all(np.minimum(a.high, b.high) - np.maximum(a.low, b.low) > 1e-9):
                    where = f"{key}.areas.{name_a}"
                    raise self.fail(
                        where, f"overlaps {'the ' if name_b == 'field' else ''}{name_b}"
                    )
        bricks_spec = self.mapping(spec.get("bricks"), f"{key}.bricks")
        bricks = {
            str(c): self.count(n, f"{key}.bricks.{c}", most=100_000) for c, n in bricks_spec.items()
        }
        bad = set(bricks) - set(BRICK_COLORS)
        if bad:
            raise self.fail(
                f"{key}.bricks.{sorted(bad)[0]}",
                f"unknown colour; colours: {choices(BRICK_COLORS)}",
            )
        tags = []
        tags_raw = spec.get("tags", []) or []
        if not isinstance(tags_raw, list):
            raise self.fail(f"{key}.tags", f"expected a list, got {type(tags_raw).__name__}")
        for i, tag in enumerate(tags_raw):
            tkey = f"{key}.tags[{i}]"
            t = self.mapping(tag, tkey)
            self.known(t, tkey, ("id", "position", "facing", "size"))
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
            self.known(s, f"{key}.sensor", ("position", "range"))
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
            robots=self.count(spec.get("robots", 4), f"{key}.robots", least=1, most=4096),
            tags=tuple(tags),
            sensor=sensor,
        )
