"""`pgswarm agent` processes against `pgswarm twin serve`, talking only over loopback DDS.

Default suite: one robot for 200 control ticks over DDS drives the same trajectory as the
in-process twin run of the same seed (lock-step, oracle perception, same seeds); one agent
process completes the mission (one brick per row) as the in-process run does; the lock-step
inbox hears the same packets whatever their arrival timing. Slow: the parity runs (the same seed
twice over DDS, each process with another PYTHONHASHSEED, is the same run tick for tick; serve +
2 agent processes complete Brick Layering with one brick per row at a rate like the in-process
runs' over seeds 0-2) and a run where one agent process is killed mid-run and the other finishes
the mission. Also: a fleet without the key refuses to start.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml

from pgswarm.cli import main
from pgswarm.commands.agent import _LockstepInbox
from pgswarm.comms.secure import Packet
from pgswarm.runner import RunOptions, run

HARDWARE = Path(__file__).resolve().parents[2] / "hardware"
ENV = {**os.environ, "MUJOCO_GL": "egl", "OMP_NUM_THREADS": "1", "OMP_WAIT_POLICY": "PASSIVE"}
CLI = [sys.executable, "-m", "pgswarm.cli"]


def _domain(offset: int) -> int:
    return 100 + (os.getpid() * 7 + offset) % 130


def _env(hash_seed: str | None) -> dict[str, str]:
    return ENV if hash_seed is None else {**ENV, "PYTHONHASHSEED": hash_seed}


def _agent(
    fleet: Path, tmp_path: Path, robot: str, *extra: str, hash_seed: str | None = None
) -> subprocess.Popen[bytes]:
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
        env=_env(hash_seed),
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


def test_one_robot_over_dds_drives_as_in_process(
    tmp_path: Path, twin_fleet: Callable[..., Path], serve_twin: Callable[..., Any]
):
    domain = _domain(1)
    fleet = twin_fleet(tmp_path, domain)
    server = serve_twin(tmp_path, domain, 1, "--duration", "10", env=ENV)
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


def test_one_agent_process_completes_the_mission_as_in_process(
    tmp_path: Path, twin_fleet: Callable[..., Path], serve_twin: Callable[..., Any]
):
    """The parity case of the default suite: serve + one agent process (one brick per row,
    seed 0) complete Brick Layering, and so does the in-process twin run of the same seed: the
    same bricks in the same rows, the same deliveries in order, times within a factor of 1.5
    (one robot: no neighbour poses or radio in the loop; what differs is the served twin's
    lock-step and its sensor path)."""
    domain = _domain(2)
    fleet = twin_fleet(tmp_path, domain)
    server = serve_twin(tmp_path, domain, 1, "--exit-when-done", env=ENV)
    agent = _agent(fleet, tmp_path, "locobot1")
    assert _finish([server, agent], timeout=300) == [0, 0]
    served = json.loads((tmp_path / "serve.json").read_text())
    mine = json.loads((tmp_path / "locobot1.json").read_text())
    local = run(RunOptions("brick_layering", world="twin", agents=1, bricks_per_area=1, seed=0))
    print("over DDS", mine["ticks"], mine["deliveries"], "in-process", local.ticks)
    assert local.completed and mine["done"] and served["stopped"] == "all agents done"
    assert served["area_counts"] == local.area_counts
    assert [d["area"] for d in mine["deliveries"]] == [
        d.area
        for d in local.world_state.deliveries  # type: ignore[union-attr]
    ]
    assert 1 / 1.5 <= mine["ticks"] / local.ticks <= 1.5


def test_an_agent_without_the_fleet_key_does_not_start(
    tmp_path: Path, twin_fleet: Callable[..., Path]
):
    fleet = twin_fleet(tmp_path, _domain(2))
    data = yaml.safe_load(fleet.read_text())
    data["key_file"] = str(tmp_path / "missing.key")
    fleet.write_text(yaml.safe_dump(data))
    assert main(["agent", "--hardware", str(fleet), "--robot", "locobot1"]) == 1


def test_make_key_and_fleet_checks_before_any_dds(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], twin_fleet: Callable[..., Path]
):
    key = tmp_path / "new" / "fleet.key"
    assert main(["agent", "--make-key", str(key)]) == 0
    assert key.stat().st_mode & 0o777 == 0o600 and len(bytes.fromhex(key.read_text())) == 32
    assert main(["agent", "--make-key", str(key)]) == 1  # never overwritten
    fleet = twin_fleet(tmp_path, _domain(7))
    data = yaml.safe_load(fleet.read_text())
    data["arena"]["size"] = [3.0, 2.0]
    fleet.write_text(yaml.safe_dump(data))
    capsys.readouterr()
    assert main(["agent", "--hardware", str(fleet), "--robot", "locobot1"]) == 1
    assert "key 'arena.size'" in capsys.readouterr().err
    assert main(["agent", "--hardware", str(fleet), "--robot", "locobot7"]) == 1
    assert main(["agent", "--robot", "locobot1"]) == 1  # no fleet file


class _NoTicks:
    """A DDS node stand-in whose tick topic stays silent (no peer to wait for)."""

    def reader(self, *_args: object, **_kw: object) -> _NoTicks:
        return self

    def take(self, N: int = 256) -> list[object]:  # N: cyclonedds' keyword
        return []


class _Port:
    """A SecurePort stand-in: packets arrive when the test says, the pose is set by the test."""

    def __init__(self) -> None:
        self.here = (0.0, 0.0)
        self.now = 0.0
        self.arriving: list[Packet] = []
        self.poses: dict[str, tuple[float, float, float, float]] = {}
        self.sent: list[object] = []

    def pose(self) -> tuple[float, float, float, float]:
        return (*self.here, 0.0, self.now)

    def receive_packets(self) -> list[Packet]:
        out, self.arriving = self.arriving, []
        for p in out:
            assert p.pose is not None
            self.poses[p.sender] = p.pose
        return out

    def send(self, msg: object) -> None:
        self.sent.append(msg)


def _heard(early: bool) -> list[list[str]]:
    """Ticks t0 = 1.0 s and t1 = 1.05 s of an agent that moves from (0, 0) to (0.3, 0) between
    them; three peers' packets stamped t0 arrive during its gather of t0 (``early``: the peers
    ran ahead, as DDS timing allows) or of t1. Returns the messages handed over at each tick."""
    port = _Port()
    inbox = _LockstepInbox(port, _NoTicks(), "pgswarm/tick", {}, "locobot1", radio_range=1.0)
    t0, t1 = 1.0, 1.05
    packets = [  # (x, y) at t0: 0.95 m away at t0, 1.25 m at t1 | 1.2 m, then 0.9 m | 0.5 m
        Packet("locobot3", 5, "near", (-0.95, 0.0, 0.0, t0)),
        Packet("locobot2", 9, "far", (1.2, 0.0, 0.0, t0)),
        Packet("locobot0", 2, "close", (0.0, 0.5, 0.0, t0)),
    ]
    handed = []
    port.now = t0
    if early:
        port.arriving = list(packets)
    inbox.gather(t0, 0.05)
    handed.append(inbox.receive())
    inbox.send("mine at t0")  # the agent's tick: its own packet, with its pose of t0
    port.here, port.now = (0.3, 0.0), t1
    if not early:
        port.arriving = list(packets)
    inbox.gather(t1, 0.05)
    handed.append(inbox.receive())
    assert port.sent == ["mine at t0"] and inbox.timeouts == 0
    return handed  # type: ignore[return-value]


def test_lockstep_inbox_hears_the_same_whatever_the_packets_timing():
    """The cause of the DDS parity runs that differed (3,497 vs 3,303 ticks): the radio range
    was judged when a packet arrived, against the receiver's pose of that moment, and a peer's
    packet of tick t arrives either while the receiver still gathers tick t or at tick t + 1.
    Now the range is judged when the packet is due, between the two agents' poses of the
    packet's tick (as the in-process radio: both positions of one tick), so it is the same."""
    on_time, early = _heard(early=False), _heard(early=True)
    assert on_time == early
    # Nothing of tick t0 before t1; then the peers in range at t0, in sender order.
    assert on_time == [[], ["close", "near"]]


