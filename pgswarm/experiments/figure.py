"""A sweep's figure in the style of the paper's (Figures 6-11): per group a box plot of the
runs (or bars of a pooled value) with every sample as a dot and the paper's number as a red
marker, drawn with PIL and its built-in font (matplotlib is not a dependency; nothing is
downloaded).

Scalability in the twin has two panels, as the paper reports both: time to completion per
robot count, and the speedup over one robot beside the paper's 1.87x, 2.5x, 2.75x.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Sequence
from pathlib import Path

from PIL import Image, ImageDraw

from pgswarm.experiments.specs import ExperimentSpec
from pgswarm.experiments.summary import Group
from pgswarm.picture import font

__all__ = ["draw_figure", "nice_ticks"]

BOX = (120, 170, 230)
BOX_EDGE = (40, 80, 140)
DOT = (30, 30, 30)
PAPER = (210, 30, 30)
GRID = (225, 225, 225)
TEXT = (20, 20, 20)
MUTED = (110, 110, 110)


def nice_ticks(top: float, count: int = 5) -> list[float]:
    """Axis ticks 0, s, 2s, ... up to at least ``top`` with s a 1/2/2.5/5 x 10^k step."""
    if not top or top <= 0 or not math.isfinite(top):
        top = 1.0
    raw = top / count
    mag = 10 ** math.floor(math.log10(raw))
    step = next(m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw)
    n = math.ceil(top / step - 1e-9)
    return [round(i * step, 10) for i in range(n + 1)]


def _fmt(v: float) -> str:
    if abs(v) >= 1000:
        return f"{v:,.0f}"
    return f"{v:g}" if v == int(v) else f"{v:.2f}".rstrip("0").rstrip(".")


def _quartiles(values: Sequence[float]) -> tuple[float, float, float]:
    s = sorted(values)

    def q(p: float) -> float:
        k = (len(s) - 1) * p
        lo, hi = math.floor(k), math.ceil(k)
        return s[lo] + (s[hi] - s[lo]) * (k - lo)

    return q(0.25), q(0.5), q(0.75)


def _panel(
    img: Image.Image,
    box: tuple[int, int, int, int],
    title: str,
    x_label: str,
    y_label: str,
    labels: Sequence[str],
    samples: Sequence[Sequence[float]],
    paper: Sequence[float | None],
    bars: Sequence[float | None] | None = None,
    notes: Sequence[str] = (),
    empty: str = "none completed",
) -> None:
    """One chart in ``box`` (x0, y0, x1, y1) [px]: boxes of ``samples`` (or ``bars`` with the
    samples as dots) per label, the paper's numbers as red diamonds."""
    d = ImageDraw.Draw(img)
    x0, y0, x1, y1 = box
    left, right, top, bottom = x0 + 78, x1 - 12, y0 + 34, y1 - 62
    d.text(((x0 + x1) / 2, y0 + 4), title, fill=TEXT, font=font(17), anchor="ma")
    values = [v for s in samples for v in s]
    values += [v for v in paper if v is not None]
    values += [v for v in (bars or ()) if v is not None]
    ticks = nice_ticks(max(values, default=1.0) * 1.08)
    y_top = ticks[-1]

    def y_of(v: float) -> float:
        return bottom - (bottom - top) * v / y_top

    for t in ticks:
        y = y_of(t)
        d.line([left, y, right, y], fill=GRID, width=1)
        d.text((left - 8, y), _fmt(t), fill=TEXT, font=font(13), anchor="rm")
    d.line([left, top, left, bottom, right, bottom], fill=TEXT, width=2)
    # the y label, rotated
    f = font(14)
    w = int(d.textlength(y_label, font=f)) + 4
    tag = Image.new("RGB", (w, 20), "white")
    ImageDraw.Draw(tag).text((2, 2), y_label, fill=TEXT, font=f)
    tag = tag.rotate(90, expand=True)
    img.paste(tag, (x0 + 4, int((top + bottom) / 2 - tag.height / 2)))
    d.text(((left + right) / 2, y1 - 22), x_label, fill=TEXT, font=font(14), anchor="ma")
    n = max(1, len(labels))
    slot = (right - left) / n
    half = min(34.0, slot * 0.3)
    for i, label in enumerate(labels):
        cx = left + slot * (i + 0.5)
        vals = list(samples[i])
        if bars is not None and bars[i] is not None:
            d.rectangle(
                [cx - half, y_of(bars[i] or 0.0), cx + half, bottom],
                fill=BOX,
                outline=BOX_EDGE,
                width=2,
            )
        elif len(vals) >= 4:
            q1, med, q3 = _quartiles(vals)
            iqr = q3 - q1
            lo = min(v for v in vals if v >= q1 - 1.5 * iqr)
            hi = max(v for v in vals if v <= q3 + 1.5 * iqr)
            d.line([cx, y_of(lo), cx, y_of(q1)], fill=BOX_EDGE, width=2)
            d.line([cx, y_of(q3), cx, y_of(hi)], fill=BOX_EDGE, width=2)
            for v in (lo, hi):
                d.line([cx - half / 2, y_of(v), cx + half / 2, y_of(v)], fill=BOX_EDGE, width=2)
            d.rectangle(
                [cx - half, y_of(q3), cx + half, y_of(q1)], fill=BOX, outline=BOX_EDGE, width=2
            )
            d.line([cx - half, y_of(med), cx + half, y_of(med)], fill=BOX_EDGE, width=3)
        elif vals:  # too few for a box: the median as a bar
            med = statistics.median(vals)
            d.rectangle(
                [cx - half, y_of(med), cx + half, bottom], fill=BOX, outline=BOX_EDGE, width=2
            )
        for j, v in enumerate(vals[:400]):  # every sample as a dot, spread across the box
            dx = ((j * 0.618) % 1.0 - 0.5) * half * 1.2 if len(vals) > 1 else 0.0
            y = y_of(v)
            d.ellipse([cx + dx - 2.5, y - 2.5, cx + dx + 2.5, y + 2.5], fill=DOT)
        if not vals and (bars is None or bars[i] is None):
            d.text((cx, bottom - 6), empty, fill=MUTED, font=font(12), anchor="md")
        p = paper[i]
        if p is not None:
            y = y_of(p)
            d.line([cx - half - 8, y, cx + half + 8, y], fill=PAPER, width=2)
            d.polygon(
                [
                    (cx + half + 8, y - 6),
                    (cx + half + 14, y),
                    (cx + half + 8, y + 6),
                    (cx + half + 2, y),
                ],
                fill=PAPER,
            )
            d.text((cx + half + 16, y), _fmt(p), fill=PAPER, font=font(12), anchor="lm")
        d.text((cx, bottom + 6), label, fill=TEXT, font=font(14), anchor="ma")
        if i < len(notes) and notes[i]:
            d.text((cx, bottom + 23), notes[i], fill=MUTED, font=font(11), anchor="ma")


