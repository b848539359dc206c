"""The twin speed benchmark still runs and its profile table adds up (a tiny budget: 1 s
simulated, oracle only; the real run is ``benchmarks/bench_twin_speed.py``). Nothing here times
anything: speed goals are the benchmark's printed ratios."""

from __future__ import annotations

from collections.abc import Callable
from types import ModuleType

import pytest


def test_bench_twin_speed_table_adds_up(benchmark_module: Callable[[str], ModuleType]) -> None:
    pytest.importorskip("mujoco")
    bench = benchmark_module("bench_twin_speed")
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
