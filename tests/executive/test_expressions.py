"""The tiny expression language: syntax, precedence, grounding, and safe failures."""

from __future__ import annotations

import pytest

from pgswarm.executive.expressions import (
    ExpressionError,
    FixedContext,
    Vocabulary,
    compile_expr,
    parse_expr,
)

VOCAB = Vocabulary(
    actions={"fill-a": (("r", "g"),), "noop": ()},
    predicates={"a-has": (("r", "g"),), "a-empty": ()},
    areas={"a": 4, "b": 2},
    world={"r": "red", "g": "green"},
)


def Ctx(counts=None, init=(), reading=None) -> FixedContext:  # noqa: N802
    return FixedContext(counts or {}, frozenset(init), reading)


def ev(text, ctx=None, **binding):
    return compile_expr(parse_expr(text), VOCAB, binding, text).fn(ctx or Ctx())


@pytest.mark.parametrize(
    ("text", "value"),
    [
        ("1 + 2 * 3", 7),
        ("(1 + 2) * 3", 9),
        ("10 - 3 - 2", 5),
        ("-2 + 5", 3),
        ("1 < 2 and 2 < 1 or 3 == 3", 1),
        ("not 1 == 1 or 0", 0),
        ("not (1 == 2)", 1),
        ("if(0, 5, if(1, 6, 7))", 6),
        ("true and not false", 1),
        ("size(a) + size(b)", 6),
        ("4 >= size(a)", 1),
    ],
)
def test_arithmetic_and_logic(text, value):
    assert ev(text) == value


def test_counts_wildcards_init_and_sensor():
    ctx = Ctx(
        {"(fill-a r)": 3, "(fill-a g)": 1, "(noop)": 2},
        init={"(a-has r)"},
        reading={("a", "red"): 2, ("a", "green"): 1},
    )
    assert ev("count(fill-a ?x)", ctx, **{"?x": "r"}) == 3
    assert ev("count(fill-a *)", ctx) == 4
    assert ev("count(noop)", ctx) == 2
    assert ev("init(a-has ?x)", ctx, **{"?x": "r"}) == 1
    assert ev("init(a-has g)", ctx) == 0
    assert ev("sensor(a, ?x)", ctx, **{"?x": "r"}) == 2  # translated r -> red
    assert ev("sensor(a)", ctx) == 3
    assert ev("sensed(a) and not sensed(b)", ctx) == 1
    assert ev("viewed(a)", ctx) == 0  # the external sensor's report
    viewed = FixedContext(reading={("a", "red"): 2}, by_robot=True)
    assert ev("viewed(a) and not viewed(b)", viewed) == 1
    assert compile_expr(parse_expr("viewed(a)"), VOCAB, {}).uses_sensor
    compiled = compile_expr(parse_expr("count(fill-a *) > 0"), VOCAB, {})
    assert compiled.counts == {"(fill-a r)", "(fill-a g)"}
    assert not compiled.uses_sensor


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("1 +", "end"),
        ("1 2", "unexpected '2'"),
        ("count(fill-a ?y)", "unknown parameter '?y'"),
        ("count(fill-b r)", "unknown action 'fill-b'"),
        ("count(fill-a blue)", "object 'blue'"),
        ("init(a-full)", "unknown predicate 'a-full'"),
        ("size(c)", "unknown area 'c'"),
        ("x.y", "unexpected character '.'"),
        ("eval(1)", "unknown name 'eval'"),
        ("if(1, 2)", "expected ','"),
        ("", "non-empty"),
    ],
)
def test_errors(text, words):
    with pytest.raises(ExpressionError) as info:
        compile_expr(parse_expr(text), VOCAB, {"?x": "r"}, text)
    assert words in str(info.value)
