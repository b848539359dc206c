"""PlanningProblem: ground atoms, parameters, new initial states with validation."""

from __future__ import annotations

from collections.abc import Callable

import pytest

from pgswarm.planning import Atom, PddlError, PlanningProblem

from .conftest import data_problem, scenario_problem


def test_atoms_are_every_type_correct_ground_atom_sorted() -> None:
    p = scenario_problem("brick_layering")
    atoms = p.atoms()
    assert atoms == tuple(sorted(atoms))
    # 4 nullary emptiness atoms + 4 areas x 4 bricks
    assert len(atoms) == 4 + 16
    assert Atom("area3-contains", ("white-brick",)) in atoms


def test_atoms_respect_types(gripper: Callable[[int], PlanningProblem]) -> None:
    p = gripper(3)
    atoms = p.atoms()
    # at-robby: 2 rooms; at: 3 balls x 2 rooms; free: 2 grippers; carry: 3 x 2
    assert len(atoms) == 2 + 6 + 2 + 6
    assert Atom("at", ("rooma", "ball1")) not in atoms
    assert len(set(atoms)) == len(atoms)


def test_either_types_in_atoms() -> None:
    p = data_problem("logistics-domain", "logistics-2cities")
    ins = [a for a in p.atoms() if a.predicate == "in"]
    # packages p1 p2 in vehicles t1 t2 plane
    assert len(ins) == 6


def test_action_parameters() -> None:
    p = scenario_problem("brick_layering")
    assert p.action_parameters("fill-area1") == ("?item",)
    assert p.action_parameters("FILL-AREA1") == ("?item",)
    with pytest.raises(PddlError, match=r"unknown action 'fly'.*'empty-area1'"):
        p.action_parameters("fly")


def test_with_initial_replaces_the_state_and_validates() -> None:
    p = scenario_problem("brick_layering")
    state = {Atom("area1-empty"), Atom("area2-contains", ("yellow-brick",))}
    q = p.with_initial(state)
    assert q.initial == frozenset(state)
    assert q.goal_pos == p.goal_pos and q.name == p.name
    assert p.initial != q.initial  # the original is untouched
    with pytest.raises(PddlError, match="unknown predicate 'area9-empty'"):
        p.with_initial([Atom("area9-empty")])
    with pytest.raises(PddlError, match="wrong arity"):
        p.with_initial([Atom("area1-empty", ("red-brick",))])
    with pytest.raises(PddlError, match="undefined object 'blue-brick'"):
        p.with_initial([Atom("area1-contains", ("blue-brick",))])


def test_with_initial_checks_types(gripper: Callable[[int], PlanningProblem]) -> None:
    with pytest.raises(PddlError, match="type mismatch"):
        gripper(1).with_initial([Atom("free", ("ball1",))])


def test_with_goal() -> None:
    p = scenario_problem("brick_layering")
    q = p.with_goal([Atom("area1-contains", ("red-brick",))], [Atom("area2-empty")])
    assert q.goal_neg == {Atom("area2-empty")}
    with pytest.raises(PddlError):
        p.with_goal([Atom("nope")])
