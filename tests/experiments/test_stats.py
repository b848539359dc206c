"""Welch's t-test, the t distribution, Bonferroni, each experiment's comparisons, tests.csv."""

from __future__ import annotations

import csv
import importlib.util
import math
from pathlib import Path

import pytest

from pgswarm.experiments.specs import spec
from pgswarm.experiments.stats import (
    betainc,
    bonferroni,
    compare,
    comparisons,
    format_tests,
    t_two_tailed_p,
    welch,
)
from pgswarm.experiments.summary import Group

HAVE_SCIPY = importlib.util.find_spec("scipy") is not None


def test_welch_t_and_df_by_hand() -> None:
    # a = 1, 2, 3, 4: mean 2.5, s^2 = 5/3; b = 2, 4, 6: mean 4, s^2 = 4.
    # v1 = (5/3)/4 = 5/12, v2 = 4/3; se^2 = 5/12 + 16/12 = 21/12 = 7/4
    # t = (2.5 - 4) / sqrt(7/4) = -1.5 / 1.3228757 = -1.1338934
    # df = (7/4)^2 / ((5/12)^2 / 3 + (4/3)^2 / 2) = 3.0625 / (25/432 + 8/9) = 3.0625 / (409/432)
    #    = 3.2347188
    res = welch([1, 2, 3, 4], [2, 4, 6])
    assert res is not None
    assert res.t == pytest.approx(-1.5 / math.sqrt(7 / 4))
    assert res.t == pytest.approx(-1.1338934, abs=1e-7)
    assert res.df == pytest.approx(3.0625 * 432 / 409)
    assert res.df == pytest.approx(3.2347188, abs=1e-7)
    # symmetric in the groups: t flips sign, df and p stay
    other = welch([2, 4, 6], [1, 2, 3, 4])
    assert other is not None
    assert other.t == pytest.approx(-res.t) and other.df == pytest.approx(res.df)
    assert other.p == pytest.approx(res.p)


@pytest.mark.parametrize(
    ("t", "df", "p"),
    [  # two-tailed critical values of Student's t tables
        (2.228, 10, 0.05),
        (12.706, 1, 0.05),
        (2.086, 20, 0.05),
        (3.169, 10, 0.01),
        (1.812, 10, 0.10),
        (1.960, math.inf, 0.05),
    ],
)
def test_p_at_t_table_values(t: float, df: float, p: float) -> None:
    if math.isinf(df):
        df = 1e9  # the normal distribution's limit
    assert t_two_tailed_p(t, df) == pytest.approx(p, abs=2e-4)
    assert t_two_tailed_p(-t, df) == pytest.approx(t_two_tailed_p(t, df))


def test_p_closed_forms() -> None:
    assert t_two_tailed_p(0.0, 5) == pytest.approx(1.0)
    assert t_two_tailed_p(math.inf, 5) == 0.0
    # df = 1 is the Cauchy distribution: p = 1 - 2 atan(|t|) / pi
    for t in (0.3, 1.0, 4.0, 50.0):
        assert t_two_tailed_p(t, 1) == pytest.approx(1 - 2 * math.atan(t) / math.pi, rel=1e-10)
    # df = 2: p = 1 - |t| / sqrt(2 + t^2)
    for t in (0.5, 2.0, 9.0):
        assert t_two_tailed_p(t, 2) == pytest.approx(1 - t / math.sqrt(2 + t * t), rel=1e-10)
    # I_x(1, 1) = x and I_x(a, b) = 1 - I_{1-x}(b, a)
    assert betainc(1, 1, 0.3) == pytest.approx(0.3)
    assert betainc(2.5, 0.5, 0.7) == pytest.approx(1 - betainc(0.5, 2.5, 0.3))
    with pytest.raises(ValueError):
        betainc(1, 1, 1.5)