def draw_figure(spec: ExperimentSpec, groups: Sequence[Group], path: str | Path) -> Path:
    """The sweep's figure as a PNG at ``path`` (written atomically); returns the path."""
    from pgswarm.results import atomic_path

    two = spec.compare == "speedup"
    width, height = (1240 if two else 820), 624
    img = Image.new("RGB", (width, height), "white")
    d = ImageDraw.Draw(img)
    d.text((16, 12), spec.title, fill=TEXT, font=font(20))
    runs = (
        sum(g.runs for g in groups)
        if spec.measure != "rate"
        else max((g.runs for g in groups), default=0)
    )
    done = sum(g.completed for g in groups) if spec.measure != "rate" else None
    sub = f"{spec.world} world, {spec.scenario}"
    if spec.layout is not None:
        sub += f", layout {spec.layout}"
    if spec.bricks_per_area is not None:
        sub += f", {spec.bricks_per_area} bricks per area"
    sub += f"; {done}/{runs} runs completed (world goal held)" if done is not None else ""
    d.text((16, 40), sub, fill=MUTED, font=font(14))
    # legend, one line under the subtitle
    lx, ly = 16, 68
    d.rectangle([lx, ly - 7, lx + 16, ly + 7], fill=BOX, outline=BOX_EDGE)
    what = (
        "pgswarm: median (box: quartiles), dots = runs"
        if spec.measure != "rate"
        else "pgswarm: pooled rate, dots = periods"
    )
    d.text((lx + 22, ly), what, fill=TEXT, font=font(13), anchor="lm")
    if any(g.paper is not None for g in groups):
        px = lx + 34 + d.textlength(what, font=font(13))
        d.line([px, ly, px + 20, ly], fill=PAPER, width=2)
        d.text(
            (px + 26, ly),
            "paper (Schader & Luke, section 4)",
            fill=TEXT,
            font=font(13),
            anchor="lm",
        )
    labels = [g.group for g in groups]
    notes = [f"n={g.n}" + ("" if spec.measure == "rate" else f"/{g.runs}") for g in groups]
    top = 88
    if two:
        _panel(
            img,
            (0, top, width // 2, height),
            "time to completion",
            spec.x_label,
            spec.measure_label,
            labels,
            [g.samples for g in groups],
            [None] * len(groups),
            notes=notes,
        )
        _panel(
            img,
            (width // 2, top, width, height),
            "speedup over one robot",
            spec.x_label,
            "speedup (median time, 1 robot / N)",
            labels,
            [[] for _ in groups],
            [g.paper for g in groups],
            bars=[g.value for g in groups],
            notes=notes,
        )
    else:
        bars = [g.value for g in groups] if spec.measure == "rate" else None
        paper = [g.paper for g in groups]
        panel = (
            spec.compare_label
            if spec.measure == "rate"
            else (f"{spec.measure_label}, completed runs")
        )
        _panel(
            img,
            (0, top, width, height),
            panel,
            spec.x_label,
            spec.measure_label,
            labels,
            [g.samples for g in groups],
            paper,
            bars=bars,
            notes=notes,
            empty="no period" if spec.measure == "rate" else "none completed",
        )
    with atomic_path(path) as tmp:
        img.save(tmp, format="PNG")
    return Path(path)
