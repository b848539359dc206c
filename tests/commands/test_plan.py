"""``pgswarm plan``: text and JSON output, the scenario positional, exit codes 0 / 1 / 3."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pgswarm.cli import main

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "planning" / "data"
BRICK = ROOT / "pgswarm" / "assets" / "scenarios" / "brick_layering"


@pytest.fixture(autouse=True)
def every_plan_checked(monkeypatch: pytest.MonkeyPatch) -> list:
    """Every plan the command makes passes the independent checker of the planning tests."""
    import importlib.util
    import sys

    name = "pgswarm_tests_plan_check"
    plan_check = sys.modules.get(name)
    if plan_check is None:
        spec = importlib.util.spec_from_file_location(
            name, ROOT / "tests" / "planning" / "plan_check.py"
        )
        assert spec is not None and spec.loader is not None
        plan_check = importlib.util.module_from_spec(spec)
        sys.modules[name] = plan_check  # dataclasses look their module up there
        spec.loader.exec_module(plan_check)
    return plan_check.install(monkeypatch)


def test_text_output_one_line_per_step(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(
        [
            "plan",
            str(ROOT / "pgswarm/assets/scenarios/two_walls/domain.pddl"),
            str(ROOT / "pgswarm/assets/scenarios/two_walls/problem.pddl"),
        ]
    )
    out = capsys.readouterr()
    assert code == 0
    assert out.out.splitlines() == [
        "1: (fill-north1 red-brick)  (fill-south1 green-brick)",
        "2: (fill-north2 yellow-brick)  (fill-south2 white-brick)",
    ]
    assert "2 steps, 4 actions" in out.err


def test_json_output(capsys: pytest.CaptureFixture[str]) -> None:
    code = main(["plan", str(BRICK / "domain.pddl"), str(BRICK / "problem.pddl"), "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0
    assert data["steps"] == [
        ["(fill-area1 red-brick)"],
        ["(fill-area2 yellow-brick)"],
        ["(fill-area3 green-brick)"],
        ["(fill-area4 white-brick)"],
    ]
    assert data["length"] == 4 and data["planner"] == "graphplan" and data["solvable"] is True
    assert data["time_s"] >= 0


def test_scenario_option_and_its_problems(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", "--scenario", "brick_layering", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["length"] == 4
    assert main(["plan", "--scenario", "brick_layering", "after_step2", "--json"]) == 0
    steps = json.loads(capsys.readouterr().out)["steps"]
    assert steps[0] == ["(empty-area2 yellow-brick)"] and len(steps) == 5
    assert (
        main(["plan", "--scenario", "brick_layering", str(BRICK / "problems/after_step3.pddl")])
        == 0
    )
    assert capsys.readouterr().out.splitlines()[0] == "1: (empty-area3 green-brick)"


def test_unsolvable_exits_3(capsys: pytest.CaptureFixture[str]) -> None:
    args = ["plan", str(DATA / "pigeonhole-domain.pddl"), str(DATA / "pigeonhole-3in2.pddl")]
    assert main(args) == 3  # EXIT_UNSOLVABLE, distinct from argparse's usage errors (2)
    assert "unsolvable" in capsys.readouterr().err
    assert main([*args, "--json"]) == 3
    data = json.loads(capsys.readouterr().out)
    assert data["solvable"] is False and data["steps"] is None and "termination" in data["reason"]


def test_bad_input_exits_1(capsys: pytest.CaptureFixture[str]) -> None:
    bad = DATA / "bad" / "undefined-object-problem.pddl"
    assert main(["plan", str(DATA / "gripper-domain.pddl"), str(bad)]) == 1
    err = capsys.readouterr().err
    assert "undefined-object-problem.pddl:5" in err and "ball9" in err
    assert main(["plan", str(DATA / "gripper-domain.pddl")]) == 1
    assert "expected DOMAIN PROBLEM" in capsys.readouterr().err
    assert main(["plan", "--scenario", "brick_layering", "nope"]) == 1
    assert "after_step2" in capsys.readouterr().err
    assert main(["plan", "--scenario", "no_such_scenario"]) == 1


def test_usage_error_and_unsolvable_differ(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["plan", "--no-such-option"])
    assert info.value.code == 2
    capsys.readouterr()
    with pytest.raises(SystemExit):
        main(["plan", "--help"])
    assert "3    plan: the problem is unsolvable" in capsys.readouterr().out


def test_scenario_positional_name_folder_or_yaml(capsys: pytest.CaptureFixture[str]) -> None:
    for target in ("brick_layering", str(BRICK), str(BRICK / "scenario.yaml")):
        assert main(["plan", target, "--json"]) == 0, target
        assert json.loads(capsys.readouterr().out)["length"] == 4
    assert main(["plan", "brick_layering", "after_step2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["length"] > 4


def test_json_path_is_written_atomically_with_meta(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "plan.json"
    assert main(["plan", "brick_layering", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    assert data["length"] == 4 and data["meta"]["problem"]["sha256"]
    assert main(["plan", "brick_layering", "--json", str(out)]) == 1  # exists: refused
    assert "pass --force" in capsys.readouterr().err
    assert main(["plan", "brick_layering", "--json", str(out), "--force"]) == 0


LENIENT = """(define (domain d) (:requirements :strips :typing)
  (:types area - object area - object)
  (:predicates (at ?a - area) (in ?x ?x))
  (:functions (total-cost) - number)
  (:action go :parameters (?a ?b - area) :precondition (at?a)
    :effect (and (not (at ?a)) (at ?b) (increase (total-cost) 5))))
"""
LENIENT_PROBLEM = """(define (problem p) (:domain d) (:objects x y - area)
  (:init (at x) (= (total-cost) 0)) (:goal (at y)) (:metric minimize (total-cost)))
"""


def test_strict_flag_and_cost_report(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], every_plan_checked: list
) -> None:
    d, p = tmp_path / "d.pddl", tmp_path / "p.pddl"
    d.write_text(LENIENT)
    p.write_text(LENIENT_PROBLEM)
    assert main(["plan", str(d), str(p)]) == 0
    out = capsys.readouterr()
    assert out.out.splitlines() == ["1: (go x y)"]
    assert "total cost 5" in out.err
    assert len(every_plan_checked) == 1
    assert main(["plan", str(d), str(p), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["cost"] == 5
    assert main(["plan", "--strict", str(d), str(p)]) == 1
    err = capsys.readouterr().err
    assert f"{d}:5: syntax error: '?' inside the symbol 'at?a'" in err


def test_features_table(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["plan", "--features"]) == 0
    out = capsys.readouterr().out
    for word in (":strips", ":typing", ":negative-preconditions", ":equality", "constants"):
        assert word in out
    assert ":action-costs" in out and ":adl" in out and "step-optimal" in out
