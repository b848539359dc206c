"""The summary of a sweep, computed from its runs.csv rows only: per group, the runs, how
they ended, the measure's median, mean and standard deviation, the quantity the paper reports,
the paper's number and the ratio of ours to it.

Groups are the treatments (scalability, adaptability) or the agent counts of the churn periods
(robustness). Times to completion count completed runs only (outcome 'completed': the world
held the goal); delivery rates count every period of every run that ran (completed or not),
so a stalled swarm shows as a low rate rather than disappearing; periods shorter than half the
churn period (a run's last moments) are left out.
"""

from __future__ import annotations

import csv
import math
import statistics
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path

from pgswarm.experiments.specs import ExperimentSpec
from pgswarm.experiments.store import RETRIED, parse_periods

__all__ = ["Group", "ci95", "format_table", "summarise", "write_summary"]


@dataclass
class Group:
    """One summary row (one bar or box of the figure).

    samples: the values the statistics are over (runs' times, or periods' rates); value: the
    compared quantity (see :class:`ExperimentSpec`); ratio: value / paper; std: the samples'
    standard deviation (n - 1).
    """

    experiment: str
    world: str
    group: str
    runs: int
    completed: int
    outcomes: str
    measure: str
    n: int
    median: float | None
    mean: float | None
    std: float | None
    compared: str
    value: float | None
    paper: float | None
    ratio: float | None
    bricks_per_min: float | None
    samples: list[float]
    ci95_low: float | None = None
    """The mean's 95 % confidence interval (Student's t, n - 1 degrees of freedom): low end."""
    ci95_high: float | None = None
    """... and high end (None with fewer than two samples)."""


def _f(text: str) -> float | None:
    return float(text) if text not in ("", None) else None


def _measure(spec: ExperimentSpec, row: Mapping[str, str]) -> float | None:
    if row["outcome"] != "completed":
        return None
    if spec.measure == "ticks":
        return float(row["ticks"])
    sim = _f(row["sim_s"])
    return None if sim is None else sim / 60


def _stats(values: Sequence[float]) -> tuple[float | None, float | None, float | None]:
    if not values:
        return None, None, None
    std = statistics.stdev(values) if len(values) > 1 else None
    return statistics.median(values), statistics.fmean(values), std


def ci95(values: Sequence[float]) -> tuple[float | None, float | None]:
    """The 95 % confidence interval of the mean of ``values``: mean -+ t(0.975, n - 1) s / sqrt(n)
    (scipy's Student t quantile); (None, None) with fewer than two values."""
    n = len(values)
    if n < 2:
        return None, None
    from scipy import stats

    mean = statistics.fmean(values)
    half = float(stats.t.ppf(0.975, n - 1)) * statistics.stdev(values) / math.sqrt(n)
    return mean - half, mean + half


def _rate(spec: ExperimentSpec, deliveries: float, ticks: float) -> float:
    """Deliveries per period [ticks] in the flat world, per simulated minute in the twin."""
    if spec.world == "twin":
        return deliveries / (ticks * spec.dt / 60)
    assert spec.period is not None
    return deliveries * spec.period / ticks


