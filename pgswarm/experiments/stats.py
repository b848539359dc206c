"""The paper's significance tests: "two-tailed t-tests at p = 0.05 with a Bonferroni
correction" (section 4), between the groups of a sweep's summary.

Each comparison is Welch's two-sample t-test (unequal variances): t = (mean1 - mean2) / se
with se^2 = s1^2/n1 + s2^2/n2, the Welch-Satterthwaite degrees of freedom
df = se^4 / ((s1^2/n1)^2/(n1-1) + (s2^2/n2)^2/(n2-1)) and the two-tailed p-value
P(|T_df| >= |t|) = I_{df/(df+t^2)}(df/2, 1/2), the regularized incomplete beta function.
:func:`compare` computes it with ``scipy.stats.ttest_ind(equal_var=False)``
(:func:`welch_scipy`); :func:`welch` is an own implementation (the incomplete beta function by
its continued fraction) kept as a cross-check (tests/experiments/test_stats.py compares them).

The comparisons of each experiment (:func:`comparisons`): scalability, each agent count
against the next larger one (do more agents finish sooner?); robustness, the delivery rates
per period of each agent count against the next one the churn walks to; adaptability, notice
after plan step 2 vs 3, 3 vs 4 and 2 vs 4 (per agent count when there are several). The
samples are the summary's (:attr:`pgswarm.experiments.summary.Group.samples`): times count
completed runs only, rates count every period of at least half the churn period (periods of
one run are not independent samples, which the test assumes: read robustness's p-values as
a guide). The Bonferroni correction is over the m comparisons that could be tested (a pair
with a group of fewer than two samples, or with no variance in either group, is a row saying
so, with no t or p): adjusted alpha = 0.05 / m and adjusted p = min(1, p * m); a comparison
is significant when its adjusted p is below 0.05.
"""

from __future__ import annotations

import csv
import itertools
import math
import statistics
from collections.abc import Sequence
from dataclasses import asdict, dataclass, fields
from pathlib import Path
from typing import Literal

from pgswarm.experiments.specs import ExperimentSpec
from pgswarm.experiments.summary import Group

__all__ = [
    "ALPHA",
    "Test",
    "Welch",
    "betainc",
    "bonferroni",
    "compare",
    "comparisons",
    "format_tests",
    "t_two_tailed_p",
    "welch",
    "welch_scipy",
    "write_tests",
]

ALPHA = 0.05
"""The paper's significance level, before the Bonferroni correction."""

_EPS = 1e-15
_TINY = 1e-300
_MAX_ITER = 500


def _betacf(a: float, b: float, x: float) -> float:
    """The continued fraction of I_x(a, b): 1 / (1 + d1 / (1 + d2 / (1 + ...))) with
    d_{2m} = m (b - m) x / ((a + 2m - 1)(a + 2m)) and
    d_{2m+1} = -(a + m)(a + b + m) x / ((a + 2m)(a + 2m + 1)), by the modified Lentz method."""
    c = 1.0
    d = 1.0 - (a + b) * x / (a + 1.0)  # the first term, d_1 = -(a + b) x / (a + 1)
    d = 1.0 / (d if abs(d) > _TINY else _TINY)
    h = d
    for m in range(1, _MAX_ITER + 1):
        for num in (
            m * (b - m) * x / ((a + 2 * m - 1) * (a + 2 * m)),
            -(a + m) * (a + b + m) * x / ((a + 2 * m) * (a + 2 * m + 1)),
        ):
            d = 1.0 + num * d
            d = 1.0 / (d if abs(d) > _TINY else _TINY)
            c = 1.0 + num / c
            c = c if abs(c) > _TINY else _TINY
            step = c * d
            h *= step
        if abs(step - 1.0) < _EPS:
            return h
    return h  # converged to double precision long before this for the t distribution's a, b


def betainc(a: float, b: float, x: float) -> float:
    """The regularized incomplete beta function I_x(a, b) for a, b > 0 and 0 <= x <= 1."""
    if not (a > 0 and b > 0):
        raise ValueError(f"betainc: a and b must be > 0, got {a}, {b}")
    if not 0.0 <= x <= 1.0:
        raise ValueError(f"betainc: x must be in [0, 1], got {x}")
    if x == 0.0 or x == 1.0:
        return x
    log_front = (
        math.lgamma(a + b) - math.lgamma(a) - math.lgamma(b) + a * math.log(x) + b * math.log1p(-x)
    )
    front = math.exp(log_front)
    if x < (a + 1.0) / (a + b + 2.0):  # the fraction converges fast here
        return front * _betacf(a, b, x) / a
    return 1.0 - front * _betacf(b, a, 1.0 - x) / b  # I_x(a, b) = 1 - I_{1-x}(b, a)


