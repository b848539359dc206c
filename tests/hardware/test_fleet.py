"""The fleet files in hardware/ load; bad fleet files fail naming the file, key and choices."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from pgswarm.errors import ConfigError
from pgswarm.hardware.fleet import check_perception, load_camera_intrinsics, load_fleet
from pgswarm.robot import BASE_LIMITS
from pgswarm.scenario import load_scenario

HARDWARE = Path(__file__).resolve().parents[2] / "hardware"


def test_the_shipped_fleets_load_and_match_the_scenario():
    for name in ("fleet.yaml", "fleet_twin.yaml"):
        fleet = load_fleet(HARDWARE / name)
        assert list(fleet.robots) == ["locobot1", "locobot2", "locobot3", "locobot4"]
        assert [r.index for r in fleet.robots.values()] == [0, 1, 2, 3]
        layout = load_scenario(fleet.scenario).layout(fleet.layout)
        assert fleet.arena_size == tuple(layout.arena)
        assert fleet.safety.max_linear <= BASE_LIMITS.linear
        assert fleet.network.dds_config.is_file() and fleet.tag_map.is_file()
        cam = fleet.robot("locobot3").camera
        assert (cam.width, cam.height) == (640, 480) and 600 < cam.K[0, 0] < 620
    lab, twin = load_fleet(HARDWARE / "fleet.yaml"), load_fleet(HARDWARE / "fleet_twin.yaml")
    assert not lab.network.use_sim_time and twin.network.use_sim_time
    assert "127.0.0.1" in twin.network.dds_config.read_text()
    assert str(lab.key_file).endswith(".config/pgswarm/fleet.key")
    with pytest.raises(ConfigError, match=r"no robot 'locobot9'.*'locobot1', 'locobot2'"):
        lab.robot("locobot9")


def test_intrinsics_scale_with_the_image():
    cam = load_camera_intrinsics(HARDWARE / "cameras" / "locobot1.yaml")
    k = cam.scaled(320, 240)
    assert np.allclose(k, [[306, 0, 160], [0, 306, 120], [0, 0, 1]])


@pytest.fixture
def fleet_dir(tmp_path: Path) -> Path:
    """A copy of hardware/ whose fleet file can be edited."""
    dst = tmp_path / "hw"
    shutil.copytree(HARDWARE, dst)
    return dst


def _edit(folder: Path, change) -> Path:  # type: ignore[no-untyped-def]
    path = folder / "fleet.yaml"
    data = yaml.safe_load(path.read_text())
    change(data)
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.mark.parametrize(
    ("change", "match"),
    [
        (lambda d: d.update(colour="red"), r"key 'colour': unknown key; valid: 'arena'"),
        (lambda d: d["robots"].append(dict(d["robots"][0])), r"robots\[4\]\.name.*duplicate"),
        (lambda d: d["robots"][1].update(name="Robot 2"), r"robots\[1\]\.name"),
        (lambda d: d["robots"][1].update(camera="nope.yaml"), r"robots\[1\]\.camera.*cannot read"),
        (lambda d: d["network"].update(domain_id=300), r"network\.domain_id.*0\.\.232"),
        (
            lambda d: d["network"].update(port=7400),
            r"network\.port.*valid: 'area_counts_topic', 'dds_config'",
        ),
        (lambda d: d["network"].update(estop_topic="/abs"), r"network\.estop_topic"),
        (lambda d: d["safety"].update(watchdog=0.01), r"safety\.watchdog.*control period"),
        (lambda d: d["safety"].update(max_linear=2.0), r"safety\.max_linear.*\(0, 0\.46\]"),
        (lambda d: d["safety"].update(speed=1), r"safety\.speed.*valid: 'control_period'"),
        (lambda d: d["arena"].update(tag_map="missing.yaml"), r"arena\.tag_map.*no such file"),
        (lambda d: d.pop("key_file"), r"key 'key_file': missing"),
    ],
)
def test_bad_fleet_files_name_the_file_and_key(fleet_dir: Path, change, match: str):  # type: ignore[no-untyped-def]
    path = _edit(fleet_dir, change)
    with pytest.raises(ConfigError, match=match) as info:
        load_fleet(path)
    assert "fleet.yaml" in str(info.value)


def test_a_key_file_inside_a_repository_is_refused(fleet_dir: Path):
    (fleet_dir / ".git").mkdir()
    path = _edit(fleet_dir, lambda d: d.update(key_file="secret/fleet.key"))
    with pytest.raises(ConfigError, match=r"key 'key_file'.*inside the git repository"):
        load_fleet(path)
    outside = fleet_dir.parent / "keys" / "fleet.key"
    fleet = load_fleet(_edit(fleet_dir, lambda d: d.update(key_file=str(outside))))
    assert fleet.key_file == outside


def test_ground_truth_perception_only_where_the_twin_serves_it() -> None:
    """'oracle' and 'truth' read the twin's ground truth: refused on the lab fleet (no sim
    time), naming the key; 'camera' runs anywhere."""
    lab, twin = load_fleet(HARDWARE / "fleet.yaml"), load_fleet(HARDWARE / "fleet_twin.yaml")
    for level in ("oracle", "truth"):
        with pytest.raises(ConfigError, match=r"network\.use_sim_time"):
            check_perception(level, lab, lab.network)
        check_perception(level, twin, twin.network)
    check_perception("camera", lab, lab.network)