def _dds_run(
    twin_fleet: Callable[..., Path],
    serve_twin: Callable[..., Any],
    out: Path,
    offset: int,
    seed: int,
    hash_seeds: tuple[str, str, str],
) -> tuple[dict[str, Any], list[dict[str, Any]]]:
    """Serve + 2 agent processes (radio range 1 m) of ``seed`` on DDS domain ``_domain(offset)``
    until all are done; ``hash_seeds``: the PYTHONHASHSEED of the server and of each agent
    process. Returns the server's and the agents' summaries."""
    out.mkdir()
    domain = _domain(offset)
    fleet = twin_fleet(out, domain)
    s = str(seed)
    server = serve_twin(out, domain, 2, "--exit-when-done", "--seed", s, env=_env(hash_seeds[0]))
    agents = [
        _agent(fleet, out, f"locobot{i}", "--radio-range", "1.0", "--seed", s, hash_seed=h)
        for i, h in ((1, hash_seeds[1]), (2, hash_seeds[2]))
    ]
    assert _finish([server, *agents], timeout=600) == [0, 0, 0]
    served = json.loads((out / "serve.json").read_text())
    results = [json.loads((out / f"locobot{i}.json").read_text()) for i in (1, 2)]
    return served, results


# What of an agent's summary is the run itself (not wall-clock figures).
_SAME_RUN = ("done", "ticks", "time", "plan", "epoch", "replans", "deliveries", "outcome")


