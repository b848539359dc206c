"""The flat world's picture: header, labelled map, rows panel with every slot, legend."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

from pgswarm.flat.render import draw_world, rows_of
from pgswarm.picture import BRICK_RGB, Row, area_groups, fill_slots, nice_length
from pgswarm.runner import ProgressInfo, RunOptions, build, loop


def test_picture_has_header_rows_and_white_bricks(tmp_path: Path) -> None:
    run = build(RunOptions(scenario="brick_layering", layout="physical", agents=4, max_ticks=900))
    seen: list[ProgressInfo] = []
    loop(run, seen.append)
    world = run.world
    rows = rows_of(world)  # type: ignore[arg-type]
    assert [r.name for r in rows] == ["area1", "area2", "area3", "area4"]
    assert seen[0].bricks_goal == 16 and seen[0].bricks_laid == 0
    assert all(0 <= p.bricks_laid <= 16 for p in seen)
    assert seen[-1].bricks_laid > 0
    # The step of the plan most agents follow (a replan from the observed state is shorter).
    assert all(1 <= p.step <= p.steps <= 4 for p in seen)
    path = draw_world(world, tmp_path / "f.png", title="test")  # type: ignore[arg-type]
    img = np.asarray(Image.open(path).convert("RGB"))
    assert img.shape[0] > 880  # header, map, rows panel and legend
    # White bricks are drawn white with a dark outline (the legend holds one at least).
    white = np.all(img == BRICK_RGB["white"], axis=-1)
    assert white.sum() > 50


def test_fill_slots_takes_the_nearest_free_slot() -> None:
    slots = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]])
    assert fill_slots(slots, [("red", 0.9, 0.0), ("green", 1.1, 0.0)]) == (None, "red", "green")
    assert Row("a", ("red", None)).laid == 1


def test_area_groups_and_scale_bar_length() -> None:
    boxes = {"a": (0.0, 0.0, 10.0, 2.0), "b": (0.0, 4.0, 10.0, 6.0), "c": (0.0, 90.0, 10.0, 92.0)}
    assert area_groups(boxes, gap=5) == [["a", "b"], ["c"]]
    assert area_groups(boxes, gap=-1) == [["a"], ["b"], ["c"]]
    assert nice_length(2.3) == 2.0 and nice_length(0.7) == 0.5 and nice_length(12) == 10.0
