"""The twin speed benchmark still runs and its profile table adds up (a tiny budget: 1 s
simulated, oracle only; the real run is ``benchmarks/bench_twin_speed.py``). Nothing here times
anything: speed goals are the benchmark's printed ratios."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

import pytest

BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_twin_speed.py"


def _bench() -> ModuleType:
    spec = importlib.util.spec_from_file_location("bench_twin_speed", BENCH)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    try:
        spec.loader.exec_module(module)
    finally:
        sys.modules.pop(spec.name, None)
    return module


def test_bench_twin_speed_table_adds_up() -> None:
    pytest.importorskip("mujoco")
    bench = _bench()
    from pgswarm.executive import Agent
    from pgswarm.sim.scene import Scene

    originals = (Agent.tick, Scene.step)
    lines: list[str] = []
    result = bench.bench_level("oracle", 1.0, seed=0, emit=lines.append)
    assert (Agent.tick, Scene.step) == originals  # the timers are taken out again
    assert result["plain"].ticks == result["timed"].ticks == 20
    assert result["plain"].state == result["timed"].state  # timing changes nothing in the run
    assert result["rtf"] > 0 and result["ratio"] > 0
    rows = {name: (s, share) for name, s, share, _, _ in result["rows"]}
    assert set(bench.COMPONENTS) <= set(rows)
    assert all(s >= -1e-9 and share >= -1e-6 for s, share in rows.values())
    shares = sum(rows[c][1] for c in bench.COMPONENTS)
    assert shares == pytest.approx(100.0, abs=0.01)
    assert rows["physics"][0] > 0 and rows["executive"][0] > 0
    assert any("physics" in line for line in lines)
