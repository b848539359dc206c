"""The arena of a layout as a ``mujoco.MjSpec``: floor, walls, AprilTags, floor markings, cameras.

The fixed part (physics options, lights, materials, default classes) is MJCF in
``pgswarm/assets/models/arena/arena.xml``; this module adds what the
:class:`~pgswarm.scenario.Layout` decides.
World frame: the layout's (origin at the arena centre on the floor, +y toward the north wall).

Names in the spec: geoms ``floor``, ``wall_north``, ``wall_east``, ``wall_south``, ``wall_west``,
``tag_<id>`` (visual plane, texture and material ``tag_<id>`` too), ``field``, ``field_tape_<i>``,
``area_<name>``, ``sensor``; camera ``overview``. Walls stand outside the arena rectangle: their
inner faces lie on the layout's arena boundary, where the layout puts its tag centres.

Entry gate (``ArenaOptions.gate``, only for twins with robots that may join; None: no gate, the
arena exactly as without the option): the east wall has a gap (centre y, width) closed by a
gate, a wall-class box on a mocap body ``gate`` (geom ``gate``). The gate is kinematic: it opens
by sinking straight down into the floor and closes by rising (the world moves it a little every
control period, :data:`GATE_SPEED`), so it never pushes anything sideways. The east wall is then
two boxes, ``wall_east`` (south of the gap) and ``wall_east_north``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from pgswarm.assets import asset_dir
from pgswarm.errors import ConfigError
from pgswarm.scenario import Layout
from pgswarm.sim.tags import TAG_CELLS, tag_frame, tag_image

__all__ = [
    "ARENA_XML",
    "GATE_SPEED",
    "ArenaOptions",
    "arena_spec",
    "gate_clear_of_tags",
    "validate_layout",
]

ARENA_XML = asset_dir("models") / "arena" / "arena.xml"

_TAG_STANDOFF = 0.0005  # tag plane in front of the wall face [m], against z-fighting
_FILL_TOP = 0.0004  # top of the field / area fills above the floor [m]
_TAPE_TOP = 0.0008  # top of the field tape above the floor [m]
GATE_SPEED = 0.6
"""How fast the entry gate sinks or rises [m/s] (a 0.3 m wall opens in 0.5 s)."""


@dataclass(frozen=True)
class ArenaOptions:
    """How the arena is built.

    wall_thickness: [m]; tape_width: field outline tape [m]; area_gap: floor visible between
    neighbouring target rows [m]; tag_cell_px: texture pixels per tag cell; tag_quiet_cells:
    white border around the black square [cells]; overview_fovy: overview camera's vertical
    field of view [deg]; overview_elevation: its angle above the floor [deg].
    """

    wall_thickness: float = 0.02
    tape_width: float = 0.02
    area_gap: float = 0.006
    tag_cell_px: int = 8
    tag_quiet_cells: int = 1
    overview_fovy: float = 45.0
    overview_elevation: float = 60.0
    gate: tuple[float, float] | None = None
    """Entry gate in the east wall: (centre y [m], width [m]) of its gap; None: no gate."""


def validate_layout(layout: Layout, source: str | Path | None = None) -> None:
    """Check what the twin needs beyond the scenario loader's checks.

    Raises:
        ConfigError: a tag that is not on a wall face, does not fit the wall, or whose facing
            does not point into the arena; a wall_height that hides no tag.
    """
    ax, ay = layout.arena
    key = f"layouts.{layout.name}"
    walls = {
        (0.0, -1.0): ("north", 1, ay / 2, ax),
        (-1.0, 0.0): ("east", 0, ax / 2, ay),
        (0.0, 1.0): ("south", 1, -ay / 2, ax),
        (1.0, 0.0): ("west", 0, -ax / 2, ay),
    }
    for i, tag in enumerate(layout.tags):
        tkey = f"{key}.tags[{i}]"
        facing = (round(tag.facing[0], 9), round(tag.facing[1], 9))
        if facing not in walls:
            raise ConfigError(
                f"tag {tag.id}: facing {list(tag.facing)} is not the inward normal of a wall; "
                "choices: [0, -1] (north wall), [-1, 0] (east), [0, 1] (south), [1, 0] (west)",
                source,
                f"{tkey}.facing",
            )
        wall, axis, plane, length = walls[facing]
        if abs(tag.position[axis] - plane) > 1e-3:
            raise ConfigError(
                f"tag {tag.id} faces from the {wall} wall but lies at "
                f"{'xy'[axis]} = {tag.position[axis]}; the wall face is at {plane}",
                source,
                f"{tkey}.position",
            )
        along = tag.position[1 - axis]
        outer = tag.size * (TAG_CELLS + 2) / TAG_CELLS / 2
        if abs(along) + outer > length / 2:
            raise ConfigError(
                f"tag {tag.id} (printed half-width {outer:.3f} m) runs past the end of the "
                f"{wall} wall (half-length {length / 2} m)",
                source,
                f"{tkey}.position",
            )
        if tag.position[2] - outer < 0 or tag.position[2] + outer > layout.wall_height:
            raise ConfigError(
                f"tag {tag.id} spans z {tag.position[2] - outer:.3f}..{tag.position[2] + outer:.3f}"
                f" m, outside the wall (0..{layout.wall_height} m)",
                source,
                f"{tkey}.position",
            )


def _quat(rotation: np.ndarray) -> np.ndarray:
    """(4,) quaternion (w, x, y, z) of a rotation matrix (3, 3) given by its columns."""
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rotation, dtype=float).reshape(9))
    return quat


def _add_tags(spec: mujoco.MjSpec, layout: Layout, options: ArenaOptions) -> None:
    for tag in layout.tags:
        image = tag_image(tag.id, options.tag_cell_px, options.tag_quiet_cells)
        size = image.shape[0]
        name = f"tag_{tag.id}"
        texture = spec.add_texture(
            name=name, type=mujoco.mjtTexture.mjTEXTURE_2D, width=size, height=size, nchannel=3
        )
        # Row 0 of the texture maps to the plane's +y edge (the tag's top): the upright image.
        texture.data = np.repeat(image[:, :, None], 3, axis=2).tobytes()
        material = spec.add_material(name=name, texrepeat=[1, 1], specular=0, shininess=0)
        material.textures[mujoco.mjtTextureRole.mjTEXROLE_RGB] = name
        rotation, origin = tag_frame(tag)
        half = tag.size * (TAG_CELLS + 2 * options.tag_quiet_cells) / TAG_CELLS / 2
        spec.worldbody.add_geom(
            name=name,
            default=spec.find_default("tag"),
            type=mujoco.mjtGeom.mjGEOM_PLANE,
            size=[half, half, 0.01],
            pos=origin + rotation[:, 2] * _TAG_STANDOFF,
            quat=_quat(rotation),
            material=name,
        )


def _add_walls(spec: mujoco.MjSpec, layout: Layout, options: ArenaOptions) -> None:
    ax, ay = layout.arena
    t, h = options.wall_thickness, layout.wall_height
    wall = spec.find_default("wall")
    boxes = {
        "north": ([0, ay / 2 + t / 2, h / 2], [ax / 2 + t, t / 2, h / 2]),
        "east": ([ax / 2 + t / 2, 0, h / 2], [t / 2, ay / 2, h / 2]),
        "south": ([0, -ay / 2 - t / 2, h / 2], [ax / 2 + t, t / 2, h / 2]),
        "west": ([-ax / 2 - t / 2, 0, h / 2], [t / 2, ay / 2, h / 2]),
    }
    if options.gate is not None:
        gy, gw = options.gate
        south, north = -ay / 2, ay / 2
        lo, hi = gy - gw / 2, gy + gw / 2
        if not south < lo < hi < north:
            raise ConfigError(
                f"entry gate y {lo:.3f}..{hi:.3f} m does not fit the east wall "
                f"({south:.3f}..{north:.3f} m)",
                key="gate",
            )
        x = ax / 2 + t / 2
        del boxes["east"]
        boxes["east"] = ([x, (south + lo) / 2, h / 2], [t / 2, (lo - south) / 2, h / 2])
        boxes["east_north"] = ([x, (hi + north) / 2, h / 2], [t / 2, (north - hi) / 2, h / 2])
        body = spec.worldbody.add_body(name="gate", mocap=True, pos=[x, gy, h / 2])
        body.add_geom(
            name="gate",
            default=wall,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=[t / 2, gw / 2 - 0.001, h / 2],
            rgba=[0.75, 0.62, 0.30, 1],
        )
    for side, (pos, half) in boxes.items():
        spec.worldbody.add_geom(
            name=f"wall_{side}", default=wall, type=mujoco.mjtGeom.mjGEOM_BOX, pos=pos, size=half
        )


def gate_clear_of_tags(layout: Layout, gate: tuple[float, float]) -> str | None:
    """None if no tag of ``layout`` on the east wall overlaps the gate's gap ``gate`` (centre
    y, width [m]); else which tag does."""
    lo, hi = gate[0] - gate[1] / 2, gate[0] + gate[1] / 2
    for tag in layout.tags:
        if round(tag.facing[0], 9) != -1.0:
            continue
        outer = tag.size * (TAG_CELLS + 2) / TAG_CELLS / 2
        if tag.position[1] + outer > lo and tag.position[1] - outer < hi:
            return f"tag {tag.id} (y {tag.position[1]:g} m, half-width {outer:.3f} m)"
    return None


def _add_markings(spec: mujoco.MjSpec, layout: Layout, options: ArenaOptions) -> None:
    marking = spec.find_default("marking")
    box = mujoco.mjtGeom.mjGEOM_BOX

    def patch(name: str, center: np.ndarray, half_xy: np.ndarray, top: float, mat: str) -> None:
        spec.worldbody.add_geom(
            name=name,
            default=marking,
            type=box,
            pos=[center[0], center[1], top / 2],
            size=[half_xy[0], half_xy[1], top / 2],
            material=mat,
        )

    center = np.asarray(layout.field.center, dtype=float)
    half = np.asarray(layout.field.size, dtype=float) / 2
    patch("field", center, half, _FILL_TOP, "field")
    w = options.tape_width
    along_x, along_y = np.array([half[0] - w / 2, 0.0]), np.array([0.0, half[1] - w / 2])
    tapes = [
        (center + along_y, [half[0], w / 2]),
        (center + along_x, [w / 2, half[1]]),
        (center - along_y, [half[0], w / 2]),
        (center - along_x, [w / 2, half[1]]),
    ]
    for i, (c, hxy) in enumerate(tapes):
        patch(f"field_tape_{i}", c, np.asarray(hxy), _TAPE_TOP, "field_tape")
    for name in layout.area_order:
        area = layout.areas[name]
        ahalf = np.maximum(np.asarray(area.size) / 2 - options.area_gap / 2, 1e-3)
        patch(f"area_{name}", np.asarray(area.center), ahalf, _FILL_TOP, "area")
    if layout.sensor is not None:
        spec.worldbody.add_geom(
            name="sensor",
            default=marking,
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            pos=[layout.sensor.position[0], layout.sensor.position[1], _TAPE_TOP / 2],
            size=[0.03, _TAPE_TOP / 2, 0],
            rgba=[0.9, 0.5, 0.1, 1],
        )


def _add_overview(spec: mujoco.MjSpec, layout: Layout, options: ArenaOptions) -> None:
    ax, ay = layout.arena
    el = math.radians(options.overview_elevation)
    half_v = math.radians(options.overview_fovy) / 2
    aspect = 4 / 3
    half_h = math.atan(math.tan(half_v) * aspect)
    # Distance at which the arena's width and depth (foreshortened) both fit, with a margin.
    dist = 1.1 * max(ax / 2 / math.tan(half_h), ay / 2 * math.sin(el) / math.tan(half_v)) + ay / 2
    view_dir = np.array([0.0, -math.cos(el), math.sin(el)])  # target -> camera
    x_axis = np.array([1.0, 0.0, 0.0])
    y_axis = np.cross(view_dir, x_axis)
    spec.worldbody.add_camera(
        name="overview",
        pos=view_dir * dist,
        quat=_quat(np.stack([x_axis, y_axis, view_dir], axis=1)),
        fovy=options.overview_fovy,
    )


def arena_spec(layout: Layout, options: ArenaOptions | None = None) -> mujoco.MjSpec:
    """A new spec holding the arena of ``layout`` (no robots, no bricks).

    Raises:
        ConfigError: the layout does not fit the twin (see :func:`validate_layout`).
    """
    options = options or ArenaOptions()
    validate_layout(layout)
    spec = mujoco.MjSpec.from_file(str(ARENA_XML))
    spec.modelname = f"arena_{layout.name}"
    _add_walls(spec, layout, options)
    _add_tags(spec, layout, options)
    _add_markings(spec, layout, options)
    _add_overview(spec, layout, options)
    return spec
