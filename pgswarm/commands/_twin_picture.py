"""The twin's picture for ``run --world twin --png`` and ``view``: the overview camera with labels
(field, rows, robots, sensor, a scale bar on the floor), a close-up of each group of rows from a
free camera, and the same header, rows panel and legend as the flat world's drawing
(:mod:`pgswarm.picture`).

Labels are placed by projecting world points through the GL camera MuJoCo rendered with.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image, ImageDraw

from pgswarm.picture import (
    BRICK_RGB,
    Row,
    area_groups,
    draw_label,
    draw_scale_bar,
    fill_slots,
    font,
    frame,
    group_name,
    nice_length,
)

__all__ = ["rows_of_scene", "twin_picture"]

RESTING_Z = 0.03
"""A brick whose centre is below this height [m] rests on the floor (as the twin's sensor)."""
AREA_GROW = 0.002
"""Areas count bricks whose centre lies within this distance [m] outside them (as the sensor)."""

Projector = Callable[[np.ndarray], np.ndarray]


def rows_of_scene(scene: Any) -> list[Row]:
    """Every area of the scene's layout, in layout order, with the colour of the resting brick
    nearest each slot (a brick counts for the first area whose rectangle holds its centre)."""
    layout = scene.layout
    inside: dict[str, list[tuple[str, float, float]]] = {a: [] for a in layout.area_order}
    for name, brick in scene.bricks.items():
        x, y, z = (float(v) for v in scene.brick_pose(name)[:3])
        if z > RESTING_Z:
            continue
        for area_name in layout.area_order:
            area = layout.areas[area_name]
            lo, hi = area.low - AREA_GROW, area.high + AREA_GROW
            if lo[0] <= x <= hi[0] and lo[1] <= y <= hi[1]:
                inside[area_name].append((brick.color, x, y))
                break
    return [Row(a, fill_slots(layout.areas[a].slots(), inside[a])) for a in layout.area_order]


def _projector(renderer: Any, width: int, height: int) -> Projector:
    """World points (N, 3) [m] -> pixels (N, 2) through the camera of the last rendered scene
    (NaN behind the camera)."""
    cam = renderer.scene.camera[0]
    pos = np.array(cam.pos, dtype=float)
    forward = np.array(cam.forward, dtype=float)
    up = np.array(cam.up, dtype=float)
    right = np.cross(forward, up)
    near, top, bottom = float(cam.frustum_near), float(cam.frustum_top), float(cam.frustum_bottom)
    f = height * near / (top - bottom)
    cy = height * top / (top - bottom)

    def project(points: np.ndarray) -> np.ndarray:
        rel = np.asarray(points, dtype=float).reshape(-1, 3) - pos
        depth = rel @ forward
        with np.errstate(divide="ignore", invalid="ignore"):
            u = width / 2 + f * (rel @ right) / depth
            v = cy - f * (rel @ up) / depth
        out = np.stack([u, v], axis=1)
        out[depth <= 0] = np.nan
        return out

    return project


def _area_boxes(layout: Any, project: Projector) -> dict[str, tuple[float, float, float, float]]:
    boxes = {}
    for name in layout.area_order:
        a = layout.areas[name]
        (x0, y0), (x1, y1) = a.low, a.high
        px = project(np.array([[x0, y0, 0], [x1, y0, 0], [x0, y1, 0], [x1, y1, 0]]))
        boxes[name] = (*px.min(axis=0).tolist(), *px.max(axis=0).tolist())
    return boxes


def _label_groups(
    d: ImageDraw.ImageDraw,
    boxes: dict[str, tuple[float, float, float, float]],
    rows: dict[str, Row],
    width: int,
    gap: float = 14,
) -> None:
    for names in area_groups(boxes, gap=gap):
        x0 = min(boxes[n][0] for n in names)
        x1 = max(boxes[n][2] for n in names)
        if len(names) == 1:
            row = rows[names[0]]
            text = f"{names[0]} {row.laid}/{len(row.slots)}"
        else:
            text = group_name(names)
        ymid = (min(boxes[n][1] for n in names) + max(boxes[n][3] for n in names)) / 2
        room = font(14).getlength(text) + 16
        if x0 - room >= 0:
            draw_label(d, (x0 - 8, ymid), text, anchor="rm")
        elif x1 + room <= width:
            draw_label(d, (x1 + 8, ymid), text, anchor="lm")
        else:  # the rows fill the image: on the row, at its left end
            draw_label(d, (max(x0, 0) + 8, ymid), text, anchor="lm")


def _overview(renderer: Any, scene: Any, rows: dict[str, Row], w: int, h: int) -> Image.Image:
    import mujoco

    renderer.update_scene(
        scene.data, mujoco.mj_name2id(scene.model, mujoco.mjtObj.mjOBJ_CAMERA, "overview")
    )
    img = Image.fromarray(renderer.render().copy())
    project = _projector(renderer, w, h)
    d = ImageDraw.Draw(img)
    layout = scene.layout
    f = layout.field
    corner = project(np.array([[f.low[0], f.high[1], 0.0]]))[0]
    if np.isfinite(corner).all():
        draw_label(d, (corner[0] + 6, corner[1] + 6), "field (bricks start here)")
    _label_groups(d, _area_boxes(layout, project), rows, w)
    if layout.sensor is not None:
        sx, sy = project(np.array([[*layout.sensor.position, 0.0]]))[0]
        if np.isfinite([sx, sy]).all():
            draw_label(d, (sx + 10, sy), "sensor", anchor="lm")
    for name in scene.robots:
        x, y = (float(v) for v in scene.robot_pose(name)[:2])
        u, v = project(np.array([[x, y, 0.45]]))[0]
        if np.isfinite([u, v]).all():
            draw_label(d, (u, v), name, anchor="md", size=16)
    bar = nice_length(float(f.size[0]) / 3)
    ends = project(np.array([[f.low[0], f.low[1], 0.0], [f.low[0] + bar, f.low[1], 0.0]]))
    if np.isfinite(ends).all():
        draw_scale_bar(d, tuple(ends[0]), tuple(ends[1]), bar)
        draw_label(d, (ends[0][0], ends[0][1] + 12), "on the floor at the field's edge", size=12)
    return img


def _clusters(layout: Any, gap: float) -> list[list[str]]:
    boxes = {}
    for name in layout.area_order:
        a = layout.areas[name]
        boxes[name] = (float(a.low[0]), float(a.low[1]), float(a.high[0]), float(a.high[1]))
    return area_groups(boxes, gap)


def _close_up(
    renderer: Any, scene: Any, names: list[str], rows: dict[str, Row], w: int, h: int
) -> Image.Image:
    """The rows ``names`` seen from the field side by a free camera."""
    import mujoco

    layout = scene.layout
    lo = np.min([layout.areas[n].low for n in names], axis=0)
    hi = np.max([layout.areas[n].high for n in names], axis=0)
    centre = (lo + hi) / 2
    span = max(float(hi[0] - lo[0]), float(hi[1] - lo[1])) + 0.15
    cam = mujoco.MjvCamera()
    cam.type = mujoco.mjtCamera.mjCAMERA_FREE
    cam.lookat[:] = [centre[0], centre[1], 0.02]
    cam.azimuth = 90.0 if centre[1] >= 0 else -90.0
    cam.elevation = -40.0
    half_v = math.radians(float(scene.model.vis.global_.fovy)) / 2
    half_h = math.atan(math.tan(half_v) * w / h)
    cam.distance = max(0.4, span / 2 / math.tan(half_h))
    renderer.update_scene(scene.data, cam)
    img = Image.fromarray(renderer.render().copy())
    d = ImageDraw.Draw(img)
    project = _projector(renderer, w, h)
    boxes = {n: b for n, b in _area_boxes(layout, project).items() if n in names}
    _label_groups(d, boxes, rows, w, gap=-1)
    draw_label(d, (8, 8), f"close-up: {group_name(names)}", size=14)
    return img


def twin_picture(
    scene: Any, path: str | Path, title: str | None = None, width: int = 960, height: int = 720
) -> Path:
    """Write the twin's picture of ``scene`` (a :class:`pgswarm.sim.scene.Scene`) to ``path``.

    width, height: the overview camera's image [px] (at most the model's offscreen buffer).
    """
    import mujoco

    rows = rows_of_scene(scene)
    by_name = {r.name: r for r in rows}
    groups = _clusters(scene.layout, gap=0.3)
    panel_w = width // max(1, len(groups))
    panel_h = min(320, height // 2)
    renderer = mujoco.Renderer(scene.model, height=height, width=width)
    try:
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
        renderer.scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = False
        overview = _overview(renderer, scene, by_name, width, height)
    finally:
        renderer.close()
    panels = []
    if groups:
        renderer = mujoco.Renderer(scene.model, height=panel_h, width=panel_w)
        try:
            renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = False
            for names in groups:
                panels.append(_close_up(renderer, scene, names, by_name, panel_w, panel_h))
        finally:
            renderer.close()
    picture = Image.new("RGB", (width, height + (panel_h if panels else 0)), (255, 255, 255))
    picture.paste(overview, (0, 0))
    for i, panel in enumerate(panels):
        picture.paste(panel, (i * panel_w, height))
    laid = sum(r.laid for r in rows)
    total = sum(len(r.slots) for r in rows)
    subtitle = (
        f"{scene.time:.0f} s simulated  |  {len(scene.robots)} robots  |  "
        f"bricks laid {laid}/{total}  |  layout {scene.layout.name}  |  overview camera"
        + (" + row close-ups" if panels else "")
    )
    legend = [(c, f"{c} brick") for c in BRICK_RGB] + [("empty", "empty slot")]
    out_img = frame(
        picture, title or f"MuJoCo twin, layout {scene.layout.name}", subtitle, rows, legend
    )
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out_img.save(out)
    return out
