"""The summary is computed from the rows alone: statistics, speedups, pooled rates, ratios."""

from __future__ import annotations

import statistics

import pytest

from pgswarm.experiments.specs import spec
from pgswarm.experiments.summary import format_table, summarise


def _row(
    exp: str,
    world: str,
    treatment: str,
    outcome: str = "completed",
    ticks: int = 0,
    periods: str = "",
    bpm: str = "",
) -> dict[str, str]:
    return {
        "experiment": exp,
        "world": world,
        "treatment": treatment,
        "outcome": outcome,
        "ticks": str(ticks),
        "sim_s": str(ticks * (0.05 if world == "twin" else 0.2)),
        "periods": periods,
        "bricks_per_min": bpm,
    }


def test_times_count_completed_runs_only() -> None:
    s = spec("scalability", "flat", [4, 64])
    rows = [
        _row("scalability", "flat", "4", ticks=20_000, bpm="1.0"),
        _row("scalability", "flat", "4", ticks=26_000, bpm="3.0"),
        _row("scalability", "flat", "4", "tick_limit", ticks=100_000),
        _row("scalability", "flat", "64", ticks=4_000),
        _row("adaptability", "flat", "4", ticks=1),  # another experiment's row: ignored
    ]
    g4, g64 = summarise(s, rows)
    assert (g4.runs, g4.completed, g4.n) == (3, 2, 2)
    assert g4.mean == 23_000 and g4.median == 23_000
    assert g4.std == pytest.approx(statistics.stdev([20_000, 26_000]))
    assert g4.value == 23_000 and g4.paper == 23_537 and g4.ratio == pytest.approx(23_000 / 23_537)
    assert g4.outcomes == "completed 2, tick_limit 1" and g4.bricks_per_min == 2.0
    assert g64.std is None and g64.ratio == pytest.approx(4_000 / 3_643)
    table = format_table(s, [g4, g64])
    assert "23,537" in table and "0.98" in table


def test_twin_speedup_is_median_over_median() -> None:
    s = spec("scalability", "twin", [1, 2])
    rows = [_row("scalability", "twin", "1", ticks=t) for t in (12_000, 14_000, 13_000)]
    rows += [_row("scalability", "twin", "2", ticks=t) for t in (6_500, 7_000)]
    g1, g2 = summarise(s, rows)
    assert g1.median == pytest.approx(13_000 * 0.05 / 60)
    assert g1.value == pytest.approx(1.0) and g2.value == pytest.approx(13_000 / 6_750)
    assert g2.ratio == pytest.approx(13_000 / 6_750 / 1.87)


def test_robustness_pools_periods_by_agent_count() -> None:
    s = spec("robustness", "twin")
    rows = [
        _row(
            "robustness",
            "twin",
            s.treatments[0].label,
            "tick_limit",
            periods="3:2:2400;4:3:2400;3:1:1200;1:0:100",
        ),
        _row("robustness", "twin", s.treatments[0].label, "refused"),  # ran nothing
    ]
    groups = {g.group: g for g in summarise(s, rows)}
    three = groups["3"]
    assert three.runs == 1 and three.completed == 0
    # 3 bricks in 3,600 ticks of 50 ms = 3 min: 1 brick per minute
    assert three.value == pytest.approx(1.0)
    assert three.samples == pytest.approx([1.0, 1.0])  # 2 in 2 min; 1 in 1 min (half period)
    assert groups["4"].value == pytest.approx(1.5) and groups["4"].ratio == pytest.approx(
        1.5 / 1.26
    )
    assert groups["1"].runs == 1 and groups["1"].n == 0  # a 5 s stub: no rate
    assert groups["1"].value is None and groups["1"].ratio is None
    assert groups["2"].runs == 0 and groups["2"].value is None
