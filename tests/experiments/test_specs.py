"""The experiments' specs: the paper's parameters and numbers as data, and the overrides."""

from __future__ import annotations

import pytest

from pgswarm.errors import ConfigError
from pgswarm.experiments.specs import FLAT_DT, NAMES, TWIN_DT, spec


def test_the_paper_numbers_are_the_texts() -> None:
    assert spec("scalability", "flat").paper == {"4": 23_537.0, "64": 3_643.0}
    assert spec("scalability", "twin").paper == {"1": 1.0, "2": 1.87, "3": 2.5, "4": 2.75}
    assert spec("robustness", "flat").paper == {"4": 8.5, "64": 33.7}
    assert spec("robustness", "twin").paper == {"1": 0.53, "4": 1.26}
    assert spec("adaptability", "flat").paper == {"step2": 5491.0, "step3": 6569.0, "step4": 7494.0}
    assert spec("adaptability", "twin").paper == {}  # Figure 11 has no numbers in the text


def test_treatments_follow_the_paper() -> None:
    assert [t.agents for t in spec("scalability", "flat").treatments] == [4, 8, 16, 32, 64]
    assert [t.agents for t in spec("scalability", "twin").treatments] == [1, 2, 3, 4]
    assert spec("scalability", "flat").layout is None  # the runner's large layout
    adapt = spec("adaptability", "twin")
    assert adapt.bricks_per_area == 2 and {t.agents for t in adapt.treatments} == {2}
    assert [t.events for t in adapt.treatments] == [(f"remove-red@step{k}+100",) for k in (2, 3, 4)]
    assert spec("adaptability", "flat").treatments[0].agents == 32


def test_robustness_churns_every_two_minutes_in_the_twin() -> None:
    twin = spec("robustness", "twin")
    (t,) = twin.treatments
    assert twin.period == round(120 / TWIN_DT) == 2400
    assert t.agents == 3 and t.events == ("churn:2400:1-4",)
    assert twin.groups == ("1", "2", "3", "4")
    flat = spec("robustness", "flat")
    assert flat.treatments[0].events == ("churn:500:4-64:x2",)
    assert flat.treatments[0].agents == 16 and flat.dt == FLAT_DT
    # counts that do not double walk by one agent
    odd = spec("robustness", "flat", [2, 3, 5])
    assert odd.treatments[0].events == ("churn:500:2-5",) and odd.treatments[0].agents == 3
    assert odd.groups == ("2", "3", "4", "5")


def test_overrides_and_the_title_says_so() -> None:
    s = spec("scalability", "flat", [2, 2, 3], layout="physical", bricks_per_area=2, max_ticks=500)
    assert [t.label for t in s.treatments] == ["2", "3"]
    assert s.layout == "physical" and s.bricks_per_area == 2 and s.max_ticks == 500
    assert "[here: layout physical, 2 bricks per area]" in s.title
    assert s.paper == {} and "not compared" in s.paper_text  # other sizes: nothing to compare
    assert spec("scalability", "flat", [4, 64]).paper == {"4": 23_537.0, "64": 3_643.0}
    assert spec("adaptability", "flat", [8]).paper == {}
    assert spec("adaptability", "flat", [32]).paper  # the paper's own count
    assert s.config()["max_ticks"] == 500


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (("speed", "flat"), "experiments: 'adaptability', 'robustness', 'scalability'"),
        (("scalability", "mars"), "worlds: 'flat', 'twin'"),
    ],
)
def test_unknown_names_list_the_choices(args: tuple[str, str], message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        spec(*args)


def test_bad_counts_are_refused() -> None:
    with pytest.raises(ConfigError, match="agent counts must be >= 1"):
        spec("scalability", "flat", [0, 4])
    with pytest.raises(ConfigError, match="--max-ticks"):
        spec("scalability", "flat", max_ticks=0)
    assert set(NAMES) == {"scalability", "robustness", "adaptability"}


def test_the_package_and_the_specs_are_light() -> None:
    """Importing pgswarm.experiments (and its specs) loads no runner, world or numpy."""
    import subprocess
    import sys

    script = (
        "import sys\nimport pgswarm.experiments\nfrom pgswarm.experiments.specs import spec\n"
        "spec('scalability', 'twin')\n"
        "print(sorted(m for m in ('numpy', 'pgswarm.runner', 'mujoco', 'PIL') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"
