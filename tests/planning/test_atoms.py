"""Atoms and actions: textual form, parsing, canonical order."""

from __future__ import annotations

import pytest

from pgswarm.planning import Action, Atom, PddlError, parse_action, parse_atom


def test_textual_form_round_trips() -> None:
    a = Atom("area1-contains", ("red-brick",))
    assert str(a) == "(area1-contains red-brick)"
    assert parse_atom(str(a)) == a
    assert str(Atom("area1-empty")) == "(area1-empty)"
    assert parse_atom("(AREA1-Empty)") == Atom("area1-empty", ())
    act = parse_action("  (Fill-Area1   Red-Brick) ")
    assert act == Action("fill-area1", ("red-brick",))
    assert str(act) == "(fill-area1 red-brick)"


def test_canonical_order_is_by_name_then_args() -> None:
    acts = [Action("b", ("x",)), Action("a", ("z",)), Action("a", ("y", "q")), Action("a", ())]
    assert sorted(acts) == [
        Action("a", ()),
        Action("a", ("y", "q")),
        Action("a", ("z",)),
        Action("b", ("x",)),
    ]


@pytest.mark.parametrize(
    "text", ["", "p", "(p) (q)", "(p ?x)", "(not (p))", "()", "(p (q))", "(and (p))"]
)
def test_bad_text_is_rejected(text: str) -> None:
    with pytest.raises(PddlError):
        parse_atom(text)
