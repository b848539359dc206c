"""`pgswarm agent` processes against `pgswarm twin serve`, talking only over loopback DDS.

Default suite: one robot for 200 control ticks over DDS drives the same trajectory as the
in-process twin run of the same seed (lock-step, oracle perception, same seeds). Slow: the
parity run (serve + 2 agent processes complete Brick Layering with one brick per row, as the
in-process run of the same seed does) and a run where one agent process is killed mid-run and
the other finishes the mission. Also: a fleet without the key refuses to start.
"""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from pgswarm.cli import main
from pgswarm.comms.secure import write_key
from pgswarm.runner import RunOptions, run

HARDWARE = Path(__file__).resolve().parents[2] / "hardware"
ENV = {**os.environ, "MUJOCO_GL": "egl", "OMP_NUM_THREADS": "1", "OMP_WAIT_POLICY": "PASSIVE"}
CLI = [sys.executable, "-m", "pgswarm.cli"]


def _domain(offset: int) -> int:
    return 100 + (os.getpid() * 7 + offset) % 130


def _fleet(tmp_path: Path, domain: int) -> Path:
    """A copy of hardware/ (the twin fleet) with a fresh key outside any repository."""
    hw = tmp_path / "hw"
    shutil.copytree(HARDWARE, hw)
    key = write_key(tmp_path / "fleet.key")
    path = hw / "fleet_twin.yaml"
    data = yaml.safe_load(path.read_text())
    data["key_file"] = str(key)
    data["network"]["domain_id"] = domain
    path.write_text(yaml.safe_dump(data))
    return path


def _serve(tmp_path: Path, domain: int, agents: int, *extra: str) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [
            *CLI,
            "twin",
            "serve",
            "--agents",
            str(agents),
            "--bricks-per-area",
            "1",
            "--domain",
            str(domain),
            "--camera-rate",
            "0",
            "--result",
            str(tmp_path / "serve.json"),
            "--quiet",
            *extra,
        ],
        env=ENV,
    )


def _agent(fleet: Path, tmp_path: Path, robot: str, *extra: str) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [
            *CLI,
            "agent",
            "--hardware",
            str(fleet),
            "--robot",
            robot,
            "--bricks-per-area",
            "1",
            "--json",
            str(tmp_path / f"{robot}.json"),
            "--quiet",
            *extra,
        ],
        env=ENV,
    )


def _finish(procs: list[subprocess.Popen[bytes]], timeout: float) -> list[int]:
    end = time.monotonic() + timeout
    codes = []
    try:
        for p in procs:
            codes.append(p.wait(timeout=max(1.0, end - time.monotonic())))
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
    return codes


def test_one_robot_over_dds_drives_as_in_process(tmp_path: Path):
    domain = _domain(1)
    fleet = _fleet(tmp_path, domain)
    server = _serve(tmp_path, domain, 1, "--duration", "10")
    agent = _agent(fleet, tmp_path, "locobot1", "--server-timeout", "3")
    _finish([server], timeout=150)
    _finish([agent], timeout=30)
    served = json.loads((tmp_path / "serve.json").read_text())
    mine = json.loads((tmp_path / "locobot1.json").read_text())
    assert served["ticks"] == 200 and served["stopped"] == "duration"
    assert mine["ticks"] == 200 and mine["outcome"] == "server_gone"
    local = run(
        RunOptions(
            "brick_layering", world="twin", agents=1, bricks_per_area=1, seed=0, max_ticks=200
        )
    )
    assert local.ticks == 200
    x, y, yaw = local.world_state.pose_of("r0")  # type: ignore[union-attr]
    dx, dy, dyaw = served["robot_poses"]["locobot1"]
    print("in-process", (x, y, yaw), "over DDS", (dx, dy, dyaw))
    # The same commands at the same ticks: the same pose within a centimetre.
    assert abs(dx - x) < 0.01 and abs(dy - y) < 0.01 and abs(dyaw - yaw) < 0.02
    assert served["commands_received"]["locobot1"]["twists"] >= 100  # it was driving
    first = local.world_state.scene.placement.robots[0]  # type: ignore[union-attr]
    assert abs(first[0] - x) + abs(first[1] - y) > 0.2  # and it went somewhere
    assert mine["packets"]["by_reason"]["forged"] == 0


def test_an_agent_without_the_fleet_key_does_not_start(tmp_path: Path):
    fleet = _fleet(tmp_path, _domain(2))
    data = yaml.safe_load(fleet.read_text())
    data["key_file"] = str(tmp_path / "missing.key")
    fleet.write_text(yaml.safe_dump(data))
    assert main(["agent", "--hardware", str(fleet), "--robot", "locobot1"]) == 1


