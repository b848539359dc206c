"""The s-expression reader: structure, line numbers, comments, case, syntax errors."""

from __future__ import annotations

import pytest

from pgswarm.planning.errors import PddlError
from pgswarm.planning.sexpr import SList, Symbol, read_sexprs


def test_nested_lists_with_lines_and_comments() -> None:
    text = "; header\n(define (Domain X)\n  ; note (not a list\n  (:predicates (p ?a)))\n(b)"
    nodes = read_sexprs(text)
    assert len(nodes) == 2
    root = nodes[0]
    assert isinstance(root, SList) and root.line == 2
    assert str(root) == "(define (domain x) (:predicates (p ?a)))"
    preds = root.items[2]
    assert isinstance(preds, SList) and preds.line == 4
    inner = preds.items[1]
    assert isinstance(inner, SList)
    assert inner.items[1] == Symbol("?a", 4)
    assert isinstance(nodes[1], SList) and nodes[1].line == 5


def test_symbols_outside_lists_are_kept() -> None:
    nodes = read_sexprs("a (b)")
    assert isinstance(nodes[0], Symbol) and nodes[0].text == "a"


@pytest.mark.parametrize(
    ("text", "line", "words"),
    [
        ("(a\n(b)\n", 1, "never closed"),
        ("(a)\n\n)", 3, "unexpected ')'"),
        ("(a\n  b,c)", 2, "unexpected characters"),
    ],
)
def test_syntax_errors_carry_the_line(text: str, line: int, words: str) -> None:
    with pytest.raises(PddlError) as info:
        read_sexprs(text, "x.pddl")
    assert info.value.line == line
    assert words in str(info.value)
    assert str(info.value).startswith(f"x.pddl:{line}: syntax error")