def summarise(spec: ExperimentSpec, rows: Sequence[Mapping[str, str]]) -> list[Group]:
    """The summary groups of ``spec`` from runs.csv rows (other experiments' rows ignored)."""
    rows = [r for r in rows if r["experiment"] == spec.name and r["world"] == spec.world]
    labels = {t.label for t in spec.treatments}
    rows = [r for r in rows if r["treatment"] in labels]
    out: list[Group] = []
    for label in spec.group_labels():
        if spec.measure == "rate":
            n_agents = int(label)
            members, samples = [], []
            pooled_d = pooled_t = 0
            for r in rows:
                if r["outcome"] in RETRIED:
                    continue
                mine = [(d, t) for a, d, t in parse_periods(r["periods"]) if a == n_agents]
                if not mine:
                    continue
                members.append(r)
                for d, t in mine:
                    if spec.period is not None and t < spec.period / 2:
                        continue  # a stub (a run's last seconds): too short to be a rate
                    pooled_d += d
                    pooled_t += t
                    samples.append(_rate(spec, d, t))
            value = _rate(spec, pooled_d, pooled_t) if pooled_t else None
        else:
            members = [r for r in rows if r["treatment"] == label]
            samples = [v for r in members if (v := _measure(spec, r)) is not None]
            value = None
        median, mean, std = _stats(samples)
        low, high = ci95(samples)
        if spec.compare == "mean":
            value = mean
        bpm = [v for r in members if (v := _f(r["bricks_per_min"])) is not None]
        out.append(
            Group(
                experiment=spec.name,
                world=spec.world,
                group=label,
                runs=len(members),
                completed=sum(r["outcome"] == "completed" for r in members),
                outcomes=", ".join(
                    f"{k} {n}" for k, n in Counter(r["outcome"] for r in members).most_common()
                ),
                measure=spec.measure_label,
                n=len(samples),
                median=median,
                mean=mean,
                std=std,
                compared=spec.compare_label,
                value=value,
                paper=spec.paper.get(label),
                ratio=None,
                bricks_per_min=statistics.median(bpm) if bpm else None,
                samples=samples,
                ci95_low=low,
                ci95_high=high,
            )
        )
    if spec.compare == "speedup":
        base = next((g for g in out if g.group == "1"), None)
        for g in out:
            if base is not None and base.median and g.median:
                g.value = base.median / g.median
    for g in out:
        if g.value is not None and g.paper:
            g.ratio = g.value / g.paper
    return out


_SUMMARY_COLUMNS = [f.name for f in fields(Group) if f.name != "samples"]


def write_summary(path: str | Path, groups: Sequence[Group]) -> Path:
    """summary.csv (atomically): one row per group, without the samples."""
    from pgswarm.results import atomic_path

    with atomic_path(path) as tmp, tmp.open("w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=_SUMMARY_COLUMNS)
        writer.writeheader()
        for g in groups:
            data = asdict(g)
            data.pop("samples")
            writer.writerow({k: _cell(v) for k, v in data.items()})
    return Path(path)


def _cell(v: object) -> str:
    if v is None:
        return ""
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def _num(v: float | None, digits: int = 1) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "-"
    if abs(v) >= 1000:
        return f"{v:,.0f}"
    return f"{v:.{digits}f}"


def _ci(g: Group, digits: int) -> str:
    if g.ci95_low is None or g.ci95_high is None:
        return "-"
    return f"[{_num(g.ci95_low, digits)}, {_num(g.ci95_high, digits)}]"


def format_table(spec: ExperimentSpec, groups: Sequence[Group]) -> str:
    """The summary as a text table beside the paper's numbers."""
    head = (
        f"{spec.x_label[:10]:>10}  {'runs':>4}  {'done':>4}  {'n':>4}  {'median':>8}  "
        f"{'mean':>8}  {'std':>7}  {'95% CI of the mean':>19}  {'compared':>8}  {'paper':>7}  {'ratio':>5}  "
        f"{'bricks/min':>10}  outcomes"
    )
    digits = 2 if spec.measure != "ticks" else 0
    lines = [
        f"{spec.title}",
        f"measure: {spec.measure_label}; compared: {spec.compare_label}",
        head,
    ]
    for g in groups:
        lines.append(
            f"{g.group:>10}  {g.runs:4d}  {g.completed:4d}  {g.n:4d}  "
            f"{_num(g.median, digits):>8}  {_num(g.mean, digits):>8}  {_num(g.std, digits):>7}  "
            f"{_ci(g, digits):>19}  "
            f"{_num(g.value, 2):>8}  {_num(g.paper, 2):>7}  {_num(g.ratio, 2):>5}  "
            f"{_num(g.bricks_per_min, 2):>10}  {g.outcomes or '-'}"
        )
    lines.append(f"paper: {spec.paper_text}")
    return "\n".join(lines)