def test_make_key_and_fleet_checks_before_any_dds(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
):
    key = tmp_path / "new" / "fleet.key"
    assert main(["agent", "--make-key", str(key)]) == 0
    assert key.stat().st_mode & 0o777 == 0o600 and len(bytes.fromhex(key.read_text())) == 32
    assert main(["agent", "--make-key", str(key)]) == 1  # never overwritten
    fleet = _fleet(tmp_path, _domain(7))
    data = yaml.safe_load(fleet.read_text())
    data["arena"]["size"] = [3.0, 2.0]
    fleet.write_text(yaml.safe_dump(data))
    capsys.readouterr()
    assert main(["agent", "--hardware", str(fleet), "--robot", "locobot1"]) == 1
    assert "key 'arena.size'" in capsys.readouterr().err
    assert main(["agent", "--hardware", str(fleet), "--robot", "locobot7"]) == 1
    assert main(["agent", "--robot", "locobot1"]) == 1  # no fleet file


@pytest.mark.slow
def test_parity_two_agent_processes_complete_as_in_process(tmp_path: Path):
    """Serve + 2 agent processes on loopback complete Brick Layering (one brick per row) like the
    in-process twin run of the same seed: both complete, the same bricks in the same rows; time
    within a factor of 2 (the runs differ in the neighbour poses and the bumper, and a small
    difference grows as between seeds: the in-process twin took 3853-6122 ticks over seeds
    0-2). A second run over DDS is the same run, tick for tick (the lock-step and its inbox)."""
    runs = []
    for k in (0, 1):
        domain = _domain(3 + k)
        out = tmp_path / f"run{k}"
        out.mkdir()
        fleet = _fleet(out, domain)
        server = _serve(out, domain, 2, "--exit-when-done")
        agents = [_agent(fleet, out, f"locobot{i}", "--radio-range", "1.0") for i in (1, 2)]
        assert _finish([server, *agents], timeout=600) == [0, 0, 0]
        served = json.loads((out / "serve.json").read_text())
        results = [json.loads((out / f"locobot{i}.json").read_text()) for i in (1, 2)]
        runs.append((served, results))
    (served, results), (again, again_results) = runs
    assert again["ticks"] == served["ticks"] and again["robot_poses"] == served["robot_poses"]
    assert [r["deliveries"] for r in again_results] == [r["deliveries"] for r in results]
    local = run(RunOptions("brick_layering", world="twin", agents=2, bricks_per_area=1, seed=0))
    assert local.completed
    assert served["area_counts"] == local.area_counts
    assert all(r["done"] for r in results) and served["stopped"] == "all agents done"
    assert 0.5 <= results[0]["ticks"] / local.ticks <= 2.0
    assert sum(r["deliveries_total"] for r in results) >= 3
    for r in results:
        assert r["packets"]["dropped"] == 0


@pytest.mark.slow
def test_killing_one_agent_process_the_other_finishes(tmp_path: Path):
    domain = _domain(5)
    fleet = _fleet(tmp_path, domain)
    server = subprocess.Popen(
        [
            *CLI,
            "twin",
            "serve",
            "--agents",
            "2",
            "--bricks-per-area",
            "1",
            "--domain",
            str(domain),
            "--camera-rate",
            "0",
            "--result",
            str(tmp_path / "serve.json"),
            "--exit-when-done",
            "--tick-timeout",
            "2.0",
        ],
        env=ENV,
        stdout=subprocess.PIPE,
        text=True,
    )
    survivor = _agent(fleet, tmp_path, "locobot1")
    victim = _agent(fleet, tmp_path, "locobot2")
    assert server.stdout is not None
    for line in server.stdout:  # "tick N t=... agents=2", every 100 ticks
        if line.startswith("tick ") and int(line.split()[1]) >= 1000:
            break
    assert victim.poll() is None  # 50 s simulated: mid-run (the mission takes 3,500+ ticks)
    victim.send_signal(signal.SIGKILL)  # no clean-up at all: the twin's timeout stops its base
    lines = server.stdout.read()  # drain until the server exits
    codes = _finish([server, survivor], timeout=900)
    assert "agents=1" in lines  # the lock-step went on without the killed agent
    assert codes == [0, 0]
    served = json.loads((tmp_path / "serve.json").read_text())
    assert served["agents_done"]["locobot1"] and not served["agents_done"]["locobot2"]
    assert [r["robot"] for r in served["removed"]] == ["locobot2"]  # parked, its brick freed
    assert served["stopped"] == "all agents done"
    assert {a: sorted(c) for a, c in served["area_counts"].items()} == {
        "area1": ["red"],
        "area2": ["yellow"],
        "area3": ["green"],
        "area4": ["white"],
    }


@pytest.mark.slow
def test_camera_perception_runs_over_dds(tmp_path: Path):
    """The real robots' perception level (AprilTags, the brick detector, depth) on the served
    twin's images: it ticks every control period, aims the camera and drives."""
    domain = _domain(6)
    fleet = _fleet(tmp_path, domain)
    server = _serve(tmp_path, domain, 1, "--duration", "6", "--camera-rate", "5")
    agent = _agent(fleet, tmp_path, "locobot1", "--perception", "camera", "--server-timeout", "5")
    _finish([server], timeout=300)
    _finish([agent], timeout=60)
    mine = json.loads((tmp_path / "locobot1.json").read_text())
    assert mine["perception"] == "camera" and mine["ticks"] == 120
    assert mine["commands_sent"]["pan_tilts"] > 0 and mine["commands_sent"]["twists"] > 0