@pytest.mark.slow
def test_parity_two_agent_processes_complete_as_in_process(
    tmp_path: Path, twin_fleet: Callable[..., Path], serve_twin: Callable[..., Any]
):
    """Serve + 2 agent processes on loopback, lock-stepped, against the in-process twin runs.

    1. The same seed twice over DDS, every process with another PYTHONHASHSEED: the same run,
       tick for tick (ticks, final poses to the micrometre, every delivery's tick, plans,
       replans), and no lock-step wait ran out (a late packet would be heard a tick late)
       but the one an agent spends on a peer that finished before it and left.
    2. Seeds 0-2 over DDS against in-process: compared as rates, not seed by seed. One seed's
       outcome is one draw (the two differ in the neighbour poses: packets of estimates versus
       the world's truth, and in the bumper, and a small difference grows as between seeds).
       Both complete at least 2 of the 3; on the seeds both complete, the same bricks in the
       same rows and time within a factor of 2. Measured last (the twin's code moves these):
       DDS 3,440 / 5,780 / 4,747 ticks for seeds 0 / 1 / 2, in-process 4,108 / 5,583 / 4,675,
       all complete (at stop 20 in-process seed 0 ended goal_not_held).
    """
    seeds = (0, 1, 2)
    dds = {
        k: _dds_run(twin_fleet, serve_twin, tmp_path / f"seed{k}", 10 + k, k, ("11", "12", "13"))
        for k in seeds
    }
    again, again_results = _dds_run(
        twin_fleet, serve_twin, tmp_path / "seed0-again", 20, 0, ("21", "22", "23")
    )
    served, results = dds[0]
    print("DDS ticks", {k: v[0]["ticks"] for k, v in dds.items()}, "again", again["ticks"])
    assert again["ticks"] == served["ticks"] and again["robot_poses"] == served["robot_poses"]
    assert again["area_counts"] == served["area_counts"]
    for r, r2 in zip(results, again_results, strict=True):
        assert {k: r[k] for k in _SAME_RUN} == {k: r2[k] for k in _SAME_RUN}
    for served_k, results_k in [*dds.values(), (again, again_results)]:
        assert served_k["stopped"] == "all agents done"
        for r in results_k:
            # A peer that finished first and left costs the other one wait (by design); any
            # other wait that ran out would hand a packet a tick late.
            outlived = any(o["ticks"] < r["ticks"] for o in results_k if o is not r)
            assert r["lockstep_timeouts"] <= int(outlived) and r["watchdog_stops"] == 0
            assert r["packets"]["dropped"] == 0 and r["packets"]["by_reason"]["forged"] == 0

    goal = {
        "area1": {"red": 1},
        "area2": {"yellow": 1},
        "area3": {"green": 1},
        "area4": {"white": 1},
    }
    local = {
        k: run(RunOptions("brick_layering", world="twin", agents=2, bricks_per_area=1, seed=k))
        for k in seeds
    }
    print("in-process", {k: (r.outcome, r.ticks) for k, r in local.items()})
    dds_done = [k for k in seeds if all(r["done"] for r in dds[k][1])]
    local_done = [k for k in seeds if local[k].completed]
    assert all(dds[k][0]["area_counts"] == goal for k in dds_done)
    assert len(dds_done) >= 2 and len(local_done) >= 2
    both = [k for k in seeds if k in dds_done and k in local_done]
    assert both
    for k in both:
        assert dds[k][0]["area_counts"] == local[k].area_counts
        assert 0.5 <= dds[k][0]["ticks"] / local[k].ticks <= 2.0
        assert sum(r["deliveries_total"] for r in dds[k][1]) >= 3


@pytest.mark.slow
def test_killing_one_agent_process_the_other_finishes(
    tmp_path: Path, twin_fleet: Callable[..., Path]
):
    domain = _domain(5)
    fleet = twin_fleet(tmp_path, domain)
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
def test_camera_perception_runs_over_dds(
    tmp_path: Path, twin_fleet: Callable[..., Path], serve_twin: Callable[..., Any]
):
    """The real robots' perception level (AprilTags, the brick detector, depth) on the served
    twin's images: it ticks every control period, aims the camera and drives."""
    domain = _domain(6)
    fleet = twin_fleet(tmp_path, domain)
    server = serve_twin(tmp_path, domain, 1, "--duration", "6", "--camera-rate", "5", env=ENV)
    agent = _agent(fleet, tmp_path, "locobot1", "--perception", "camera", "--server-timeout", "5")
    _finish([server], timeout=300)
    _finish([agent], timeout=60)
    mine = json.loads((tmp_path / "locobot1.json").read_text())
    assert mine["perception"] == "camera" and mine["ticks"] == 120
    assert mine["commands_sent"]["pan_tilts"] > 0 and mine["commands_sent"]["twists"] > 0
