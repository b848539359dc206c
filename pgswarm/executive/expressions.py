"""A tiny, safe expression language for completion criteria and predicate mappings.

Parsed once at load (no ``eval``), checked against the domain, then *grounded* per ground action
or atom into a closure over an :class:`EvalContext`. Values are integers (comparisons give 0/1).

Grammar (lowest precedence first; ``#`` comments are not allowed)::

    expr   := and ('or' and)*
    and    := not ('and' not)*
    not    := 'not' not | cmp
    cmp    := sum (('==' | '!=' | '>=' | '<=' | '>' | '<') sum)?
    sum    := prod (('+' | '-') prod)*        # put spaces around '-': names contain hyphens
    prod   := unary ('*' unary)*
    unary  := '-' unary | primary
    primary:= INT | 'true' | 'false' | '(' expr ')' | call

Calls::

    count(fill-area1 ?item)    tokens of that ground action in the current epoch (+ inherited);
                               an argument '*' sums over every object that fits it
    init(area1-contains ?item) 1 when the atom holds in the initial state of the current plan
    size(area1)                capacity of the area in the layout in use [bricks]
    sensor(area1, ?item)       bricks of that item's world colour in area1 in the latest fresh
                               external sensor report (0 when none); sensor(area1): all colours
    sensed(area1)              1 when a fresh sensor report observed area1
    viewed(area1)              1 when that report is a robot's own whole view of area1 (its row
                               watch), not the external sensor's
    if(cond, a, b)             a when cond is non-zero, else b

Names are PDDL names (letters, digits, '_' and inner '-'); ``?x`` are parameters of the mapped
action or predicate, replaced by objects when grounded; items given to ``sensor`` are translated
through the mapping's ``objects`` table into world names (``red-brick`` -> ``red``).
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from itertools import product
from typing import Protocol

from pgswarm.errors import PgswarmError, choices

__all__ = [
    "Compiled",
    "EvalContext",
    "Expr",
    "ExpressionError",
    "FixedContext",
    "Vocabulary",
    "compile_expr",
    "parse_expr",
]


class ExpressionError(PgswarmError):
    """A bad expression; the mappings loader re-raises it as a ConfigError naming the key."""


class EvalContext(Protocol):
    """What a grounded expression reads while it is evaluated."""

    def count(self, action: str) -> int:
        """Tokens of the ground action (PDDL text) that the current epoch counts."""
        ...

    def init(self, atom: str) -> bool:
        """Whether the atom (PDDL text) holds in the current plan's initial state."""
        ...

    def sensor(self, area: str, colour: str | None) -> int:
        """Bricks of ``colour`` (None: all colours) in ``area`` in the fresh report (0: none)."""
        ...

    def sensed(self, area: str) -> bool:
        """Whether a fresh sensor report observed ``area``."""
        ...

    def viewed(self, area: str) -> bool:
        """Whether the fresh report observed ``area`` and is a robot's own view."""
        ...


@dataclass(frozen=True)
class FixedContext:
    """An :class:`EvalContext` over fixed data: for evaluating mappings outside a run (tools,
    tests). counts: ground action text -> tokens; init: atoms (text) true initially;
    reading: (area, world colour) -> bricks of a sensor report, or None for no report;
    by_robot: the report is a robot's own view."""

    counts: Mapping[str, int] = field(default_factory=dict)
    init_atoms: frozenset[str] = frozenset()
    reading: Mapping[tuple[str, str], int] | None = None
    by_robot: bool = False

    def count(self, action: str) -> int:
        return self.counts.get(action, 0)

    def init(self, atom: str) -> bool:
        return atom in self.init_atoms

    def sensor(self, area: str, colour: str | None) -> int:
        if self.reading is None:
            return 0
        if colour is None:
            return sum(n for (a, _), n in self.reading.items() if a == area)
        return self.reading.get((area, colour), 0)

    def sensed(self, area: str) -> bool:
        return self.reading is not None and any(a == area for a, _ in self.reading)

    def viewed(self, area: str) -> bool:
        return self.by_robot and self.sensed(area)


