"""Draw a flat world's state to a PNG with PIL: a header (tick, robots, bricks laid), the arena
with its field, labelled target areas, bricks by colour, robots (with heading) and the bricks
they carry, the external sensor's range and a scale bar; below it the rows panel (every slot
of every area, large enough to see) and a legend.

Uses PIL's built-in font only (nothing is downloaded).
"""

from __future__ import annotations

import math
from pathlib import Path

from PIL import Image, ImageDraw

from pgswarm.flat.world import FlatWorld
from pgswarm.picture import (
    BRICK_RGB,
    OUTLINE,
    Row,
    area_groups,
    draw_label,
    draw_scale_bar,
    fill_slots,
    frame,
    group_name,
    nice_length,
)

__all__ = ["BRICK_RGB", "draw_world", "rows_of"]


def rows_of(world: FlatWorld) -> list[Row]:
    """Every area of the layout, in layout order, with the colour in each slot."""
    inside: dict[str, list[tuple[str, float, float]]] = {a: [] for a in world.layout.area_order}
    for colour, x, y, where in world.bricks():
        if where in inside:
            inside[where].append((colour, x, y))
    return [
        Row(name, fill_slots(world.layout.areas[name].slots(), inside[name]))
        for name in world.layout.area_order
    ]


def draw_world(
    world: FlatWorld, path: str | Path, px_per_m: float | None = None, title: str | None = None
) -> Path:
    """Draw the world's current state to ``path`` (PNG); returns the path.

    px_per_m: scale of the map [px/m] (None: the arena's longer side spans 800 px); title: the
    header's first line (None: the layout's name).
    """
    layout = world.layout
    ax, ay = layout.arena
    if px_per_m is None:
        px_per_m = 800.0 / max(ax, ay)
    margin = 20
    w = round(ax * px_per_m) + 2 * margin
    h = round(ay * px_per_m) + 2 * margin
    img = Image.new("RGB", (w, h), (255, 255, 255))
    d = ImageDraw.Draw(img)

    def to_px(x: float, y: float) -> tuple[float, float]:
        return (margin + (x + ax / 2) * px_per_m, margin + (ay / 2 - y) * px_per_m)

    def box(lo: tuple[float, float], hi: tuple[float, float]) -> tuple[float, float, float, float]:
        x0, y0 = to_px(lo[0], hi[1])
        x1, y1 = to_px(hi[0], lo[1])
        return (x0, y0, x1, y1)

    d.rectangle(
        box((-ax / 2, -ay / 2), (ax / 2, ay / 2)), fill=(245, 242, 235), outline=(0, 0, 0), width=2
    )
    f = layout.field
    field_box = box(tuple(f.low), tuple(f.high))
    d.rectangle(field_box, fill=(228, 236, 222), outline=(150, 170, 140))
    area_boxes = {n: box(tuple(a.low), tuple(a.high)) for n, a in layout.areas.items()}
    for rect in area_boxes.values():
        d.rectangle(rect, fill=(225, 225, 240), outline=(120, 120, 160))
    sensor = layout.sensor
    if sensor is not None:
        sx, sy = to_px(*sensor.position)
        r = sensor.range * px_per_m
        d.ellipse([sx - r, sy - r, sx + r, sy + r], outline=(120, 120, 200), width=2)
        d.rectangle([sx - 5, sy - 5, sx + 5, sy + 5], fill=(60, 60, 160))
    brick_px = max(2.5, 0.03 * px_per_m)
    for colour, x, y, where in world.bricks():
        if where == "held":
            continue
        cx, cy = to_px(x, y)
        d.rectangle(
            [cx - brick_px, cy - brick_px, cx + brick_px, cy + brick_px],
            fill=BRICK_RGB[colour],
            outline=OUTLINE if where != "floor" or colour == "white" else None,
        )
    rad = world.config.radius * px_per_m
    for agent_id in world.robot_ids:
        x, y, heading = world.pose_of(agent_id)
        cx, cy = to_px(x, y)
        d.ellipse([cx - rad, cy - rad, cx + rad, cy + rad], fill=(70, 110, 170), outline=(0, 0, 0))
        hx, hy = to_px(
            x + world.config.radius * math.cos(heading), y + world.config.radius * math.sin(heading)
        )
        d.line([cx, cy, hx, hy], fill=(255, 255, 255), width=2)
        held = world.held_colour(agent_id)
        if held is not None:
            b = 1.5 * brick_px
            d.rectangle([cx - b, cy - b, cx + b, cy + b], fill=BRICK_RGB[held], outline=OUTLINE)
    # Labels last, so that nothing hides them.
    draw_label(d, (field_box[0] + 6, field_box[1] + 6), "field (bricks start here)")
    for names in area_groups(area_boxes, gap=18):
        x0 = min(area_boxes[n][0] for n in names)
        x1 = max(area_boxes[n][2] for n in names)
        ymid = (min(area_boxes[n][1] for n in names) + max(area_boxes[n][3] for n in names)) / 2
        text = group_name(names)
        if x0 > 0.3 * w:
            draw_label(d, (x0 - 8, ymid), text, anchor="rm")
        else:
            draw_label(d, (x1 + 8, ymid), text, anchor="lm")
    if sensor is not None:
        sx, sy = to_px(*sensor.position)
        draw_label(d, (sx + 10, sy), f"sensor (range {sensor.range:g} m)", anchor="lm")
    bar = nice_length(ax / 5)
    bx, by = to_px(-ax / 2 + 0.03 * ax, -ay / 2 + 0.04 * ay)
    draw_scale_bar(d, (bx, by), (bx + bar * px_per_m, by), bar)

    rows = rows_of(world)
    laid = sum(r.laid for r in rows)
    total = sum(len(r.slots) for r in rows)
    subtitle = (
        f"tick {world.tick} ({world.tick * world.dt:.0f} s simulated)  |  "
        f"{len(world.robot_ids)} robots  |  bricks laid {laid}/{total}  |  "
        f"deliveries {len(world.deliveries)}  |  layout {layout.name}"
    )
    legend = [(c, f"{c} brick") for c in BRICK_RGB]
    legend += [("empty", "empty slot"), ("robot", "robot (line: heading)")]
    legend += [("carrying", "robot carrying a brick")]
    if sensor is not None:
        legend.append(("sensor", "external sensor and its radio range"))
    picture = frame(img, title or f"Flat world, layout {layout.name}", subtitle, rows, legend)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    picture.save(out)
    return out
