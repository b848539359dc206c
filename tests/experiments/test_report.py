"""The report of a sweep folder: the spec rebuilt from the folder, CIs, ratios against the
paper, and every output file (figures, parquet) written from runs.csv alone."""

from __future__ import annotations

import random
import statistics
from pathlib import Path

import pytest

from pgswarm.errors import InputError
from pgswarm.experiments.report import (
    OUTPUTS,
    Ratio,
    ratios,
    spec_from_folder,
    write_report,
)
from pgswarm.experiments.specs import spec
from pgswarm.experiments.store import RunStore
from pgswarm.experiments.summary import summarise


def _folder(
    tmp_path: Path, name: str, world: str = "flat", sub: str = "", **over: object
) -> RunStore:
    sp = spec(name, world, **over)  # type: ignore[arg-type]
    store = RunStore(tmp_path / f"{name}_{world}{sub}")
    store.open({**sp.config(), "base_seed": 0})
    return store


def _row(store: RunStore, treatment: str, agents: int, seed: int, **cells: object) -> None:
    config = store.config()
    store.append(
        {
            "experiment": config["experiment"],
            "world": config["world"],
            "treatment": treatment,
            "agents": agents,
            "seed": seed,
            "run": seed,
            "outcome": "completed",
            "completed": True,
            **cells,
        }
    )


def _scalability(tmp_path: Path, means: dict[int, float]) -> RunStore:
    store = _folder(tmp_path, "scalability")
    rng = random.Random(4)
    for n, mean in means.items():
        for seed in range(6):
            _row(store, str(n), n, seed, ticks=round(rng.gauss(mean, mean / 20)))
    return store


def test_the_spec_is_rebuilt_from_the_folder(tmp_path: Path) -> None:
    store = _scalability(tmp_path, {4: 20_000, 16: 8000, 64: 4000})
    sp = spec_from_folder(store.folder)
    assert [t.label for t in sp.treatments] == ["4", "16", "64"] and sp.paper["4"] == 23_537
    rob = _folder(tmp_path, "robustness")
    label = spec("robustness", "flat").treatments[0].label
    _row(rob, label, 16, 1, periods="16:10:500;32:20:500")
    assert spec_from_folder(rob.folder) == spec("robustness", "flat")
    small = _folder(tmp_path, "robustness", sub="_small", agents=[2, 3, 5], layout="physical")
    label = spec("robustness", "flat", [2, 3, 5], layout="physical").treatments[0].label
    _row(small, label, 3, 1, periods="3:5:500")
    assert spec_from_folder(small.folder).groups == ("2", "3", "4", "5")
    adapt = _folder(tmp_path, "adaptability", agents=[4], layout="physical")
    for k in (2, 3, 4):
        _row(adapt, f"step{k}", 4, 1, ticks=900 + k)
    assert spec_from_folder(adapt.folder) == spec("adaptability", "flat", [4], layout="physical")
    with pytest.raises(InputError, match=r"runs\.csv and experiment\.json"):
        spec_from_folder(tmp_path / "nothing")


def test_ratios_are_ours_beside_the_papers(tmp_path: Path) -> None:
    store = _scalability(tmp_path, {4: 20_000, 16: 8000, 64: 4000})
    sp = spec_from_folder(store.folder)
    groups = summarise(sp, store.rows())
    (r,) = ratios(sp, groups)
    mean = {g.group: g.mean for g in groups}
    assert r.ours == pytest.approx(mean["4"] / mean["64"]) and 4.5 < r.ours < 5.5
    assert r.paper == pytest.approx(6.461, abs=1e-3)
    assert r.relative == pytest.approx(r.ours / r.paper)
    assert Ratio("x", None, 2.0).relative is None
    assert ratios(spec("scalability", "twin"), groups) == []  # the paper's ratios are flat only


def test_the_adaptability_and_robustness_ratios() -> None:
    from pgswarm.experiments.summary import Group

    def g(label: str, value: float) -> Group:
        return Group(
            "x",
            "flat",
            label,
            1,
            1,
            "",
            "",
            1,
            None,
            value,
            None,
            "",
            value,
            None,
            None,
            None,
            [value],
        )

    adapt = ratios(spec("adaptability"), [g("step2", 100.0), g("step3", 130.0), g("step4", 150.0)])
    assert [(r.ours, round(r.paper, 3)) for r in adapt] == [(1.3, 1.196), (1.5, 1.365)]
    (rob,) = ratios(spec("robustness"), [g("4", 10.0), g("64", 30.0)])
    assert rob.ours == 3.0 and round(rob.paper, 2) == 3.96


def test_the_report_writes_every_output_from_the_rows(tmp_path: Path) -> None:
    import pyarrow.parquet as pq
    from PIL import Image
    from scipy import stats

    store = _scalability(tmp_path, {4: 20_000, 8: 12_000, 16: 8000, 32: 5000, 64: 4000})
    report = write_report(store.folder, wall_s=1.5)
    for name in OUTPUTS:
        assert (store.folder / name).is_file(), name
    assert Image.open(store.folder / "figure.png").format == "PNG"
    assert (store.folder / "figure.svg").read_text().lstrip().startswith("<?xml")
    assert pq.read_table(store.folder / "runs.parquet").num_rows == 30
    g4 = next(g for g in report.groups if g.group == "4")
    ticks = [float(r["ticks"]) for r in store.rows() if r["treatment"] == "4"]
    low, high = stats.t.interval(0.95, len(ticks) - 1, statistics.fmean(ticks), stats.sem(ticks))
    assert (g4.ci95_low, g4.ci95_high) == (pytest.approx(low), pytest.approx(high))
    assert [t.pair for t in report.tests] == ["4 vs 8", "8 vs 16", "16 vs 32", "32 vs 64"]
    assert all(t.significant for t in report.tests)  # 6 runs each, means far apart
    assert "steps(4) / steps(64): ours 5." in report.text and "paper 6.461" in report.text
    assert (store.folder / "report.txt").read_text().strip() == report.text.strip()
    assert "wall time 1.5 s" in report.text