@dataclass(frozen=True)
class Vocabulary:
    """The names an expression may use.

    actions / predicates: name -> per argument, the objects that fit it; areas: name -> size
    [bricks]; world: PDDL object -> world name (objects missing here keep their own name).
    """

    actions: Mapping[str, tuple[tuple[str, ...], ...]]
    predicates: Mapping[str, tuple[tuple[str, ...], ...]]
    areas: Mapping[str, int]
    world: Mapping[str, str] = field(default_factory=dict)


# ---------------------------------------------------------------------------- syntax tree


@dataclass(frozen=True)
class Expr:
    """A node of a parsed expression. kind: 'num', 'op', 'not', 'neg', or a call name."""

    kind: str
    value: int = 0
    op: str = ""
    children: tuple[Expr, ...] = ()
    names: tuple[str, ...] = ()
    pos: int = 0


_TOKEN = re.compile(
    r"\s*(?:(?P<num>\d+)|(?P<name>\??[A-Za-z_][A-Za-z0-9_]*(?:-[A-Za-z0-9_]+)*)"
    r"|(?P<op>==|!=|>=|<=|[-+*<>(),]))"
)
_CALLS = ("count", "init", "size", "sensor", "sensed", "viewed", "if")
_CMP = ("==", "!=", ">=", "<=", ">", "<")


class _Parser:
    def __init__(self, text: str):
        self.text = text
        self.toks: list[tuple[str, str, int]] = []
        i = 0
        while i < len(text):
            if text[i:].strip() == "":
                break
            m = _TOKEN.match(text, i)
            if m is None or m.end() == i:
                j = i + len(text[i:]) - len(text[i:].lstrip())
                raise ExpressionError(f"unexpected character {text[j]!r} at column {j + 1}")
            kind = m.lastgroup or ""
            self.toks.append((kind, m.group(kind), m.start(kind)))
            i = m.end()
        self.i = 0

    def peek(self) -> tuple[str, str, int]:
        return self.toks[self.i] if self.i < len(self.toks) else ("end", "", len(self.text))

    def take(self, value: str | None = None) -> tuple[str, str, int]:
        tok = self.peek()
        if value is not None and tok[1] != value:
            got = "the end" if tok[0] == "end" else repr(tok[1])
            raise ExpressionError(f"expected {value!r} at column {tok[2] + 1}, got {got}")
        self.i += 1
        return tok

    def parse(self) -> Expr:
        e = self.expr()
        kind, value, pos = self.peek()
        if kind != "end":
            raise ExpressionError(f"unexpected {value!r} at column {pos + 1}")
        return e

    def expr(self) -> Expr:
        e = self.conj()
        while self.peek()[1] == "or":
            pos = self.take()[2]
            e = Expr("op", op="or", children=(e, self.conj()), pos=pos)
        return e

    def conj(self) -> Expr:
        e = self.neg()
        while self.peek()[1] == "and":
            pos = self.take()[2]
            e = Expr("op", op="and", children=(e, self.neg()), pos=pos)
        return e

    def neg(self) -> Expr:
        if self.peek()[1] == "not":
            pos = self.take()[2]
            return Expr("not", children=(self.neg(),), pos=pos)
        return self.cmp()

    def cmp(self) -> Expr:
        e = self.sum()
        if self.peek()[1] in _CMP:
            _, op, pos = self.take()
            e = Expr("op", op=op, children=(e, self.sum()), pos=pos)
        return e

    def sum(self) -> Expr:
        e = self.prod()
        while self.peek()[1] in ("+", "-"):
            _, op, pos = self.take()
            e = Expr("op", op=op, children=(e, self.prod()), pos=pos)
        return e

    def prod(self) -> Expr:
        e = self.unary()
        while self.peek()[1] == "*":
            pos = self.take()[2]
            e = Expr("op", op="*", children=(e, self.unary()), pos=pos)
        return e

    def unary(self) -> Expr:
        if self.peek()[1] == "-":
            pos = self.take()[2]
            return Expr("neg", children=(self.unary(),), pos=pos)
        return self.primary()

    def primary(self) -> Expr:
        kind, value, pos = self.take()
        if kind == "num":
            return Expr("num", value=int(value), pos=pos)
        if value == "(":
            e = self.expr()
            self.take(")")
            return e
        if value in ("true", "false"):
            return Expr("num", value=int(value == "true"), pos=pos)
        if kind == "name" and value in _CALLS:
            self.take("(")
            return self.call(value, pos)
        if kind == "end":
            raise ExpressionError("unexpected end of expression")
        if kind == "name":
            raise ExpressionError(
                f"unknown name {value!r} at column {pos + 1}; functions: {choices(_CALLS)}"
            )
        raise ExpressionError(f"unexpected {value!r} at column {pos + 1}")

    def word(self, allow_star: bool = False) -> str:
        kind, value, pos = self.take()
        if kind == "name" or (allow_star and value == "*"):
            return value
        got = "the end" if kind == "end" else repr(value)
        raise ExpressionError(f"expected a name at column {pos + 1}, got {got}")

    def call(self, fn: str, pos: int) -> Expr:
        if fn in ("count", "init"):
            words = [self.word()]
            while self.peek()[1] != ")":
                words.append(self.word(allow_star=fn == "count"))
            self.take(")")
            return Expr(fn, names=tuple(words), pos=pos)
        if fn == "if":
            args = [self.expr()]
            for _ in range(2):
                self.take(",")
                args.append(self.expr())
            self.take(")")
            return Expr(fn, children=tuple(args), pos=pos)
        words = [self.word()]
        if fn == "sensor" and self.peek()[1] == ",":
            self.take(",")
            words.append(self.word())
        self.take(")")
        return Expr(fn, names=tuple(words), pos=pos)