@pytest.mark.skipif(not HAVE_SCIPY, reason="scipy is not installed")
def test_p_against_scipy() -> None:
    import random

    from scipy import stats as st

    rng = random.Random(3)
    for _ in range(30):
        a = [rng.gauss(0, 1) for _ in range(rng.randint(2, 12))]
        b = [rng.gauss(rng.uniform(-2, 2), rng.uniform(0.1, 5)) for _ in range(rng.randint(2, 12))]
        ours = welch(a, b)
        ref = st.ttest_ind(a, b, equal_var=False)
        assert ours is not None
        assert ours.t == pytest.approx(ref.statistic, rel=1e-9)
        assert ours.p == pytest.approx(ref.pvalue, rel=1e-8, abs=1e-14)
        assert ours.df == pytest.approx(ref.df, rel=1e-9)


def test_not_enough_runs_or_no_variance_is_none() -> None:
    assert welch([1.0], [1.0, 2.0]) is None
    assert welch([], []) is None
    assert welch([3.0, 3.0], [5.0, 5.0, 5.0]) is None
    one_flat = welch([3.0, 3.0], [4.0, 5.0, 6.0])  # one group without variance: still a test
    assert one_flat is not None and one_flat.df == pytest.approx(2.0)


def test_bonferroni_arithmetic() -> None:
    assert bonferroni(0.01, 3) == pytest.approx(0.03)
    assert bonferroni(0.02, 4) == pytest.approx(0.08)
    assert bonferroni(0.4, 3) == 1.0
    with pytest.raises(ValueError):
        bonferroni(0.1, 0)


def test_each_experiments_comparisons() -> None:
    assert comparisons(spec("scalability", "flat")) == [
        ("4", "8"),
        ("8", "16"),
        ("16", "32"),
        ("32", "64"),
    ]
    assert comparisons(spec("scalability", "twin", [3, 1, 2])) == [("1", "2"), ("2", "3")]
    assert comparisons(spec("robustness", "twin")) == [("1", "2"), ("2", "3"), ("3", "4")]
    assert comparisons(spec("adaptability", "flat")) == [
        ("step2", "step3"),
        ("step3", "step4"),
        ("step2", "step4"),
    ]
    two = comparisons(spec("adaptability", "flat", [2, 4]))
    assert two[:3] == [("n2 step2", "n2 step3"), ("n2 step3", "n2 step4"), ("n2 step2", "n2 step4")]
    assert len(two) == 6


def _group(label: str, samples: list[float]) -> Group:
    return Group(
        experiment="adaptability",
        world="flat",
        group=label,
        runs=len(samples),
        completed=len(samples),
        outcomes="",
        measure="",
        n=len(samples),
        median=None,
        mean=None,
        std=None,
        compared="",
        value=None,
        paper=None,
        ratio=None,
        bricks_per_min=None,
        samples=samples,
    )


def test_compare_corrects_over_the_tested_pairs_and_reports_the_rest() -> None:
    s = spec("adaptability", "flat")
    a, b, c = [100.0, 102.0, 98.0, 101.0], [120.0, 119.0, 124.0], [130.0]
    tests = compare(s, [_group("step2", a), _group("step3", b), _group("step4", c)])
    assert [t.pair for t in tests] == ["step2 vs step3", "step3 vs step4", "step2 vs step4"]
    first, short, _ = tests
    ref = welch(a, b)
    assert ref is not None
    assert (first.n1, first.n2) == (4, 3) and first.mean1 == pytest.approx(100.25)
    assert first.t == pytest.approx(ref.t) and first.p == pytest.approx(ref.p)
    # only one pair could be tested: m = 1
    assert first.m == 1 and first.alpha_bonferroni == pytest.approx(0.05)
    assert first.p_bonferroni == pytest.approx(ref.p) and first.significant is True
    assert short.t is None and short.p is None and short.significant is None
    assert "not enough runs" in short.note and "n2=1" in short.note
    table = format_tests(s, tests)
    assert "not enough runs" in table and "step2 vs step3" in table


def test_compare_bonferroni_over_m_pairs() -> None:
    s = spec("adaptability", "flat")
    groups = [
        _group("step2", [10.0, 11.0, 12.0]),
        _group("step3", [11.0, 12.0, 14.0]),
        _group("step4", [20.0, 20.0]),
    ]
    tests = compare(s, groups)
    assert all(t.m == 3 for t in tests)
    for t in tests:
        assert t.p is not None
        assert t.p_bonferroni == pytest.approx(min(1.0, 3 * t.p))
        assert t.alpha_bonferroni == pytest.approx(0.05 / 3)
        assert t.significant == (t.p < 0.05 / 3)
    flat = compare(s, [_group("step2", [5.0, 5.0]), _group("step3", [5.0, 5.0, 5.0])])
    assert "no variance" in flat[0].note and flat[0].p is None
    assert "not enough runs" in flat[2].note  # step4 absent: n2 = 0
    assert all(t.m == 0 for t in flat)
    assert "no comparison could be tested" in format_tests(s, flat)


