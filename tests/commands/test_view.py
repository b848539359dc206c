"""``pgswarm view``: writes an overview PNG, robot r0's camera PNG and the tag map; bad input
gives the CLI's error exit."""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import numpy as np
import pytest
import yaml
from PIL import Image

from pgswarm.commands import view
from pgswarm.errors import PgswarmError


def _parse(argv: list[str]) -> argparse.Namespace:
    parser = argparse.ArgumentParser(prog="pgswarm")
    view.register(parser.add_subparsers(dest="command"))
    return parser.parse_args(argv)


def test_view_writes_overview_robot_camera_and_tag_map(tmp_path, capsys) -> None:
    out = tmp_path / "shots" / "twin.png"
    tags = tmp_path / "tags.yaml"
    args = _parse(
        [
            *("view", "brick_layering", "--robots", "2", "--seed", "3", "--png", str(out)),
            *("--width", "320", "--height", "240", "--tag-map", str(tags)),
        ]
    )
    assert args.func(args) == 0
    picture = np.asarray(Image.open(out))
    robot = np.asarray(Image.open(out.with_name("twin_r0.png")))
    # The overview camera's 320 x 240 image sits, centred, under the 62 px header (with the
    # rows' close-up, the rows panel and the legend below it).
    assert picture.shape[0] > 240 + 62 and picture.shape[1] >= 320 and robot.shape == (480, 640, 3)
    left = (picture.shape[1] - 320) // 2
    overview = picture[62 : 62 + 240, left : left + 320]
    for image in (overview, robot):
        assert image.std() > 10, "a blank image"
    # The overview shows red bricks (the scene's 4 red ones) somewhere: strongly red pixels.
    red = (overview[..., 0] > 150) & (overview[..., 1] < 60) & (overview[..., 2] < 60)
    assert red.sum() > 3
    assert [t["id"] for t in yaml.safe_load(tags.read_text())["tags"]] == [0, 1, 2, 3]
    printed = capsys.readouterr().out
    assert "2 robots, 16 bricks, seed 3" in printed and "twin_r0.png" in printed


def test_view_rejects_bad_input(tmp_path) -> None:
    args = _parse(["view", "brick_layering", "--layout", "tiny", "--png", str(tmp_path / "a.png")])
    with pytest.raises(PgswarmError, match="no layout 'tiny'; layouts: 'large', 'physical'"):
        args.func(args)
    args = _parse(["view", "brick_layering", "--width", "5000", "--png", str(tmp_path / "a.png")])
    with pytest.raises(PgswarmError, match="--width/--height"):
        args.func(args)
    args = _parse(["view", "brick_layering", "--robots", "60", "--png", str(tmp_path / "a.png")])
    with pytest.raises(PgswarmError, match=r"scenario\.yaml: key 'layouts\.physical\.field'"):
        args.func(args)
    assert not (tmp_path / "a.png").exists()
