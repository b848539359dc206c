"""The sweep: seeds from a base seed, a run's row, refused and failed runs as rows, and an
interrupted sweep that keeps its finished rows."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import pgswarm.experiments.sweep as sweep_mod
import pgswarm.runner
from pgswarm.errors import ConfigError
from pgswarm.experiments.specs import Treatment, spec
from pgswarm.experiments.store import RunStore
from pgswarm.experiments.sweep import check_spec, jobs_for, run_job, run_seeds, sweep

SMALL = spec("scalability", "flat", [2, 3], layout="physical")


def test_seeds_are_derived_with_seed_sequence() -> None:
    seeds = run_seeds(7, 3)
    assert seeds == run_seeds(7, 3)  # deterministic
    assert seeds[:2] == run_seeds(7, 2)  # more runs extend fewer
    assert seeds[1] == int(np.random.SeedSequence([7, 1]).generate_state(1)[0])
    assert len(set(seeds)) == 3 and run_seeds(8, 3) != seeds


def test_jobs_skip_finished_pairs_seed_by_seed() -> None:
    seeds = run_seeds(0, 2)
    jobs = jobs_for(SMALL, seeds, done={("2", seeds[0])})
    assert [j.key for j in jobs] == [("3", seeds[0]), ("2", seeds[1]), ("3", seeds[1])]
    assert [j.run for j in jobs] == [0, 1, 1]


def test_a_run_gives_its_row() -> None:
    (job,) = jobs_for(SMALL, run_seeds(0, 1))[:1]
    row = run_job(job)
    assert row["outcome"] == "completed" and row["completed"] is True
    assert row["world_goal"] is True and row["bricks"] == 16
    assert row["sim_s"] == pytest.approx(row["ticks"] * 0.2)
    assert row["bricks_per_min"] == pytest.approx(16 / (row["sim_s"] / 60))
    assert row["treatment"] == "2" and row["agents"] == 2 and row["seed"] == job.seed
    assert row["layout"] == "physical" and row["fidelity"] == "flat"
    assert row["pgswarm_version"] and row["periods"] == ""


def test_robustness_rows_carry_their_periods() -> None:
    s = replace(spec("robustness", "flat", [2, 4], layout="physical"), period=100)
    s = replace(s, treatments=(Treatment("c", 3, ("churn:100:2-4",)),))
    row = run_job(jobs_for(s, [5])[0])
    periods = [p.split(":") for p in row["periods"].split(";")]
    assert sum(int(d) for _, d, _ in periods) == row["bricks"]
    assert sum(int(t) for _, _, t in periods) == row["ticks"]
    assert {int(a) for a, _, _ in periods} <= {2, 3, 4}


def test_a_refused_run_is_a_row_and_an_error_too(monkeypatch: pytest.MonkeyPatch) -> None:
    job = jobs_for(SMALL, [1])[0]

    def refuse(opts: Any, progress: Any = None) -> Any:
        raise ConfigError("the twin world cannot add agents during a run", key="--events")

    monkeypatch.setattr(pgswarm.runner, "run", refuse)
    row = run_job(job)
    assert row["outcome"] == "refused" and row["completed"] is False
    assert "cannot add agents" in row["message"]

    def boom(opts: Any, progress: Any = None) -> Any:
        raise RuntimeError("bad\nthing")

    monkeypatch.setattr(pgswarm.runner, "run", boom)
    row = run_job(job)
    assert row["outcome"] == "error" and row["message"] == "RuntimeError: bad; thing"


def test_an_interrupted_sweep_keeps_its_finished_rows(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    store = RunStore(tmp_path)
    store.open(SMALL.config())
    jobs = jobs_for(SMALL, run_seeds(0, 2))
    calls = []

    def fake(job: Any, progress: Any = None) -> dict[str, Any]:
        calls.append(job.key)
        if len(calls) == 3:
            raise KeyboardInterrupt
        return {
            "experiment": SMALL.name,
            "world": "flat",
            "treatment": job.treatment.label,
            "seed": job.seed,
            "outcome": "completed",
        }

    monkeypatch.setattr(sweep_mod, "run_job", fake)
    with pytest.raises(KeyboardInterrupt):
        sweep(jobs, store)
    assert [(r["treatment"], int(r["seed"])) for r in store.rows()] == [j.key for j in jobs[:2]]
    # a run the runner ended as 'interrupted' (Ctrl-C inside it) writes no row either
    calls.clear()
    monkeypatch.setattr(
        sweep_mod,
        "run_job",
        lambda job, progress=None: {
            "treatment": job.treatment.label,
            "seed": job.seed,
            "outcome": "interrupted",
        },
    )
    with pytest.raises(KeyboardInterrupt):
        sweep(jobs[2:], store)
    assert len(store.rows()) == 2


def test_check_spec_refuses_what_every_run_would() -> None:
    check_spec(spec("adaptability", "twin"))  # cheap: built in the flat world
    with pytest.raises(ConfigError, match="layouts: 'large', 'physical'"):
        check_spec(spec("scalability", "flat", [2], layout="tiny"))
    with pytest.raises(ConfigError, match="beyond the run's --max-ticks"):
        check_spec(spec("robustness", "flat", max_ticks=100))


def _comparable(rows: list[dict[str, str]]) -> list[tuple[tuple[str, str], ...]]:
    """The rows without their wall times, in (treatment, seed) order."""
    return sorted(tuple(sorted((k, v) for k, v in r.items() if k != "wall_s")) for r in rows)


def test_an_unknown_engine_or_a_local_address_is_refused(tmp_path: Path) -> None:
    store = RunStore(tmp_path / "e")
    store.open(SMALL.config())
    with pytest.raises(ConfigError, match="engines: 'local', 'ray'"):
        sweep([], store, engine="dask")
    with pytest.raises(ConfigError, match="needs --engine ray"):
        sweep([], store, address="auto")


def test_the_ray_engine_gives_the_local_engines_rows(tmp_path: Path) -> None:
    """A local Ray instance with 2 CPUs runs a tiny sweep: the same rows as the local engine
    (wall times aside)."""
    pytest.importorskip("ray")
    import ray

    jobs = jobs_for(SMALL, run_seeds(3, 2))
    local, remote = RunStore(tmp_path / "local"), RunStore(tmp_path / "ray")
    for store in (local, remote):
        store.open(SMALL.config())
    assert sweep(jobs, local, workers=1) == 4
    assert not ray.is_initialized()
    assert sweep(jobs, remote, workers=2, engine="ray") == 4
    assert not ray.is_initialized()  # the instance it started is shut down again
    assert _comparable(remote.rows()) == _comparable(local.rows())
    assert {r["outcome"] for r in remote.rows()} == {"completed"}