def test_a_small_flat_sweep_writes_tests_csv(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    from pgswarm.cli import main

    out = tmp_path / "exp"
    args = ["experiment", "scalability", "--layout", "physical", "--agents", "2", "3"]
    assert main([*args, "--runs", "2", "--quiet", "--out", str(out)]) == 0
    with (out / "tests.csv").open(newline="") as f:
        rows = list(csv.DictReader(f))
    assert list(rows[0])[:10] == [
        "experiment",
        "world",
        "pair",
        "n1",
        "n2",
        "mean1",
        "mean2",
        "t",
        "df",
        "p",
    ]
    assert {"p_bonferroni", "significant", "m", "alpha_bonferroni", "note"} <= set(rows[0])
    assert [r["pair"] for r in rows] == ["2 vs 3"]
    (row,) = rows
    with (out / "runs.csv").open(newline="") as f:
        runs = list(csv.DictReader(f))
    ticks = {
        lab: [
            float(r["ticks"]) for r in runs if r["treatment"] == lab and r["outcome"] == "completed"
        ]
        for lab in ("2", "3")
    }
    assert (int(row["n1"]), int(row["n2"])) == (len(ticks["2"]), len(ticks["3"]))
    ref = welch(ticks["2"], ticks["3"])
    if ref is None:
        assert "not enough runs" in row["note"] and row["p"] == ""
    else:
        assert float(row["t"]) == pytest.approx(ref.t, rel=1e-5)
        assert float(row["p"]) == pytest.approx(ref.p, rel=1e-5)
        assert row["m"] == "1" and row["significant"] in ("true", "false")
    text = capsys.readouterr().out
    assert "Welch two-tailed t-tests" in text and "2 vs 3" in text
    assert text.index("Welch") > text.index("paper:")  # under the summary table


def test_scipy_and_own_welch_agree_and_so_do_their_comparisons() -> None:
    import random

    from pgswarm.experiments.specs import spec as make_spec
    from pgswarm.experiments.stats import welch_scipy
    from pgswarm.experiments.summary import Group

    rng = random.Random(11)
    for _ in range(20):
        a = [rng.gauss(100, 15) for _ in range(rng.randint(2, 30))]
        b = [rng.gauss(rng.uniform(80, 120), rng.uniform(1, 40)) for _ in range(rng.randint(2, 30))]
        own, ref = welch(a, b), welch_scipy(a, b)
        assert own is not None and ref is not None
        assert own.t == pytest.approx(ref.t, rel=1e-9)
        assert own.p == pytest.approx(ref.p, rel=1e-8, abs=1e-14)
        assert own.df == ref.df
    assert welch_scipy([1.0], [1.0, 2.0]) is None and welch_scipy([2.0, 2.0], [3.0, 3.0]) is None
    sp = make_spec("scalability", "flat", [4, 8, 16])

    def group(label: str, samples: list[float]) -> Group:
        return Group(
            "scalability",
            "flat",
            label,
            len(samples),
            len(samples),
            "",
            "",
            len(samples),
            None,
            None,
            None,
            "",
            None,
            None,
            None,
            None,
            samples,
        )

    groups = [group("4", [10.0, 12.0, 11.0]), group("8", [7.0, 6.5, 8.0]), group("16", [5.0])]
    by_scipy, by_own = compare(sp, groups), compare(sp, groups, method="own")
    assert [t.pair for t in by_scipy] == ["4 vs 8", "8 vs 16"]
    assert by_scipy[0].p == pytest.approx(by_own[0].p, rel=1e-8)
    assert by_scipy[0].p_bonferroni == pytest.approx(by_own[0].p_bonferroni, rel=1e-8)
    assert by_scipy[1].p is None and by_scipy[1].note.startswith("not enough runs")
