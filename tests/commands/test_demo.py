"""``pgswarm demo``: the Brick Layering plan and the paper's adaptability replans."""

from __future__ import annotations

import argparse
import json

import pytest

from pgswarm.cli import main
from pgswarm.commands.demo import adaptability_state, run_demo
from pgswarm.planning import Atom, load_problem, make_plan
from pgswarm.scenario import load_scenario


def test_demo_prints_plan_and_replans(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["demo", "--plan-only"]) == 0
    out = capsys.readouterr().out
    assert "step 1: (fill-area1 red-brick)" in out
    assert "step 4: (fill-area4 white-brick)" in out
    assert "after step 2: 5 steps" in out
    assert "prepends (empty-area2 yellow-brick) to the original plan" in out
    assert (
        "prepends (empty-area4 white-brick) (empty-area3 green-brick) (empty-area2 yellow-brick)"
        in out
    )


def test_run_demo_other_scenario(capsys: pytest.CaptureFixture[str]) -> None:
    assert run_demo(argparse.Namespace(scenario="two_walls", plan_only=True)) == 0
    out = capsys.readouterr().out
    assert "(fill-north1 red-brick)  (fill-south1 green-brick)   [2 groups]" in out
    assert "Adaptability" not in out


def test_adaptability_state_matches_the_problem_files() -> None:
    sc = load_scenario("brick_layering")
    problem = load_problem(sc.domain_path, sc.problem_path)
    plan = make_plan(problem)
    for k in (2, 3, 4):
        state = adaptability_state(problem, plan, k)
        expected = load_problem(sc.domain_path, sc.directory / f"problems/after_step{k}.pddl")
        assert state == expected.initial
        assert Atom("area1-empty") in state


def test_demo_runs_the_worlds(tmp_path, capsys: pytest.CaptureFixture[str]) -> None:  # type: ignore[no-untyped-def]
    args = ["demo", "--agents", "8", "--out", str(tmp_path)]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "completed" in out
    assert "world=twin fidelity=twin" in out
    for name in (
        "flat.png",
        "flat.json",
        "twin_run.png",
        "twin_run.json",
        "twin.png",
        "twin_r0.png",
    ):
        assert (tmp_path / name).is_file(), name
    flat = json.loads((tmp_path / "flat.json").read_text())
    assert flat["outcome"] == "completed" and flat["world_goal"]
    twin = json.loads((tmp_path / "twin_run.json").read_text())
    # The twin run's outcome is whatever it was, said in the output either way.
    assert twin["outcome"] in {"completed", "tick_limit", "goal_not_held", "replan_storm"}
    assert twin["outcome"] == "completed" or f"the twin run ended '{twin['outcome']}'" in out
