"""ParallelPlan and Step: canonical order, JSON round trip, text form."""

from __future__ import annotations

import json

import pytest

from pgswarm.planning import Action, ParallelPlan, PddlError, Step, parse_action


def a(text: str) -> Action:
    return parse_action(text)


def test_step_sorts_and_dedupes_actions() -> None:
    s = Step((a("(z x)"), a("(b y)"), a("(b y)"), a("(b x)")))
    assert s.actions == (a("(b x)"), a("(b y)"), a("(z x)"))
    assert len(s) == 3
    assert Step((a("(q)"), a("(p)"))) == Step((a("(p)"), a("(q)")))


def test_plan_basics_and_json_round_trip() -> None:
    plan = ParallelPlan.of(
        [[a("(fill-north1 red-brick)"), a("(fill-south1 green-brick)")], [a("(fill-north2 y)")]],
        planner="graphplan",
        time_s=0.001,
    )
    assert len(plan) == 2
    assert plan.actions() == [
        a("(fill-north1 red-brick)"),
        a("(fill-south1 green-brick)"),
        a("(fill-north2 y)"),
    ]
    data = plan.to_json()
    assert data["steps"] == [
        ["(fill-north1 red-brick)", "(fill-south1 green-brick)"],
        ["(fill-north2 y)"],
    ]
    assert data["length"] == 2 and data["actions"] == 3 and data["max_parallel"] == 2
    assert data["planner"] == "graphplan"
    back = ParallelPlan.from_json(json.loads(json.dumps(data)))
    assert back == plan
    assert back.info["planner"] == "graphplan"


def test_info_is_not_compared() -> None:
    p1 = ParallelPlan.of([[a("(p)")]], time_s=1.0)
    p2 = ParallelPlan.of([[a("(p)")]], time_s=2.0)
    assert p1 == p2 and hash(p1) == hash(p2)
    assert p1 != ParallelPlan.of([[a("(q)")]])


def test_format_one_line_per_step() -> None:
    plan = ParallelPlan.of([[a("(b)"), a("(a)")]] + [[a("(c)")]] * 9)
    lines = plan.format().splitlines()
    assert len(lines) == 10
    assert lines[0] == " 1: (a)  (b)"
    assert lines[9] == "10: (c)"
    assert str(ParallelPlan.of([])) == ""


def test_from_json_rejects_bad_shapes() -> None:
    with pytest.raises(PddlError, match="'steps'"):
        ParallelPlan.from_json({"steps": "(a)"})
    with pytest.raises(PddlError):
        ParallelPlan.from_json({"steps": [["(not (a))"]]})