def t_two_tailed_p(t: float, df: float) -> float:
    """P(|T| >= |t|) for Student's t distribution with ``df`` (> 0, not necessarily whole)
    degrees of freedom."""
    if not df > 0:
        raise ValueError(f"t_two_tailed_p: df must be > 0, got {df}")
    if math.isinf(t):
        return 0.0
    return min(1.0, betainc(df / 2.0, 0.5, df / (df + t * t)))


@dataclass(frozen=True)
class Welch:
    """Welch's two-sample t-test: the statistic, its degrees of freedom, the two-tailed p."""

    t: float
    df: float
    p: float


def _welch_parts(a: Sequence[float], b: Sequence[float]) -> tuple[int, int, float, float] | None:
    """(n1, n2, var(a)/n1, var(b)/n2), or None when Welch's test cannot be computed (fewer
    than two samples in a group, or no variance in either: the standard error is 0)."""
    n1, n2 = len(a), len(b)
    if n1 < 2 or n2 < 2:
        return None
    v1 = statistics.variance(a) / n1
    v2 = statistics.variance(b) / n2
    if v1 + v2 <= 0:
        return None
    return n1, n2, v1, v2


def welch(a: Sequence[float], b: Sequence[float]) -> Welch | None:
    """Welch's two-tailed t-test of mean(a) = mean(b); None when it cannot be computed (fewer
    than two samples in a group, or no variance in either: the standard error is 0)."""
    parts = _welch_parts(a, b)
    if parts is None:
        return None
    n1, n2, v1, v2 = parts
    se2 = v1 + v2
    t = (statistics.fmean(a) - statistics.fmean(b)) / math.sqrt(se2)
    df = se2 * se2 / (v1 * v1 / (n1 - 1) + v2 * v2 / (n2 - 1))
    return Welch(t=t, df=df, p=t_two_tailed_p(t, df))


def welch_scipy(a: Sequence[float], b: Sequence[float]) -> Welch | None:
    """:func:`welch` computed by ``scipy.stats.ttest_ind(a, b, equal_var=False)`` (two-sided);
    None in the same cases."""
    parts = _welch_parts(a, b)
    if parts is None:
        return None
    n1, n2, v1, v2 = parts
    se2 = v1 + v2
    import warnings

    from scipy import stats

    with warnings.catch_warnings():  # nearly equal samples: scipy warns, the value stands
        warnings.simplefilter("ignore", RuntimeWarning)
        res = stats.ttest_ind(a, b, equal_var=False)
    df = se2 * se2 / (v1 * v1 / (n1 - 1) + v2 * v2 / (n2 - 1))
    return Welch(t=float(res.statistic), df=df, p=float(res.pvalue))


def bonferroni(p: float, m: int) -> float:
    """The Bonferroni-adjusted p-value of one of ``m`` comparisons: min(1, p * m)."""
    if m < 1:
        raise ValueError(f"bonferroni: m must be >= 1, got {m}")
    return min(1.0, p * m)


@dataclass
class Test:
    """One row of tests.csv: a comparison of two summary groups.

    t, df, p: Welch's test (None with a note when it could not be run); m: the comparisons
    the correction is over; alpha_bonferroni: 0.05 / m; significant: p_bonferroni < 0.05.
    """

    experiment: str
    world: str
    pair: str
    n1: int
    n2: int
    mean1: float | None
    mean2: float | None
    t: float | None = None
    df: float | None = None
    p: float | None = None
    p_bonferroni: float | None = None
    significant: bool | None = None
    m: int = 0
    alpha_bonferroni: float | None = None
    note: str = ""


def comparisons(spec: ExperimentSpec) -> list[tuple[str, str]]:
    """The (group, group) pairs ``spec``'s experiment compares, in order (see the module)."""
    labels = spec.group_labels()
    if spec.name == "adaptability":
        out = []
        for n in dict.fromkeys(t.agents for t in spec.treatments):
            steps = [t.label for t in spec.treatments if t.agents == n]
            if len(steps) == 3:  # notice after plan step 2, 3, 4
                out += [(steps[0], steps[1]), (steps[1], steps[2]), (steps[0], steps[2])]
        return out
    counts = sorted(labels, key=int)  # agent counts: each against the next larger one
    return list(itertools.pairwise(counts))


