"""The fleet's tag map for perception: the twin fleet's map is the twin's tags, bad maps are refused.

- hardware/arena_tags_twin.yaml (fleet_twin.yaml's map) agrees with the tags of the twin's
  MuJoCo arena within 1 mm and 0.1 deg, so a served twin and an agent using the fleet's map agree
  (and the lab's hardware/arena_tags.yaml, still the twin's numbers, is at least a valid map);
- the layout the robots get carries the map's tags and the fleet's arena;
- a missing, unreadable, non-square, misplaced or outward-facing map, or another arena size,
  is a ConfigError naming the file and the key.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from pgswarm.comms.secure import write_key
from pgswarm.errors import ConfigError
from pgswarm.hardware.arena_map import fleet_arena
from pgswarm.hardware.fleet import load_fleet
from pgswarm.perception.tag_map import TagMap
from pgswarm.scenario import load_scenario

HARDWARE = Path(__file__).resolve().parents[2] / "hardware"


def _physical():
    return load_scenario("brick_layering").layout("physical")


def _fleet(tmp_path: Path, name: str = "fleet_twin.yaml", **arena: object) -> Path:
    """A copy of hardware/ with a key outside the repository; ``arena`` overrides keys."""
    hw = tmp_path / "hw"
    shutil.copytree(HARDWARE, hw)
    path = hw / name
    data = yaml.safe_load(path.read_text())
    data["key_file"] = str(write_key(tmp_path / "fleet.key"))
    data["arena"].update(arena)
    path.write_text(yaml.safe_dump(data))
    return path


def test_the_twin_fleets_tag_map_is_the_twins_arena() -> None:
    mujoco = pytest.importorskip("mujoco")
    from pgswarm.sim.arena import arena_spec

    fleet = load_fleet(HARDWARE / "fleet_twin.yaml")
    lay = _physical()
    model = arena_spec(lay).compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    measured = TagMap.load(fleet.tag_map)
    assert sorted(measured.corners) == sorted(t.id for t in lay.tags)
    for tag in lay.tags:
        g = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, f"tag_{tag.id}")
        assert g >= 0
        rot_twin = data.geom_xmat[g].reshape(3, 3)
        rot_map, centre = measured.pose(tag.id)
        # The twin's tag plane stands 0.5 mm off the wall (against z-fighting): within 1 mm.
        assert np.linalg.norm(data.geom_xpos[g] - centre) < 1e-3, tag.id
        cos = (np.trace(rot_twin.T @ rot_map) - 1.0) / 2.0
        assert math.degrees(math.acos(min(1.0, cos))) < 0.1, tag.id
        assert measured.sizes[tag.id] == pytest.approx(tag.size, abs=1e-6)
    # The lab file is a valid map of the same arena (its numbers are to be measured).
    lab = load_fleet(HARDWARE / "fleet.yaml")
    fleet_arena(lab, lay)


def test_the_robots_layout_carries_the_maps_tags(tmp_path: Path) -> None:
    path = _fleet(tmp_path)
    doc = yaml.safe_load(path.with_name("arena_tags_twin.yaml").read_text())
    moved = doc["tags"][0]
    for c in moved["corners"]:
        c[0] += 0.05  # the lab measured tag 0 five centimetres east of the layout's
    path.with_name("arena_tags_twin.yaml").write_text(yaml.safe_dump(doc))
    layout, tag_map = fleet_arena(load_fleet(path), _physical())
    tag = next(t for t in layout.tags if t.id == moved["id"])
    assert tag.position[0] == pytest.approx(moved["center"][0] + 0.05, abs=1e-9)
    assert tag.facing == pytest.approx((0.0, -1.0), abs=1e-9)
    assert np.allclose(tag.corners_world(), tag_map.corners[tag.id], atol=1e-9)
    assert layout.arena == (2.4, 2.0) and layout.areas == _physical().areas


def _broken(tmp_path: Path, edit) -> Path:
    path = _fleet(tmp_path)
    doc = yaml.safe_load(path.with_name("arena_tags_twin.yaml").read_text())
    edit(doc)
    path.with_name("arena_tags_twin.yaml").write_text(yaml.safe_dump(doc))
    return path


@pytest.mark.parametrize(
    ("edit", "key", "words"),
    [
        (lambda d: d["tags"][1]["corners"].reverse(), "tags[id 1].corners", "not into the arena"),
        (
            lambda d: d["tags"][2]["corners"][0].__setitem__(2, 0.3),
            "tags[id 2].corners",
            "square",
        ),
        (
            lambda d: [c.__setitem__(0, c[0] + 0.5) for c in d["tags"][1]["corners"]],
            "tags[id 1].corners",
            "outside the arena",
        ),
        (lambda d: d.__setitem__("layout", "large"), "layout", "'physical'"),
        (lambda d: d.__setitem__("tags", []), "tags", "at least one"),
        (lambda d: d["tags"][0].pop("size"), "tags[0]", "needs id, size and corners"),
    ],
)
def test_a_bad_tag_map_names_the_file_and_key(tmp_path: Path, edit, key: str, words: str) -> None:
    path = _broken(tmp_path, edit)
    with pytest.raises(ConfigError) as err:
        fleet_arena(load_fleet(path), _physical())
    text = str(err.value)
    assert "arena_tags_twin.yaml" in text and key in text and words in text, text


def test_another_arena_size_or_no_map_is_refused(tmp_path: Path) -> None:
    path = _fleet(tmp_path, size=[2.0, 2.0])
    with pytest.raises(ConfigError, match=r"arena\.size.*2\.4"):
        fleet_arena(load_fleet(path), _physical())
    fleet = load_fleet(_fleet(tmp_path / "b"))
    fleet.tag_map.unlink()
    with pytest.raises(ConfigError, match=r"arena\.tag_map"):
        fleet_arena(fleet, _physical())
