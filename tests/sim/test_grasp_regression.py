"""Grasp-success regression: a small seeded batch must not fall below the committed baseline.

benchmarks/baselines/grasp.json comes from a real run (``benchmarks/bench_grasp.py --trials 200
--seed 0 --write-baseline``). This test runs a different seeded batch of TRIALS trials (the same
physics, randomisation and criteria) and fails when its success rate is below the baseline's 95%
Wilson lower bound. Seeded, so it is deterministic: a failure means the skills, the model or
the twin changed for the worse (or the baseline is stale: re-run the benchmark and commit it).
"""

from __future__ import annotations

import json
from pathlib import Path

from pgswarm.sim.grasp_trials import FAILURE_MODES, run_batch

BASELINE = Path(__file__).resolve().parents[2] / "benchmarks" / "baselines" / "grasp.json"
TRIALS = 16
SEED = 2026


def test_baseline_file_is_a_real_run() -> None:
    base = json.loads(BASELINE.read_text())
    assert base["benchmark"] == "grasp" and base["perception"] == "oracle"
    assert base["trials"] >= 100
    assert base["successes"] + sum(base["failures"].values()) == base["trials"]
    assert set(base["failures"]) == set(FAILURE_MODES)
    low, high = base["wilson95"]
    assert low <= base["rate"] == base["successes"] / base["trials"] <= high
    assert "commit" not in json.dumps(base["metadata"]).lower()


def test_seeded_batch_not_below_baseline_lower_bound() -> None:
    base = json.loads(BASELINE.read_text())
    lower = base["wilson95"][0]
    result = run_batch(TRIALS, seed=SEED)
    failed = [(o.index, o.failure, o.detail) for o in result.outcomes if not o.success]
    assert result.rate >= lower, (
        f"grasp success {result.rate:.1%} ({result.successes}/{TRIALS}, seed {SEED}) below the "
        f"baseline's lower bound {lower:.1%}; failures: {failed}"
    )
