"""The World contract over DDS (:class:`pgswarm.hardware.dds_world.DdsWorld`) against `twin serve`.

Default: one served robot, a DdsWorld in this process for a few simulated seconds in lock-step:
robot ids, dt, positions that move when the robot drives (its own estimate), area counts that
are the served sensor's (stamped with the tick, then a reading this test publishes itself),
remove_robot parks the robot (zero twist) without stalling the lock-step, what the world cannot
do raises; and the fleet / option errors (no DDS). Slow: `pgswarm twin serve --agents 2` plus
`pgswarm run --world hardware` to completion with one brick per row.

DDS domains 230 and 231: outside 100..229, the range of tests/commands/test_agent.py and
tests/hardware/conftest.py, so these never share a domain with those tests.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml

from pgswarm.errors import ConfigError
from pgswarm.runner import RunOptions, build

HARDWARE = Path(__file__).resolve().parents[2] / "hardware"
ENV = {**os.environ, "MUJOCO_GL": "egl", "OMP_NUM_THREADS": "1", "OMP_WAIT_POLICY": "PASSIVE"}
CLI = [sys.executable, "-m", "pgswarm.cli"]
FAST_DOMAIN = 230
SLOW_DOMAIN = 231
TICK_TIMEOUT = ("--tick-timeout", "2")


def _finish(proc: subprocess.Popen[bytes], timeout: float) -> int:
    try:
        return proc.wait(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.kill()


def _opts(fleet: Path | None, **kw: object) -> RunOptions:
    base: dict[str, object] = {
        "world": "hardware",
        "fleet": None if fleet is None else str(fleet),
        "agents": 1,
        "bricks_per_area": 1,
    }
    base.update(kw)
    return RunOptions("brick_layering", **base)  # type: ignore[arg-type]


def test_the_world_contract_over_dds(
    tmp_path: Path, twin_fleet: Callable[..., Path], serve_twin: Callable[..., Any]
) -> None:
    from pgswarm.hardware.dds import DdsNode
    from pgswarm.hardware.dds_world import DdsWorld, HardwareWorldError
    from pgswarm.hardware.ros_types import ros_types, time_msg

    fleet = twin_fleet(tmp_path, FAST_DOMAIN)
    server = serve_twin(tmp_path, FAST_DOMAIN, 1, "--duration", "20", *TICK_TIMEOUT, env=ENV)
    try:
        run = build(_opts(fleet, seed=3))
        world = run.world
        assert isinstance(world, DdsWorld)
        assert world.robot_ids == ["locobot1"] and world.dt == 0.05
        assert not world.can_add_robots and world.has_area_sensor
        assert "area counts from /pgswarm/area_counts" in world.fidelity
        with pytest.raises(ConfigError, match="cannot add robots"):
            world.add_robot()
        with pytest.raises(HardwareWorldError, match="operator"):
            world.remove_from_areas("red")
        ros = world.ros["locobot1"]
        start = world.positions()["locobot1"]
        yaw0 = world.robot("locobot1").pose()[2]
        t0 = world.now
        for _ in range(30):  # 1.5 s at 0.2 m/s straight ahead
            ros.set_base_twist(0.2, 0.0)
            world.step()
        assert world.now == pytest.approx(t0 + 30 * 0.05, abs=1e-6)
        x, y = world.positions()["locobot1"]
        along = (x - start[0]) * math.cos(yaw0) + (y - start[1]) * math.sin(yaw0)
        assert 0.15 < along < 0.35, (start, (x, y))
        # The served sensor's reading of this very tick: every area and colour, nothing laid.
        counts = world.area_counts()
        assert world._counts_stamp == pytest.approx(world.now, abs=1e-6)
        assert set(counts) == {
            (a, c) for a in world.layout.area_order for c in ("red", "yellow", "green", "white")
        }
        assert sum(counts.values()) == 0
        # Another sensor's reading on the topic is what the world reports (not the twin's truth).
        node = DdsNode(FAST_DOMAIN, fleet.parent / "dds" / "cyclonedds_loopback.xml")
        T = ros_types()
        writer = node.writer("/pgswarm/area_counts", "pgswarm_msgs/msg/AreaCounts")
        area = world.layout.area_order[0]
        deadline = time.monotonic() + 10
        while world.area_counts().get((area, "red")) != 3 and time.monotonic() < deadline:
            writer.write(
                T.AreaCounts(
                    header=T.Header(stamp=time_msg(1e6)), areas=[area], colours=["red"], counts=[3]
                )
            )
            time.sleep(0.05)
        assert world.area_counts()[(area, "red")] == 3
        # Removed: halted (zero twist), out of the run, and the lock-step goes on without it.
        world.remove_robot("locobot1")
        assert world.robot_ids == [] and world.positions() == {}
        with pytest.raises(HardwareWorldError, match="robots in the run"):
            world.robot("locobot1")
        for _ in range(10):
            world.step()
        assert world.now == pytest.approx(t0 + 40 * 0.05, abs=1e-6)
        assert abs(ros.odometry().twist[0]) < 0.02
        world.close()
    finally:
        _finish(server, 60)
    served = json.loads((tmp_path / "serve.json").read_text())
    # The served twin stepped with the world to the end; it dropped the robot only after the
    # world had closed (no more tick reports), never during the run.
    assert served["ticks"] == 40 and served["stopped"] == "no agents left"
    assert [r["tick"] for r in served["removed"]] == [40]


def test_fleet_and_option_errors_name_the_key(
    tmp_path: Path, twin_fleet: Callable[..., Path]
) -> None:
    with pytest.raises(ConfigError, match="--fleet"):
        build(_opts(None))
    fleet = twin_fleet(tmp_path, FAST_DOMAIN)
    with pytest.raises(ConfigError, match=r"robots.*locobot4"):
        build(_opts(fleet, agents=5))
    with pytest.raises(ConfigError, match=r"--events.*operator"):
        build(_opts(fleet, events=("remove-red@step1",)))
    with pytest.raises(ConfigError, match="layout"):
        build(_opts(fleet, layout="large"))
    bad = twin_fleet(tmp_path / "b", FAST_DOMAIN, area_counts_topic="/no good")
    with pytest.raises(ConfigError, match=r"network\.area_counts_topic"):
        build(_opts(bad))
    real = yaml.safe_load(fleet.read_text())
    real["network"]["use_sim_time"] = False
    fleet.write_text(yaml.safe_dump(real))
    with pytest.raises(ConfigError, match=r"network\.use_sim_time.*camera"):
        build(_opts(fleet, perception="oracle"))


@pytest.mark.slow
def test_pgswarm_run_on_served_twin_robots_completes(
    tmp_path: Path, twin_fleet: Callable[..., Path], serve_twin: Callable[..., Any]
) -> None:
    fleet = twin_fleet(tmp_path, SLOW_DOMAIN)
    server = serve_twin(tmp_path, SLOW_DOMAIN, 2, "--duration", "1200", *TICK_TIMEOUT, env=ENV)
    started = time.perf_counter()
    try:
        code = subprocess.run(
            [
                *CLI,
                "run",
                "brick_layering",
                "--world",
                "hardware",
                "--fleet",
                str(fleet),
                "--agents",
                "2",
                "--bricks-per-area",
                "1",
                "--max-ticks",
                "20000",
                "--json",
                str(tmp_path / "run.json"),
                "--quiet",
            ],
            env=ENV,
            timeout=1500,
        ).returncode
        wall = time.perf_counter() - started
    finally:
        _finish(server, 60)
    result = json.loads((tmp_path / "run.json").read_text())
    served = json.loads((tmp_path / "serve.json").read_text())
    print(
        f"run --world hardware: {result['outcome']} after {result['ticks']} ticks "
        f"({result['ticks'] * result['dt']:.0f} s simulated) in {wall:.1f} s wall; served "
        f"ticks {served['ticks']}, round trip {served['round_trip_ms']}, counts "
        f"{served['area_counts']}"
    )
    assert code == 0 and result["outcome"] == "completed" and result["world_goal"] is True
    assert result["world"] == "hardware" and "area counts from" in result["fidelity"]
    # The world's goal is the served twin's: its own counts fill every area.
    laid = sum(n for cols in served["area_counts"].values() for n in cols.values())
    assert laid == sum(n for cols in result["area_counts"].values() for n in cols.values()) > 0


@pytest.mark.slow
def test_real_time_world_without_an_area_sensor(
    tmp_path: Path, twin_fleet: Callable[..., Path], serve_twin: Callable[..., Any]
) -> None:
    """Real robots' settings (wall clock, camera perception, no area sensor) on a twin served
    in real time: steps take the control period of wall time, and the counts are not faked."""
    from pgswarm.hardware.dds_world import DdsWorld

    fleet = twin_fleet(tmp_path, SLOW_DOMAIN, use_sim_time=False, area_counts_topic=None)
    server = serve_twin(
        tmp_path,
        SLOW_DOMAIN,
        1,
        "--rate",
        "1",
        "--duration",
        "40",
        "--camera-rate",
        "5",
        *TICK_TIMEOUT,
        env=ENV,
    )
    try:
        world = build(_opts(fleet, perception="camera")).world
        assert isinstance(world, DdsWorld) and not world.has_area_sensor
        assert "the goal cannot be verified" in world.fidelity and world.area_counts() == {}
        ros = world.ros["locobot1"]
        x0 = ros.odometry().pose
        started = time.monotonic()
        for _ in range(40):
            ros.set_base_twist(0.2, 0.0)
            world.step()
        wall = time.monotonic() - started
        moved = math.hypot(ros.odometry().pose[0] - x0[0], ros.odometry().pose[1] - x0[1])
        world.close()
    finally:
        server.send_signal(2)
        _finish(server, 60)
    print(f"real time: 40 steps in {wall:.2f} s wall, odometry moved {moved:.3f} m")
    assert wall >= 40 * 0.05 - 0.05  # never faster than the control period
    assert moved > 0.1
