"""Draw a flat world's state to a PNG with PIL: arena, field, area rows and slots, bricks by
colour, robots (with heading) and the bricks they carry, the external sensor's range.

Uses PIL's built-in bitmap font only (nothing is downloaded).
"""

from __future__ import annotations

import math
from pathlib import Path

from PIL import Image, ImageDraw, ImageFont

from pgswarm.flat.world import FlatWorld

__all__ = ["BRICK_RGB", "draw_world"]

BRICK_RGB = {
    "red": (214, 40, 40),
    "yellow": (240, 200, 30),
    "green": (40, 160, 60),
    "white": (90, 90, 90),  # dark grey, as in the paper's simulation figures
}
"""Drawing colour of each brick colour (RGB)."""


def draw_world(world: FlatWorld, path: str | Path, px_per_m: float | None = None) -> Path:
    """Draw the world's current state to ``path`` (PNG); returns the path.

    px_per_m: scale [px/m] (None: the arena's longer side spans 800 px); the image is the arena
    plus a 20 px margin and a caption line.
    """
    ax, ay = world.layout.arena
    if px_per_m is None:
        px_per_m = 800.0 / max(ax, ay)
    margin = 20
    caption = 16
    w = round(ax * px_per_m) + 2 * margin
    h = round(ay * px_per_m) + 2 * margin + caption
    img = Image.new("RGB", (w, h), (255, 255, 255))
    d = ImageDraw.Draw(img)

    def to_px(x: float, y: float) -> tuple[float, float]:
        return (margin + (x + ax / 2) * px_per_m, margin + caption + (ay / 2 - y) * px_per_m)

    def rect(lo: tuple[float, float], hi: tuple[float, float], **kw: object) -> None:
        x0, y0 = to_px(lo[0], hi[1])
        x1, y1 = to_px(hi[0], lo[1])
        d.rectangle([x0, y0, x1, y1], **kw)  # type: ignore[arg-type]

    rect((-ax / 2, -ay / 2), (ax / 2, ay / 2), fill=(245, 242, 235), outline=(0, 0, 0), width=2)
    f = world.layout.field
    rect(tuple(f.low), tuple(f.high), fill=(228, 236, 222), outline=(150, 170, 140))
    for area in world.layout.areas.values():
        rect(tuple(area.low), tuple(area.high), fill=(225, 225, 240), outline=(120, 120, 160))
    sensor = world.layout.sensor
    if sensor is not None:
        sx, sy = to_px(*sensor.position)
        r = sensor.range * px_per_m
        d.ellipse([sx - r, sy - r, sx + r, sy + r], outline=(120, 120, 200))
        d.rectangle([sx - 4, sy - 4, sx + 4, sy + 4], fill=(60, 60, 160))
    brick_px = max(2.0, 0.03 * px_per_m)
    for colour, x, y, where in world.bricks():
        if where == "held":
            continue
        cx, cy = to_px(x, y)
        d.rectangle(
            [cx - brick_px, cy - brick_px, cx + brick_px, cy + brick_px],
            fill=BRICK_RGB[colour],
            outline=(0, 0, 0) if where != "floor" else None,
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
            d.rectangle([cx - b, cy - b, cx + b, cy + b], fill=BRICK_RGB[held], outline=(0, 0, 0))
    font = ImageFont.load_default()
    text = (
        f"tick {world.tick}  robots {len(world.robot_ids)}  "
        f"deliveries {len(world.deliveries)}  layout {world.layout.name}"
    )
    d.text((margin, 2), text, fill=(0, 0, 0), font=font)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    img.save(out)
    return out
