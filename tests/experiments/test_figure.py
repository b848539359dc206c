"""The figure: a PNG in the paper's style, with the paper's numbers marked in red."""

from __future__ import annotations

from pathlib import Path

from PIL import Image

from pgswarm.experiments.figure import PAPER, draw_figure, nice_ticks
from pgswarm.experiments.specs import spec
from pgswarm.experiments.summary import summarise


def _rows(exp: str, world: str, label: str, ticks: list[int]) -> list[dict[str, str]]:
    return [
        {
            "experiment": exp,
            "world": world,
            "treatment": label,
            "outcome": "completed",
            "ticks": str(t),
            "sim_s": str(t * 0.05),
            "periods": "",
            "bricks_per_min": "",
        }
        for t in ticks
    ]


def test_nice_ticks_cover_the_top() -> None:
    assert nice_ticks(23_537) == [0, 5000, 10000, 15000, 20000, 25000]
    assert nice_ticks(2.75)[-1] >= 2.75 and nice_ticks(0) == [0, 0.2, 0.4, 0.6, 0.8, 1.0]


def test_figures_are_pngs_with_the_paper_marked(tmp_path: Path) -> None:
    flat = spec("scalability", "flat", [4, 64])
    rows = _rows("scalability", "flat", "4", [22_000, 23_000, 25_000, 24_000, 21_000])
    groups = summarise(flat, rows)  # 64: no completed run ("none")
    out = draw_figure(flat, groups, tmp_path / "f.png")
    img = Image.open(out)
    assert img.format == "PNG" and img.size == (820, 624)
    assert PAPER in {c for _, c in img.convert("RGB").getcolors(1 << 16) or []}
    twin = spec("scalability", "twin", [1, 2])
    rows = _rows("scalability", "twin", "1", [12_000]) + _rows("scalability", "twin", "2", [7_000])
    img = Image.open(draw_figure(twin, summarise(twin, rows), tmp_path / "t.png"))
    assert img.size == (1240, 624)  # two panels: times and speedups
    assert not list(tmp_path.glob(".*"))  # written atomically, no debris
