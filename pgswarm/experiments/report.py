"""A sweep folder's report, from its rows only: the summary table (mean, sd, 95 % CI per
treatment), the pairwise two-tailed Welch t-tests with the Bonferroni correction, the figure
in the style of the paper's (Figures 6, 8 and 10 in the flat world; 7, 9 and 11 in the twin)
drawn with matplotlib (PNG and SVG, Agg backend, its bundled DejaVu font: nothing is
downloaded), ``runs.parquet`` and the ratios that compare the shape of our results with the
paper's (the absolute numbers depend on the world's speeds; the ratios do not):

- scalability (flat): mean steps with 4 agents / with 64 (paper 23,537 / 3,643 = 6.46);
- robustness (flat): deliveries per period with 64 agents / with 4 (paper 33.7 / 8.5 = 3.96);
- adaptability (flat): mean steps after notice at step 3 / step 2 (6,569 / 5,491 = 1.196) and
  step 4 / step 2 (7,494 / 5,491 = 1.365).

:func:`write_report` is what ``pgswarm report DIR`` runs and what ``pgswarm experiment`` runs
at its end. :func:`spec_from_folder` rebuilds the experiment of a folder from its
experiment.json and its rows' treatments, so a report needs nothing but the folder.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from pgswarm.errors import InputError
from pgswarm.experiments.specs import ExperimentSpec
from pgswarm.experiments.specs import spec as make_spec
from pgswarm.experiments.stats import Test
from pgswarm.experiments.summary import Group

__all__ = [
    "OUTPUTS",
    "PAPER_RATIOS",
    "Ratio",
    "Report",
    "draw_figures",
    "format_ratios",
    "ratios",
    "spec_from_folder",
    "write_report",
]

OUTPUTS = ("summary.csv", "tests.csv", "figure.png", "figure.svg", "runs.parquet", "report.txt")
"""What :func:`write_report` writes into the folder (all derived from runs.csv)."""

PAPER_RATIOS: dict[str, tuple[tuple[str, str, str, float], ...]] = {
    "scalability": (("steps(4) / steps(64)", "4", "64", 23_537 / 3_643),),
    "robustness": (("deliveries per period, 64 / 4 agents", "64", "4", 33.7 / 8.5),),
    "adaptability": (
        ("steps(step3) / steps(step2)", "step3", "step2", 6_569 / 5_491),
        ("steps(step4) / steps(step2)", "step4", "step2", 7_494 / 5_491),
    ),
}
"""Per experiment: (what, numerator group, denominator group, the paper's ratio); the groups'
compared values (mean steps, pooled rates) give ours. Flat world only (the paper's simulation)."""


@dataclass(frozen=True)
class Ratio:
    """One ratio of ours beside the paper's: ours = value(numerator) / value(denominator)."""

    what: str
    ours: float | None
    paper: float

    @property
    def relative(self) -> float | None:
        """ours / paper (1: the same shape as the paper's)."""
        return None if self.ours is None else self.ours / self.paper


@dataclass
class Report:
    """What :func:`write_report` computed and wrote."""

    spec: ExperimentSpec
    groups: list[Group]
    tests: list[Test]
    ratios: list[Ratio]
    paths: dict[str, Path]
    text: str


def _churn_counts(label: str) -> list[list[int]]:
    """Agent-count lists whose robustness spec has the treatment ``label``, best guess first."""
    m = re.fullmatch(r"churn:\d+:(\d+)-(\d+)(:x2)? from (\d+)", label)
    if m is None:
        return []
    lo, hi, start = int(m.group(1)), int(m.group(2)), int(m.group(4))
    if m.group(3):
        out, n = [], lo
        while n <= hi:
            out.append(n)
            n *= 2
        return [out]
    return [sorted({lo, start, hi}), list(range(lo, hi + 1))]


def spec_from_folder(folder: str | Path) -> ExperimentSpec:
    """The experiment a sweep folder holds: experiment.json's settings and, from runs.csv,
    the agent counts of its treatments.

    Raises:
        InputError: no runs.csv or experiment.json there, or treatments no spec explains.
    """
    from pgswarm.experiments.store import RunStore

    store = RunStore(folder)
    config = store.config()
    if not store.path.exists() or not config:
        raise InputError(
            "expected a sweep folder of `pgswarm experiment` (runs.csv and experiment.json)",
            store.folder,
        )
    rows = store.rows()
    labels = list(dict.fromkeys(r["treatment"] for r in rows))
    name, world = str(config.get("experiment")), str(config.get("world"))
    candidates: list[list[int] | None]
    if name == "robustness":
        candidates = [c for label in labels[:1] for c in _churn_counts(label)]
    else:
        candidates = [sorted({int(r["agents"]) for r in rows if r.get("agents")}) or None]
    candidates.append(None)  # the paper's own treatments
    for agents in candidates:
        sp = make_spec(
            name,
            world,
            agents,
            layout=config.get("layout"),
            bricks_per_area=config.get("bricks_per_area"),
            max_ticks=config.get("max_ticks"),
        )
        known = {t.label for t in sp.treatments}
        if set(labels) <= known:
            if agents is not None and len(sp.treatments) > len(labels) and name != "robustness":
                continue  # a spec with treatments the folder never ran
            return sp
    raise InputError(
        f"runs.csv: treatments {labels} match no {name} experiment in the {world} world",
        store.path,
    )


def ratios(spec: ExperimentSpec, groups: Sequence[Group]) -> list[Ratio]:
    """The paper's ratios with ours (None where a group has no value); none in the twin."""
    if spec.world != "flat":
        return []
    value = {g.group: g.value for g in groups}
    out = []
    for what, num, den, paper in PAPER_RATIOS.get(spec.name, ()):
        a, b = value.get(num), value.get(den)
        out.append(Ratio(what, a / b if a is not None and b else None, paper))
    return out


def format_ratios(spec: ExperimentSpec, items: Sequence[Ratio]) -> str:
    """The ratios as text lines: ours, the paper's, ours / paper."""
    if not items:
        return ""
    note = "" if spec.paper else " (other sizes here than the paper's: read with care)"
    lines = [f"shape against the paper{note}:"]
    for r in items:
        ours = "-" if r.ours is None else f"{r.ours:.3f}"
        rel = "-" if r.relative is None else f"{r.relative:.2f}"
        lines.append(f"  {r.what}: ours {ours}, paper {r.paper:.3f}, ours/paper {rel}")
    return "\n".join(lines)


def draw_figures(spec: ExperimentSpec, groups: Sequence[Group], folder: str | Path) -> list[Path]:
    """figure.png and figure.svg in ``folder``: per group a box of its samples (runs' times or
    periods' rates; whiskers 1.5 IQR) with every sample as a dot, the mean with its 95 % CI,
    and the paper's number as a red diamond; the twin's scalability adds the speedup panel."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from pgswarm.results import atomic_path

    two = spec.compare == "speedup"
    fig, axes = plt.subplots(1, 2 if two else 1, figsize=(11 if two else 7, 4.6), squeeze=False)
    ax = axes[0][0]
    labels = [g.group for g in groups]
    xs = list(range(1, len(groups) + 1))
    data = [g.samples for g in groups]
    drawn = [i for i, d in enumerate(data) if d]
    if drawn:
        ax.boxplot(
            [data[i] for i in drawn],
            positions=[xs[i] for i in drawn],
            widths=0.5,
            showfliers=False,
            patch_artist=True,
            boxprops={"facecolor": "#a6c8ea", "edgecolor": "#28508c"},
            medianprops={"color": "#28508c"},
        )
    for i, d in enumerate(data):
        if d:
            jitter = [((j * 0.618) % 1.0 - 0.5) * 0.3 for j in range(len(d))]
            ax.scatter([xs[i] + j for j in jitter[:400]], d[:400], s=4, color="0.2", zorder=3)
    means = [
        (
            xs[i],
            g.mean,
            g.ci95_low if g.ci95_low is not None else g.mean,
            g.ci95_high if g.ci95_high is not None else g.mean,
        )
        for i, g in enumerate(groups)
        if g.mean is not None
    ]
    if means:
        ax.errorbar(  # beside the box, so its caps are not mistaken for the whiskers
            [x + 0.32 for x, _, _, _ in means],
            [m for _, m, _, _ in means],
            yerr=[[m - lo for _, m, lo, _ in means], [hi - m for _, m, _, hi in means]],
            fmt="o",
            color="#c07000",
            ms=4,
            capsize=4,
            zorder=4,
            label="mean, 95 % CI",
        )
    if spec.measure == "rate":
        pooled = [(xs[i], g.value) for i, g in enumerate(groups) if g.value is not None]
        if pooled:
            ax.scatter(
                *zip(*pooled, strict=True),
                marker="s",
                color="#28508c",
                zorder=5,
                label="pooled rate",
            )
    paper_pts = [(xs[i], g.paper) for i, g in enumerate(groups) if g.paper is not None]
    if paper_pts and not two:
        ax.scatter(
            *zip(*paper_pts, strict=True),
            marker="D",
            color="#d21e1e",
            zorder=6,
            label="paper (Schader & Luke, section 4)",
        )
    ax.set_xticks(xs, labels)
    ax.set_xlabel(spec.x_label)
    ax.set_ylabel(spec.measure_label)
    ax.set_ylim(bottom=0)
    ax.grid(axis="y", color="0.9")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="best", fontsize=8)
    if two:
        ax2 = axes[0][1]
        vals = [g.value or 0.0 for g in groups]
        ax2.bar(xs, vals, width=0.5, color="#a6c8ea", edgecolor="#28508c", label="pgswarm")
        if paper_pts:
            ax2.scatter(
                *zip(*paper_pts, strict=True), marker="D", color="#d21e1e", zorder=6, label="paper"
            )
        ax2.set_xticks(xs, labels)
        ax2.set_xlabel(spec.x_label)
        ax2.set_ylabel("speedup (median time, 1 robot / N)")
        ax2.grid(axis="y", color="0.9")
        ax2.legend(loc="best", fontsize=8)
    done = sum(g.completed for g in groups)
    runs = sum(g.runs for g in groups)
    sub = f"{spec.world} world, {spec.scenario}"
    if spec.measure != "rate":
        sub += f"; {done}/{runs} runs completed (world goal held)"
    fig.suptitle(f"{spec.title}\n{sub}", fontsize=10)
    fig.tight_layout()
    folder = Path(folder)
    out = []
    for ext in ("png", "svg"):
        path = folder / f"figure.{ext}"
        with atomic_path(path) as tmp:
            fig.savefig(tmp, format=ext, dpi=120, metadata={"Date": None} if ext == "svg" else {})
        out.append(path)
    plt.close(fig)
    return out


def write_report(
    folder: str | Path, spec: ExperimentSpec | None = None, wall_s: float | None = None
) -> Report:
    """Write :data:`OUTPUTS` into the sweep folder from its runs.csv and return them with the
    report's text (summary table, tests, ratios, paths). spec: the folder's experiment (None:
    :func:`spec_from_folder`); wall_s: the sweep's wall time, for the text."""
    from pgswarm.experiments.stats import compare, format_tests, write_tests
    from pgswarm.experiments.store import RunStore
    from pgswarm.experiments.summary import format_table, summarise, write_summary
    from pgswarm.results import atomic_write_text

    folder = Path(folder)
    spec = spec or spec_from_folder(folder)
    store = RunStore(folder)
    groups = summarise(spec, store.rows())
    tests = compare(spec, groups)
    items = ratios(spec, groups)
    paths = {name: folder / name for name in OUTPUTS}
    write_summary(paths["summary.csv"], groups)
    write_tests(paths["tests.csv"], tests)
    draw_figures(spec, groups, folder)
    store.write_parquet()
    parts = [format_table(spec, groups), format_tests(spec, tests)]
    if items:
        parts.append(format_ratios(spec, items))
    shown = f"runs: {store.path}; " + "; ".join(str(p) for p in paths.values())
    parts.append(shown + ("" if wall_s is None else f"; wall time {wall_s:.1f} s"))
    text = "\n".join(parts)
    atomic_write_text(paths["report.txt"], text + "\n")
    return Report(spec, groups, tests, items, paths, text)
