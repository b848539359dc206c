"""Grounding: only reachable atoms and actions, static negatives, equality, instantiate."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from pgswarm.planning import (
    Action,
    Atom,
    PddlError,
    PlanningProblem,
    ground,
    instantiate,
    parse_domain,
    parse_problem,
)

from .conftest import scenario_problem

TOY = """(define (domain toy) (:requirements :strips :typing :negative-preconditions)
  (:types spot)
  (:constants home - spot)
  (:predicates (a) (b) (c) (blocked ?s - spot) (in ?s - spot) (p))
  (:action x :parameters () :precondition (a) :effect (b))
  (:action y :parameters () :precondition (c) :effect (a))
  (:action put :parameters (?s - spot) :precondition (and (b) (not (blocked ?s)))
    :effect (in ?s))
  (:action go-home :parameters () :precondition (in home) :effect (and (p) (not (p)))))"""


def toy(init: str) -> PlanningProblem:
    dom = parse_domain(TOY)
    return parse_problem(
        f"(define (problem t) (:domain toy) (:objects s1 s2 - spot) (:init {init}) (:goal (p)))",
        dom,
    )


def test_only_reachable_atoms_and_actions() -> None:
    task = ground(toy("(a) (blocked s1)"))
    names = [str(ga) for ga in task.actions]
    assert names == sorted(names)
    assert "(y)" not in names  # needs (c), never reachable
    assert "(x)" in names
    assert Atom("c") not in task.facts
    assert Atom("b") in task.facts
    # (blocked s1) is static and true: put s1 is never applicable and is pruned
    assert "(put s1)" not in names
    assert {"(put s2)", "(put home)", "(go-home)"} <= set(names)
    assert task.facts == tuple(sorted(task.facts))


def test_nothing_reachable_without_the_trigger() -> None:
    task = ground(toy("(blocked s1)"))
    assert task.actions == ()
    assert task.facts == (Atom("blocked", ("s1",)),)


def test_add_wins_over_delete() -> None:
    task = ground(toy("(a)"))
    ga = task.action(Action("go-home"))
    assert ga is not None
    assert ga.add == {Atom("p")} and ga.delete == frozenset()
    assert ga.apply({Atom("p")}) == {Atom("p")}


def test_equality_prunes_self_moves(gripper: Callable[[int], PlanningProblem]) -> None:
    task = ground(gripper(1))
    moves = [ga.action for ga in task.actions if ga.name == "move"]
    assert moves == [Action("move", ("rooma", "roomb")), Action("move", ("roomb", "rooma"))]
    # 1 ball x 2 rooms x 2 grippers for pick and drop, 2 moves
    assert len(task.actions) == 2 + 4 + 4


def test_brick_layering_grounding() -> None:
    task = ground(scenario_problem("brick_layering"))
    assert len(task.actions) == 32  # fill and empty, 4 areas x 4 bricks
    assert len(task.facts) == 20
    fill = task.action(Action("fill-area2", ("yellow-brick",)))
    assert fill is not None
    assert fill.pre_pos == {Atom("area2-empty"), Atom("area3-empty"), Atom("area4-empty")}
    assert fill.add == {Atom("area2-contains", ("yellow-brick",))}
    assert fill.delete == {Atom("area2-empty")}
    assert task.action(Action("fill-area2", ("blue-brick",))) is None


def test_instantiate_checks_names_arity_objects_types(
    gripper: Callable[[int], PlanningProblem],
) -> None:
    p = gripper(1)
    ga = instantiate(p, Action("pick", ("ball1", "roomb", "left")))
    assert ga is not None and ga.pre_pos == {
        Atom("at", ("ball1", "roomb")),
        Atom("at-robby", ("roomb",)),
        Atom("free", ("left",)),
    }
    assert instantiate(p, Action("move", ("rooma", "rooma"))) is None  # (not (= ?from ?to))
    for bad, words in [
        (Action("fly", ()), "unknown action 'fly'"),
        (Action("move", ("rooma",)), "wrong arity"),
        (Action("move", ("rooma", "roomz")), "undefined object 'roomz'"),
        (Action("move", ("rooma", "ball1")), "type mismatch"),
    ]:
        with pytest.raises(PddlError, match=words):
            instantiate(p, bad)


def test_goal_reached_uses_negative_goals() -> None:
    p = scenario_problem("brick_layering")
    task = ground(p.with_goal([Atom("area1-empty")], [Atom("area2-empty")]))
    assert not task.goal_reached({Atom("area1-empty"), Atom("area2-empty")})
    assert task.goal_reached({Atom("area1-empty")})
