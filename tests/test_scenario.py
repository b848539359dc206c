"""Scenario folders and layouts: loading, geometry helpers and errors that name file and key."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from pgswarm.errors import ConfigError, PgswarmError
from pgswarm.scenario import available_scenarios, load_scenario


def test_shipped_scenarios_load() -> None:
    names = available_scenarios()
    assert {"brick_layering", "two_walls"} <= set(names)
    for name in names:
        scenario = load_scenario(name)
        assert scenario.domain_path.is_file() and scenario.problem_path.is_file()
        for layout in scenario.layouts.values():
            assert layout.areas, name
            half = np.array(layout.arena) / 2
            for area in layout.areas.values():
                slots = area.slots()
                assert slots.shape == (area.capacity, 2)
                assert np.all(area.contains(slots)), (name, area.name)
                assert np.all(np.abs(slots) <= half)


def test_brick_layering_layouts_match_the_paper_sizes() -> None:
    scenario = load_scenario("brick_layering")
    physical, large = scenario.layout("physical"), scenario.layout("large")
    assert sum(physical.bricks.values()) == 16  # the physical runs: 4 per area
    assert sum(large.bricks.values()) == 256  # the simulation runs: 64 per area
    assert large.area_sizes() == {f"area{i}": 64 for i in range(1, 5)}
    # area1 lies against the wall, area4 nearest the field.
    ys = [physical.areas[f"area{i}"].center[1] for i in range(1, 5)]
    assert ys == sorted(ys, reverse=True)
    assert len(physical.tags) == 4  # one AprilTag per side, as in the paper


def test_slots_are_evenly_spaced_along_the_long_side() -> None:
    area = load_scenario("brick_layering").layout("physical").areas["area1"]
    slots = area.slots()
    assert np.allclose(slots[:, 1], area.center[1])
    assert np.allclose(np.diff(slots[:, 0]), area.size[0] / area.capacity)


def _copy(tmp_path: Path) -> Path:
    target = tmp_path / "scn"
    shutil.copytree(load_scenario("brick_layering").directory, target)
    return target


def _edit(folder: Path, change) -> None:  # type: ignore[no-untyped-def]
    path = folder / "scenario.yaml"
    data = yaml.safe_load(path.read_text())
    change(data)
    path.write_text(yaml.safe_dump(data))


@pytest.mark.parametrize(
    ("change", "key"),
    [
        (lambda d: d["layouts"]["physical"].pop("field"), "layouts.physical.field"),
        (
            lambda d: d["layouts"]["physical"]["areas"]["area1"].update(capacity=-1),
            "layouts.physical.areas.area1.capacity",
        ),
        (
            lambda d: d["layouts"]["physical"]["bricks"].update(purple=3),
            "layouts.physical.bricks.purple",
        ),
        (
            lambda d: d["layouts"]["physical"]["areas"]["area1"].update(center=[0, 5]),
            "layouts.physical.areas.area1",
        ),
        (lambda d: d["layouts"]["physical"].update(colour="x"), "layouts.physical.colour"),
        (lambda d: d.update(default_layout="huge"), "default_layout"),
        (lambda d: d["layouts"]["physical"]["tags"][1].update(id=0), "layouts.physical.tags"),
    ],
)
def test_bad_layout_names_the_key(tmp_path: Path, change, key: str) -> None:  # type: ignore[no-untyped-def]
    folder = _copy(tmp_path)
    _edit(folder, change)
    with pytest.raises(ConfigError) as info:
        load_scenario(folder)
    assert info.value.key == key
    assert "scenario.yaml" in str(info.value)


def test_unknown_scenario_lists_the_choices() -> None:
    with pytest.raises(PgswarmError, match="brick_layering"):
        load_scenario("no_such_scenario")


def test_unknown_layout_lists_the_choices() -> None:
    with pytest.raises(ConfigError, match="'large', 'physical'"):
        load_scenario("brick_layering").layout("tiny")


def test_invalid_yaml_is_reported_with_the_file(tmp_path: Path) -> None:
    folder = _copy(tmp_path)
    (folder / "scenario.yaml").write_text("layouts: [unclosed\n")
    with pytest.raises(ConfigError, match="not valid YAML"):
        load_scenario(folder)
