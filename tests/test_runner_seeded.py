"""Pinned seeded runs of the flat world: ticks, deliveries, replans and a digest of the final
world state (every robot's position and every brick's place, to 1e-9 m).

The values were computed by running the code; a speed-up of the runner, the flat world, the
executive or the radio must leave them identical (same seed, same run). A change that is
meant to change results (e.g. the flat world's kinematics) re-pins them and says why in its
commit. Pinned after the crowding fix of issue 15 (the field's stuck robots detour away from
their neighbours rather than to a random side): see docs/experiments.md.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any

import pytest

from pgswarm.runner import RunOptions, RunResult, run

# name: (options, pinned fingerprint)
CASES: dict[str, tuple[dict[str, Any], dict[str, Any]]] = {
    "scalability-4": (
        {"agents": 4, "seed": 0, "bricks_per_area": 16},
        {
            "outcome": "completed",
            "ticks": 7284,
            "deliveries": 64,
            "replans": 6,
            "agents_final": 4,
            "state": "0566b051f5d9cc3d",
        },
    ),
    "scalability-16": (
        {"agents": 16, "seed": 1, "bricks_per_area": 16},
        {
            "outcome": "completed",
            "ticks": 2066,
            "deliveries": 64,
            "replans": 7,
            "agents_final": 16,
            "state": "c6a0fa812086b332",
        },
    ),
    "scalability-64": (
        {"agents": 64, "seed": 2, "bricks_per_area": 16},
        {
            "outcome": "completed",
            "ticks": 3177,
            "deliveries": 64,
            "replans": 11,
            "agents_final": 64,
            "state": "da891a6e88b970fb",
        },
    ),
    "robustness-churn": (
        {"agents": 16, "seed": 3, "bricks_per_area": 16, "events": ("churn:500:4-64:x2",)},
        {
            "outcome": "completed",
            "ticks": 1954,
            "deliveries": 64,
            "replans": 5,
            "agents_final": 32,
            "state": "203655fcfe2f73e9",
        },
    ),
    "adaptability-step3": (
        {"agents": 32, "seed": 4, "bricks_per_area": 16, "events": ("remove-red@step3+200",)},
        {
            "outcome": "completed",
            "ticks": 4802,
            "deliveries": 152,
            "replans": 32,
            "agents_final": 32,
            "state": "5bf18c83f31a7824",
        },
    ),
}


def fingerprint(result: RunResult) -> dict[str, Any]:
    """What the pins compare: the run's end and a digest of the world's final state."""
    world = result.world_state
    assert world is not None
    pos = sorted((k, round(x, 9), round(y, 9)) for k, (x, y) in world.positions().items())
    bricks = [(c, round(x, 9), round(y, 9), where) for c, x, y, where in world.bricks()]
    digest = hashlib.sha256(json.dumps([pos, bricks]).encode()).hexdigest()[:16]
    return {
        "outcome": result.outcome,
        "ticks": result.ticks,
        "deliveries": result.deliveries_total,
        "replans": result.replans,
        "agents_final": result.agents_final,
        "state": digest,
    }


@pytest.mark.parametrize("name", list(CASES))
def test_seeded_run_is_pinned(name: str) -> None:
    opts, pinned = CASES[name]
    result = run(RunOptions("brick_layering", **opts))
    assert fingerprint(result) == pinned


def test_churn_periods_are_pinned() -> None:
    opts, _ = CASES["robustness-churn"]
    result = run(RunOptions("brick_layering", **opts))
    assert [(p["agents"], p["deliveries"], p["end"] - p["start"]) for p in result.periods] == [
        (16, 16, 500),
        (32, 16, 500),
        (16, 16, 500),
        (32, 16, 454),
    ]


@pytest.mark.slow
@pytest.mark.parametrize(("agents", "ticks"), [(4, 17218), (64, 3831)])
def test_paper_size_run_is_pinned(agents: int, ticks: int) -> None:
    result = run(RunOptions("brick_layering", agents=agents, seed=0))
    assert (result.outcome, result.ticks, result.deliveries_total) == ("completed", ticks, 256)