def _note(n1: int, n2: int, what: str) -> str:
    if n1 < 2 or n2 < 2:
        return f"not enough runs: n1={n1}, n2={n2} {what} (a t-test needs >= 2 per group)"
    return "not enough runs: no variance (every sample of both groups equal; se = 0)"


def compare(
    spec: ExperimentSpec, groups: Sequence[Group], method: Literal["scipy", "own"] = "scipy"
) -> list[Test]:
    """The tests of ``spec``'s comparisons over the summary ``groups``, Bonferroni-corrected
    over the comparisons that could be tested. method: 'scipy' (:func:`welch_scipy`) or 'own'
    (:func:`welch`)."""
    test_fn = welch_scipy if method == "scipy" else welch
    by_label = {g.group: g for g in groups}
    what = "periods" if spec.measure == "rate" else "completed runs"
    out: list[Test] = []
    for l1, l2 in comparisons(spec):
        g1, g2 = by_label.get(l1), by_label.get(l2)
        a = g1.samples if g1 is not None else []
        b = g2.samples if g2 is not None else []
        res = test_fn(a, b)
        test = Test(
            experiment=spec.name,
            world=spec.world,
            pair=f"{l1} vs {l2}",
            n1=len(a),
            n2=len(b),
            mean1=statistics.fmean(a) if a else None,
            mean2=statistics.fmean(b) if b else None,
        )
        if res is None:
            test.note = _note(len(a), len(b), what)
        else:
            test.t, test.df, test.p = res.t, res.df, res.p
        out.append(test)
    m = sum(t.p is not None for t in out)
    for test in out:
        if test.p is None:
            continue
        test.m = m
        test.alpha_bonferroni = ALPHA / m
        test.p_bonferroni = bonferroni(test.p, m)
        test.significant = test.p_bonferroni < ALPHA
    return out


TEST_COLUMNS = [f.name for f in fields(Test)]


def write_tests(path: str | Path, tests: Sequence[Test]) -> Path:
    """tests.csv (atomically): one row per comparison."""
    from pgswarm.results import atomic_path

    with atomic_path(path) as tmp, tmp.open("w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=TEST_COLUMNS)
        writer.writeheader()
        for test in tests:
            writer.writerow({k: _cell(v) for k, v in asdict(test).items()})
    return Path(path)


def _cell(v: object) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return str(v).lower()
    if isinstance(v, float):
        return f"{v:.6g}"
    return str(v)


def _num(v: float | None, fmt: str) -> str:
    return "-" if v is None else format(v, fmt)


def format_tests(spec: ExperimentSpec, tests: Sequence[Test]) -> str:
    """The tests as a text table (under the summary's)."""
    m = max((t.m for t in tests), default=0)
    alpha = f"alpha {ALPHA} / {m} = {ALPHA / m:.3g}" if m else "no comparison could be tested"
    digits = ".2f" if spec.measure != "ticks" else ",.0f"
    width = max([len(t.pair) for t in tests] + [4])
    lines = [
        f"Welch two-tailed t-tests, Bonferroni over {m} comparison(s): {alpha}",
        f"{'pair':>{width}}  {'n1':>3}  {'n2':>3}  {'mean1':>9}  {'mean2':>9}  {'t':>7}  "
        f"{'df':>6}  {'p':>8}  {'p_bonf':>8}  significant",
    ]
    for t in tests:
        sig = "-" if t.significant is None else ("yes" if t.significant else "no")
        lines.append(
            f"{t.pair:>{width}}  {t.n1:3d}  {t.n2:3d}  {_num(t.mean1, digits):>9}  "
            f"{_num(t.mean2, digits):>9}  {_num(t.t, '.3f'):>7}  {_num(t.df, '.1f'):>6}  "
            f"{_num(t.p, '.3g'):>8}  {_num(t.p_bonferroni, '.3g'):>8}  "
            f"{sig if not t.note else t.note}"
        )
    if not tests:
        lines.append("(no pairs to compare)")
    return "\n".join(lines)
