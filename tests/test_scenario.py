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


def test_scenario_yaml_path_loads() -> None:
    folder = load_scenario("brick_layering").directory
    assert load_scenario(folder / "scenario.yaml").name == "brick_layering"


def test_non_utf8_yaml_is_one_clear_error(tmp_path: Path) -> None:
    folder = _copy(tmp_path)
    path = folder / "scenario.yaml"
    path.write_bytes(path.read_bytes().replace(b"Brick Layering", b"Brick L\xe9yering", 1))
    with pytest.raises(PgswarmError, match=r"scenario.yaml:\d+: not UTF-8 text \(byte 0xe9"):
        load_scenario(folder)


def test_huge_yaml_is_refused_before_parsing(tmp_path: Path) -> None:
    folder = _copy(tmp_path)
    (folder / "scenario.yaml").write_text("# x\n" * 400_000)
    with pytest.raises(ConfigError, match="the limit is"):
        load_scenario(folder)


def test_capacity_zero_fails_at_load_naming_the_key(tmp_path: Path) -> None:
    folder = _copy(tmp_path)
    _edit(folder, lambda d: d["layouts"]["physical"]["areas"]["area1"].update(capacity=0))
    with pytest.raises(ConfigError) as info:
        load_scenario(folder)
    assert info.value.key == "layouts.physical.areas.area1.capacity"
    assert "expected an integer >= 1" in str(info.value)


def test_unmapped_pddl_object_fails_at_load(tmp_path: Path) -> None:
    from pgswarm.executive import SwarmProgram

    folder = _copy(tmp_path)
    _edit(folder, lambda d: d["mappings"]["objects"].pop("white-brick"))
    with pytest.raises(ConfigError) as info:
        SwarmProgram.from_scenario(load_scenario(folder), "physical")
    assert info.value.key == "mappings.objects.white-brick"
    assert "has no world item" in str(info.value)