def parse_expr(text: str) -> Expr:
    """Parse an expression (see the module docstring). Raises ExpressionError."""
    if not isinstance(text, str) or not text.strip():
        raise ExpressionError(f"expected a non-empty expression string, got {text!r}")
    return _Parser(text).parse()


# ---------------------------------------------------------------------------- grounding


@dataclass(frozen=True)
class Compiled:
    """A grounded expression.

    fn: evaluates it; counts: PDDL texts of the ground actions it counts; uses_sensor: whether
    it reads sensor reports; uses_init: whether it reads the plan's initial state.
    """

    fn: Callable[[EvalContext], int]
    counts: frozenset[str]
    uses_sensor: bool
    uses_init: bool
    text: str = ""


def _ground_args(
    e: Expr, pools: tuple[tuple[str, ...], ...], binding: Mapping[str, str], what: str
) -> list[tuple[str, ...]]:
    name, args = e.names[0], e.names[1:]
    if len(args) != len(pools):
        raise ExpressionError(
            f"{e.kind}({' '.join(e.names)}): {what} '{name}' takes {len(pools)} argument(s), "
            f"got {len(args)}"
        )
    options: list[tuple[str, ...]] = []
    for arg, pool in zip(args, pools, strict=True):
        if arg == "*":
            options.append(pool)
            continue
        obj = binding.get(arg, "?") if arg.startswith("?") else arg
        if arg.startswith("?") and arg not in binding:
            raise ExpressionError(
                f"unknown parameter '{arg}' in {e.kind}({' '.join(e.names)}); "
                f"parameters: {choices(binding) or 'none'}"
            )
        if obj not in pool:
            raise ExpressionError(
                f"object '{obj}' does not fit {what} '{name}' in {e.kind}({' '.join(e.names)}); "
                f"objects: {choices(pool)}"
            )
        options.append((obj,))
    return [tuple(p) for p in product(*options)]


