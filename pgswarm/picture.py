"""The parts a person reads on every world picture, drawn with PIL: a header, the rows panel
(each area's slots as cells, large enough to see), a legend, a scale bar and labels.

The flat world's drawing (:mod:`pgswarm.flat.render`) and the twin's overview
(``pgswarm.commands._twin_picture``) put their own map in the middle of :func:`frame`. Fonts are
PIL's built-in ones (nothing is downloaded).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import cache

import numpy as np
from PIL import Image, ImageDraw, ImageFont

__all__ = [
    "BRICK_RGB",
    "Row",
    "area_groups",
    "draw_label",
    "draw_scale_bar",
    "fill_slots",
    "font",
    "frame",
    "group_name",
    "nice_length",
]

BRICK_RGB = {
    "red": (214, 40, 40),
    "yellow": (240, 200, 30),
    "green": (40, 160, 60),
    "white": (250, 250, 250),
}
"""Drawing colour of each brick colour (RGB); white bricks get a dark outline."""
OUTLINE = (40, 40, 40)
EMPTY_SLOT = (236, 236, 236)
TEXT = (20, 20, 20)
MUTED = (90, 90, 90)

Font = ImageFont.FreeTypeFont | ImageFont.ImageFont


@cache
def font(size: int) -> Font:
    """PIL's built-in font at ``size`` [px] (the scalable one in Pillow >= 10.1 with FreeType;
    else the small bitmap font)."""
    try:
        return ImageFont.load_default(size=size)
    except (TypeError, ImportError, OSError):  # old Pillow or no FreeType
        return ImageFont.load_default()


@dataclass(frozen=True)
class Row:
    """One target area as the rows panel shows it.

    name: the area's name; slots: colour of the brick in each slot, in slot order (None: empty).
    """

    name: str
    slots: tuple[str | None, ...]

    @property
    def laid(self) -> int:
        """Bricks in the slots."""
        return sum(s is not None for s in self.slots)


def fill_slots(
    slots: np.ndarray, bricks: Sequence[tuple[str, float, float]]
) -> tuple[str | None, ...]:
    """Which brick sits in which slot: each brick goes to the nearest free slot.

    slots: (K, 2) slot centres [m]; bricks: (colour, x [m], y [m]) of the bricks in the area.
    """
    out: list[str | None] = [None] * len(slots)
    if not len(slots):
        return tuple(out)
    for colour, x, y in bricks:
        order = np.argsort(np.hypot(slots[:, 0] - x, slots[:, 1] - y))
        for k in order.tolist():
            if out[k] is None:
                out[k] = colour
                break
    return tuple(out)


def area_groups(boxes: dict[str, tuple[float, float, float, float]], gap: float) -> list[list[str]]:
    """Names of areas whose boxes (x0, y0, x1, y1) [px] lie within ``gap`` [px] of each other
    (rows stacked closer than a label), each group in the given order."""
    groups: list[list[str]] = []
    for name, (x0, y0, x1, y1) in boxes.items():
        for group in groups:
            if any(
                x0 - gap <= boxes[o][2]
                and boxes[o][0] <= x1 + gap
                and y0 - gap <= boxes[o][3]
                and boxes[o][1] <= y1 + gap
                for o in group
            ):
                group.append(name)
                break
        else:
            groups.append([name])
    return groups


def group_name(names: list[str]) -> str:
    """'area1' or 'area1-area4 (4 rows)'."""
    return names[0] if len(names) == 1 else f"{names[0]}-{names[-1]} ({len(names)} rows)"


def nice_length(max_m: float) -> float:
    """The longest of 1, 2, 5 x 10^k metres not above ``max_m`` (for a scale bar)."""
    best = 0.01
    for exp in range(-2, 4):
        for m in (1.0, 2.0, 5.0):
            if m * 10.0**exp <= max_m:
                best = m * 10.0**exp
    return best


def _metres(m: float) -> str:
    return f"{m * 100:.0f} cm" if m < 1 else f"{m:g} m"


def draw_scale_bar(
    d: ImageDraw.ImageDraw, start: tuple[float, float], end: tuple[float, float], metres: float
) -> None:
    """A scale bar from ``start`` to ``end`` [px] labelled with its length ``metres`` [m]."""
    (x0, y0), (x1, y1) = start, end
    d.line([x0, y0, x1, y1], fill=(0, 0, 0), width=3)
    for x, y in (start, end):
        d.line([x, y - 5, x, y + 5], fill=(0, 0, 0), width=2)
    draw_label(d, (max(x0, x1) + 10, (y0 + y1) / 2), _metres(metres), anchor="lm", size=14)


def draw_label(
    d: ImageDraw.ImageDraw,
    xy: tuple[float, float],
    text: str,
    anchor: str = "la",
    size: int = 14,
    fill: tuple[int, int, int] = TEXT,
) -> tuple[float, float, float, float]:
    """Text on a white box at ``xy`` [px] (PIL anchor); returns the box (x0, y0, x1, y1)."""
    f = font(size)
    box = d.textbbox(xy, text, font=f, anchor=anchor)
    pad = 3
    rect = (box[0] - pad, box[1] - pad, box[2] + pad, box[3] + pad)
    d.rectangle(rect, fill=(255, 255, 255), outline=(170, 170, 170))
    d.text(xy, text, fill=fill, font=f, anchor=anchor)
    return rect


def _swatch(d: ImageDraw.ImageDraw, x: float, y: float, kind: str, size: float = 14) -> None:
    if kind in BRICK_RGB:
        d.rectangle([x, y, x + size, y + size], fill=BRICK_RGB[kind], outline=OUTLINE)
    elif kind == "empty":
        d.rectangle([x, y, x + size, y + size], fill=EMPTY_SLOT, outline=(150, 150, 150))
    elif kind == "robot":
        d.ellipse([x, y, x + size, y + size], fill=(70, 110, 170), outline=(0, 0, 0))
    elif kind == "carrying":
        d.ellipse([x, y, x + size, y + size], fill=(70, 110, 170), outline=(0, 0, 0))
        b = size / 4
        c = size / 2
        d.rectangle([x + c - b, y + c - b, x + c + b, y + c + b], fill=BRICK_RGB["red"])
    elif kind == "sensor":
        d.rectangle([x + 3, y + 3, x + size - 3, y + size - 3], fill=(60, 60, 160))
        d.ellipse([x, y, x + size, y + size], outline=(120, 120, 200), width=2)


def _legend_height(items: Sequence[tuple[str, str]], width: int) -> int:
    return 0 if not items else 28 * len(_legend_lines(items, width)) + 6


def _legend_lines(items: Sequence[tuple[str, str]], width: int) -> list[list[tuple[str, str]]]:
    f = font(14)
    lines: list[list[tuple[str, str]]] = [[]]
    x = 10.0
    for kind, text in items:
        w = 22 + f.getlength(text) + 18
        if x + w > width - 10 and lines[-1]:
            lines.append([])
            x = 10.0
        lines[-1].append((kind, text))
        x += w
    return lines


def _draw_legend(
    d: ImageDraw.ImageDraw, top: int, width: int, items: Sequence[tuple[str, str]]
) -> None:
    f = font(14)
    for i, line in enumerate(_legend_lines(items, width)):
        x = 10.0
        y = top + 6 + 28 * i
        for kind, text in line:
            _swatch(d, x, y + 2, kind)
            d.text((x + 20, y + 1), text, fill=TEXT, font=f)
            x += 22 + f.getlength(text) + 18


def _rows_height(rows: Sequence[Row]) -> int:
    return 0 if not rows else 30 + 26 * len(rows) + 4


def _draw_rows(d: ImageDraw.ImageDraw, top: int, width: int, rows: Sequence[Row]) -> None:
    title = font(15)
    f = font(14)
    d.text(
        (10, top + 6), "Rows (the goal): one cell per slot, in slot order", fill=TEXT, font=title
    )
    label_w = 12 + max(f.getlength(r.name) for r in rows)
    count_w = 10 + max(f.getlength(_count(r)) for r in rows)
    cells = max(len(r.slots) for r in rows)
    cell = max(3.0, min(28.0, (width - 20 - label_w - count_w) / max(1, cells)))
    for i, row in enumerate(rows):
        y = top + 30 + 26 * i
        d.text((10, y + 3), row.name, fill=TEXT, font=f)
        x = 10 + label_w
        for colour in row.slots:
            fill = EMPTY_SLOT if colour is None else BRICK_RGB.get(colour, (128, 128, 128))
            edge = (150, 150, 150) if colour is None else OUTLINE
            d.rectangle([x, y, x + cell - 1, y + 20], fill=fill, outline=edge)
            x += cell
        d.text((x + 8, y + 3), _count(row), fill=TEXT, font=f)


def _count(row: Row) -> str:
    colours: dict[str, int] = {}
    for c in row.slots:
        if c is not None:
            colours[c] = colours.get(c, 0) + 1
    by = ", ".join(f"{c} {n}" for c, n in colours.items())
    return f"{row.laid}/{len(row.slots)}" + (f" ({by})" if by else "")


def frame(
    picture: Image.Image,
    title: str,
    subtitle: str,
    rows: Sequence[Row],
    legend: Sequence[tuple[str, str]],
) -> Image.Image:
    """``picture`` with a header (``title`` and ``subtitle``) above it and the rows panel and
    the legend below it (legend items: (kind, text) with kind a brick colour, 'empty',
    'robot', 'carrying' or 'sensor')."""
    width = max(picture.width, 720)
    head = 62
    rows_h = _rows_height(rows)
    legend_h = _legend_height(legend, width)
    out = Image.new("RGB", (width, head + picture.height + rows_h + legend_h), (255, 255, 255))
    d = ImageDraw.Draw(out)
    d.rectangle([0, 0, width, head - 4], fill=(238, 241, 246))
    d.text((10, 6), title, fill=TEXT, font=font(22))
    d.text((10, 36), subtitle, fill=MUTED, font=font(16))
    out.paste(picture, ((width - picture.width) // 2, head))
    y = head + picture.height
    if rows:
        _draw_rows(d, y, width, rows)
        y += rows_h
    if legend:
        d.line([0, y, width, y], fill=(210, 210, 210))
        _draw_legend(d, y, width, legend)
    return out
