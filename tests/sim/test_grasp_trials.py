"""The trial engine: Wilson interval, seeded determinism, outcome bookkeeping."""

from __future__ import annotations

import math

import pytest

from pgswarm.errors import ConfigError
from pgswarm.sim.grasp_trials import FAILURE_MODES, TrialRunner, run_batch, wilson_interval

Z = 1.959964


def test_wilson_interval_closed_forms() -> None:
    # All successes: lower bound n / (n + z^2); none: upper bound z^2 / (n + z^2).
    low, high = wilson_interval(10, 10)
    assert low == pytest.approx(10 / (10 + Z * Z))
    assert high == 1.0  # exactly: a rate of 1 must lie inside its interval
    assert wilson_interval(200, 200)[1] == 1.0
    low, high = wilson_interval(0, 10)
    assert low == 0.0
    assert high == pytest.approx(Z * Z / (10 + Z * Z))
    # Symmetric in successes and failures, and it narrows with n.
    a = wilson_interval(37, 50)
    b = wilson_interval(13, 50)
    assert a[0] == pytest.approx(1 - b[1]) and a[1] == pytest.approx(1 - b[0])
    assert a[0] < 37 / 50 < a[1]
    wide, narrow = wilson_interval(9, 10), wilson_interval(90, 100)
    assert narrow[1] - narrow[0] < wide[1] - wide[0]


def _key(outcome: object) -> dict[str, object]:
    data = dict(outcome.as_dict())  # type: ignore[attr-defined]
    data.pop("wall_time")
    return data


def test_same_seed_same_outcomes_in_any_order() -> None:
    first = TrialRunner(seed=11)
    a = [_key(first.run(i)) for i in (0, 1)]
    second = TrialRunner(seed=11)
    b1 = _key(second.run(1))
    b0 = _key(second.run(0))
    assert a == [b0, b1]
    other = _key(TrialRunner(seed=12).run(0))
    assert other["brick"] != a[0]["brick"]


def test_batch_bookkeeping() -> None:
    result = run_batch(2, seed=5)
    assert result.trials == 2
    assert tuple(result.failures) == FAILURE_MODES
    assert result.successes + sum(result.failures.values()) == 2
    low, high = result.wilson95
    assert low <= result.rate <= high
    assert len(result.outcomes) == 2
    for o in result.outcomes:
        assert o.sim_time > 2.0  # at least the hold
        if o.success:
            assert all(o.conditions.values())
            assert o.place_error is not None and o.place_error <= 0.015
        else:
            assert o.failure in FAILURE_MODES
    assert result.median_sim_time > 0 and math.isfinite(result.median_wall_time)
    data = result.as_dict(outcomes=False)
    assert "outcomes" not in data and data["wilson95"] == [low, high]


def test_bad_arguments() -> None:
    with pytest.raises(ConfigError, match="levels: 'camera', 'oracle', 'truth'"):
        TrialRunner(perception="lidar")
    with pytest.raises(ConfigError, match="positive integer"):
        run_batch(0)