class _Builder:
    def __init__(self, vocab: Vocabulary, binding: Mapping[str, str]):
        self.vocab = vocab
        self.binding = binding
        self.counts: set[str] = set()
        self.uses_sensor = False
        self.uses_init = False

    def area(self, e: Expr) -> str:
        area = e.names[0]
        if area not in self.vocab.areas:
            raise ExpressionError(
                f"unknown area '{area}' in {e.kind}(...); areas: {choices(self.vocab.areas)}"
            )
        return area

    def build(self, e: Expr) -> Callable[[EvalContext], int]:
        k = e.kind
        if k == "num":
            v = e.value
            return lambda c: v
        if k == "not":
            a = self.build(e.children[0])
            return lambda c: 0 if a(c) else 1
        if k == "neg":
            a = self.build(e.children[0])
            return lambda c: -a(c)
        if k == "op":
            return self.binop(e.op, self.build(e.children[0]), self.build(e.children[1]))
        if k == "count":
            name = e.names[0]
            if name not in self.vocab.actions:
                raise ExpressionError(
                    f"unknown action '{name}' in count(...); actions: {choices(self.vocab.actions)}"
                )
            keys = tuple(
                "(" + " ".join((name, *args)) + ")"
                for args in _ground_args(e, self.vocab.actions[name], self.binding, "action")
            )
            self.counts.update(keys)
            if len(keys) == 1:
                key = keys[0]
                return lambda c: c.count(key)
            return lambda c: sum(c.count(key) for key in keys)
        if k == "init":
            name = e.names[0]
            if name not in self.vocab.predicates:
                raise ExpressionError(
                    f"unknown predicate '{name}' in init(...); "
                    f"predicates: {choices(self.vocab.predicates)}"
                )
            grounds = _ground_args(e, self.vocab.predicates[name], self.binding, "predicate")
            atom = "(" + " ".join((name, *grounds[0])) + ")"
            self.uses_init = True
            return lambda c: int(c.init(atom))
        if k == "size":
            v = self.vocab.areas[self.area(e)]
            return lambda c: v
        if k == "sensed":
            area = self.area(e)
            self.uses_sensor = True
            return lambda c: int(c.sensed(area))
        if k == "viewed":
            area = self.area(e)
            self.uses_sensor = True
            return lambda c: int(c.viewed(area))
        if k == "sensor":
            area = self.area(e)
            self.uses_sensor = True
            if len(e.names) == 1:
                return lambda c: c.sensor(area, None)
            item = e.names[1]
            if item.startswith("?"):
                if item not in self.binding:
                    raise ExpressionError(
                        f"unknown parameter '{item}' in sensor(...); "
                        f"parameters: {choices(self.binding) or 'none'}"
                    )
                item = self.binding[item]
            colour = self.vocab.world.get(item, item)
            return lambda c: c.sensor(area, colour)
        if k == "if":
            cond, a, b = (self.build(x) for x in e.children)
            return lambda c: a(c) if cond(c) else b(c)
        raise ExpressionError(f"unknown expression kind {k!r}")  # pragma: no cover

    @staticmethod
    def binop(
        op: str, a: Callable[[EvalContext], int], b: Callable[[EvalContext], int]
    ) -> Callable[[EvalContext], int]:
        if op == "+":
            return lambda c: a(c) + b(c)
        if op == "-":
            return lambda c: a(c) - b(c)
        if op == "*":
            return lambda c: a(c) * b(c)
        if op == "==":
            return lambda c: int(a(c) == b(c))
        if op == "!=":
            return lambda c: int(a(c) != b(c))
        if op == ">=":
            return lambda c: int(a(c) >= b(c))
        if op == "<=":
            return lambda c: int(a(c) <= b(c))
        if op == ">":
            return lambda c: int(a(c) > b(c))
        if op == "<":
            return lambda c: int(a(c) < b(c))
        if op == "and":
            return lambda c: int(bool(a(c)) and bool(b(c)))
        if op == "or":
            return lambda c: int(bool(a(c)) or bool(b(c)))
        raise ExpressionError(f"unknown operator {op!r}")  # pragma: no cover


def compile_expr(
    expr: Expr, vocab: Vocabulary, binding: Mapping[str, str], text: str = ""
) -> Compiled:
    """Ground ``expr`` with ``binding`` (parameter -> object). Raises ExpressionError."""
    b = _Builder(vocab, binding)
    fn = b.build(expr)
    return Compiled(fn, frozenset(b.counts), b.uses_sensor, b.uses_init, text)