def test_unmapped_object_fails_the_run_command_before_it_runs(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from pgswarm.cli import main

    folder = _copy(tmp_path)
    _edit(folder, lambda d: d["mappings"]["objects"].pop("white-brick"))
    out = tmp_path / "r.json"
    assert main(["run", str(folder), "--layout", "physical", "--json", str(out)]) == 1
    err = capsys.readouterr().err
    assert "key 'mappings.objects.white-brick'" in err and len(err.splitlines()) == 1
    assert not out.exists()


# A sweep of broken variants of the shipped scenario: each fails at load with one ConfigError
# naming the key (the run's load: scenario, then mappings), none crashes, none hangs.

_P = ("layouts", "physical")
_A1 = (*_P, "areas", "area1")
_VARIANTS: list[tuple[tuple[object, ...], object, str]] = [
    # (path to a value, new value (_DROP: remove it), key the error must name)
    ((*_A1, "capacity"), 0, "layouts.physical.areas.area1.capacity"),
    ((*_A1, "capacity"), -3, "layouts.physical.areas.area1.capacity"),
    ((*_A1, "capacity"), 2.5, "layouts.physical.areas.area1.capacity"),
    ((*_A1, "capacity"), "four", "layouts.physical.areas.area1.capacity"),
    ((*_A1, "capacity"), True, "layouts.physical.areas.area1.capacity"),
    ((*_A1, "capacity"), 40, "layouts.physical.areas.area1.capacity"),
    ((*_A1, "center"), [0.0, float("nan")], "layouts.physical.areas.area1.center[1]"),
    ((*_A1, "center"), [float("inf"), 0.9], "layouts.physical.areas.area1.center[0]"),
    ((*_A1, "center"), [0.0], "layouts.physical.areas.area1.center"),
    ((*_A1, "center"), [0.0, 0.88], "layouts.physical.areas.area2"),
    ((*_A1, "size"), [0.4, -0.07], "layouts.physical.areas.area1.size"),
    ((*_A1, "colour"), "red", "layouts.physical.areas.area1.colour"),
    ((*_P, "areas"), {}, "layouts.physical.areas"),
    ((*_P, "areas"), [1, 2], "layouts.physical.areas"),
    ((*_P, "arena", "size"), [0.5, 0.5], "layouts.physical.field"),
    ((*_P, "arena", "size"), [0, 2.0], "layouts.physical.arena.size"),
    ((*_P, "arena", "height"), 2, "layouts.physical.arena.height"),
    ((*_P, "field", "size"), [float("nan"), 1.0], "layouts.physical.field.size[0]"),
    ((*_P, "field", "center"), [0.0, 0.2], "layouts.physical.areas.area4"),
    ((*_P, "field", "shape"), "round", "layouts.physical.field.shape"),
    ((*_P, "bricks", "red"), -1, "layouts.physical.bricks.red"),
    ((*_P, "bricks", "red"), "many", "layouts.physical.bricks.red"),
    ((*_P, "bricks", "blue"), 4, "layouts.physical.bricks.blue"),
    ((*_P, "robots"), 0, "layouts.physical.robots"),
    ((*_P, "robots"), 10**9, "layouts.physical.robots"),
    ((*_P, "wall_height"), float("inf"), "layouts.physical.wall_height"),
    ((*_P, "wall_height"), 0, "layouts.physical.wall_height"),
    ((*_P, "tags"), 7, "layouts.physical.tags"),
    ((*_P, "tags", 0, "facing"), [0, 0], "layouts.physical.tags[0].facing"),
    ((*_P, "tags", 0, "size"), -0.1, "layouts.physical.tags[0].size"),
    ((*_P, "tags", 0, "colour"), "x", "layouts.physical.tags[0].colour"),
    ((*_P, "sensor", "range"), 0, "layouts.physical.sensor.range"),
    ((*_P, "sensor", "height"), 1, "layouts.physical.sensor.height"),
    (("default_layout",), 3, "default_layout"),
    (("planning", "domain"), "missing.pddl", "planning.domain"),
    (("planning", "solver"), "ff", "planning.solver"),
    (("layouts",), {}, "layouts"),
    (("extras",), 1, "extras"),
    (("mappings", "objects", "white-brick"), "purple", "mappings.objects.white-brick"),
    (("mappings", "objects", "ghost-brick"), "red", "mappings.objects.ghost-brick"),
    (
        ("mappings", "actions", "fill-area1", "complete_when"),
        "count(fill-area1 ?item)",
        "mappings.actions.fill-area1.complete_when",
    ),
    (
        ("mappings", "actions", "fill-area1", "complete_when"),
        "size(area1) + 1",
        "mappings.actions.fill-area1.complete_when",
    ),
    (
        ("mappings", "predicates", "area1-empty"),
        "sensor(area1)",
        "mappings.predicates.area1-empty",
    ),
    (
        ("mappings", "actions", "fill-area1", "behavior"),
        "teleport",
        "mappings.actions.fill-area1.behavior",
    ),
    (
        ("mappings", "actions", "fill-area1", "params", "destination"),
        "area9",
        "mappings.actions.fill-area1.params.destination",
    ),
]


def _set(data: dict, path: tuple[object, ...], value: object) -> None:  # type: ignore[type-arg]
    node = data
    for step in path[:-1]:
        node = node[step]  # type: ignore[index]
    node[path[-1]] = value  # type: ignore[index]


def test_broken_variants_each_fail_at_load_naming_the_key(tmp_path: Path) -> None:
    import random
    import time

    from pgswarm.executive import SwarmProgram

    rng = random.Random(20240611)
    shipped = yaml.safe_load(
        (load_scenario("brick_layering").directory / "scenario.yaml").read_text()
    )
    variants = list(_VARIANTS)
    rng.shuffle(variants)
    assert len(variants) >= 40
    folder = _copy(tmp_path)
    for path, value, key in variants:
        data = yaml.safe_load(yaml.safe_dump(shipped))
        _set(data, path, value)
        (folder / "scenario.yaml").write_text(yaml.safe_dump(data))
        start = time.perf_counter()
        with pytest.raises(ConfigError) as info:
            scenario = load_scenario(folder)
            SwarmProgram.from_scenario(scenario, "physical")
        assert time.perf_counter() - start < 5, (path, value)
        assert info.value.key == key, (path, value, str(info.value))
        message = str(info.value)
        assert len(message.splitlines()) == 1 and "scenario.yaml" in message, message


def test_a_name_a_folder_and_its_scenario_yaml_name_the_same_scenario(tmp_path: Path) -> None:
    """The three forms of the CLI's SCENARIO positional, as Paths and as strings."""
    by_name = load_scenario("brick_layering")
    folder = _copy(tmp_path)
    for form in (folder, folder / "scenario.yaml", str(folder), str(folder / "scenario.yaml")):
        scenario = load_scenario(form)
        assert scenario.directory == folder, form
        assert scenario.name == by_name.name and set(scenario.layouts) == set(by_name.layouts)
    assert load_scenario(str(by_name.directory / "scenario.yaml")).directory == by_name.directory


def test_area_at_finds_the_first_area_holding_a_point() -> None:
    layout = load_scenario("brick_layering").layout("physical")
    a1 = layout.areas["area1"]
    assert layout.area_at(*a1.center) == "area1"
    assert layout.area_at(0.0, float(a1.low[1])) == "area1"  # edges count
    outside = (float(a1.high[0]) + 0.001, float(a1.center[1]))
    assert layout.area_at(*outside) is None
    assert layout.area_at(*outside, margin=0.002) == "area1"
    assert layout.area_at(*layout.field.center) is None


def test_area_near_attributes_gaps_and_aprons_to_the_nearest_row() -> None:
    layout = load_scenario("brick_layering").layout("physical")
    a3, a4 = layout.areas["area3"], layout.areas["area4"]
    x = float(a4.center[0])
    # Inside a row: that row, whatever the reach.
    assert layout.area_near(x, float(a4.center[1]), 0.0) == "area4"
    # In the 5 mm gap between area3 and area4: the nearer row.
    gap_lo, gap_hi = float(a4.high[1]), float(a3.low[1])
    assert gap_hi - gap_lo == pytest.approx(0.005)
    assert layout.area_near(x, gap_lo + 0.001, 0.05) == "area4"
    assert layout.area_near(x, gap_hi - 0.001, 0.05) == "area3"
    # In front of area4 (toward the field): area4 within reach, the floor beyond it.
    assert layout.area_near(x, float(a4.low[1]) - 0.03, 0.05) == "area4"
    assert layout.area_near(x, float(a4.low[1]) - 0.06, 0.05) is None
    assert layout.area_at(x, float(a4.low[1]) - 0.03) is None
    # Off the end of a row: the distance counts in x too.
    assert layout.area_near(float(a4.high[0]) + 0.04, float(a4.center[1]), 0.05) == "area4"
    assert layout.area_near(float(a4.high[0]) + 0.04, float(a4.center[1]), 0.03) is None
