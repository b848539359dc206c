"""An independent plan checker for the tests: deliberately simple, sharing no code with pgswarm.

It reads the PDDL itself (its own tokenizer, no pgswarm import), instantiates each planned action
from its schema by substitution, and checks a parallel plan under the standard semantics:

- every action of a step is applicable in the state before the step;
- no two actions of a step interfere: neither deletes (even if it also re-adds) an atom that the
  other needs or adds, and neither adds an atom that the other needs false;
- executing the step's actions one after another, in the listed order and in reverse order,
  is possible and gives the same state (so any order, or all at once, works);
- the goal holds at the end.

It understands what the IPC STRIPS domains use: typing, ``not``, ``=``, ``and``, constants,
``(increase (total-cost) N)`` or ``(increase (total-cost) (f ?x))`` with ``(= (f a) N)`` in the
problem's init. ``check_plan`` returns the plan's total cost (0 without costs).
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["CheckModel", "check_plan", "load", "parse_action_text"]

Tree = Any  # str or list of Tree
Fact = tuple[str, ...]


def _read(text: str) -> list[Tree]:
    text = re.sub(r";[^\n]*", " ", text).lower()
    # A variable glued to a name, "(aircraft?a)": split before the "?".
    tokens = re.findall(r"\(|\)|\?[^\s()?]+|[^\s()?]+", text)
    stack: list[list[Tree]] = [[]]
    for tok in tokens:
        if tok == "(":
            stack.append([])
        elif tok == ")":
            done = stack.pop()
            stack[-1].append(done)
        else:
            stack[-1].append(tok)
    assert len(stack) == 1, "unbalanced parentheses"
    return stack[0]


def _typed(items: Sequence[Tree]) -> list[tuple[str, list[str]]]:
    out: list[tuple[str, list[str]]] = []
    pending: list[str] = []
    i = 0
    while i < len(items):
        if items[i] == "-":
            t = items[i + 1]
            types = t[1:] if isinstance(t, list) else [t]
            out += [(n, types) for n in pending]
            pending = []
            i += 2
        else:
            pending.append(items[i])
            i += 1
    return out + [(n, ["object"]) for n in pending]


@dataclass
class _Schema:
    params: list[tuple[str, list[str]]]
    pre: Tree
    eff: Tree


@dataclass
class CheckModel:
    """What the checker knows of a domain + problem (its own reading of the files)."""

    parents: dict[str, set[str]] = field(default_factory=dict)
    schemas: dict[str, _Schema] = field(default_factory=dict)
    objects: dict[str, str] = field(default_factory=dict)
    init: set[Fact] = field(default_factory=set)
    numbers: dict[Fact, float] = field(default_factory=dict)
    goal: Tree = field(default_factory=list)

    def is_a(self, t: str, want: str) -> bool:
        seen, todo = set(), [t]
        while todo:
            x = todo.pop()
            if x == want or want == "object":
                return True
            if x not in seen:
                seen.add(x)
                todo += self.parents.get(x, ())
        return False


def load_texts(domain_text: str, problem_text: str) -> CheckModel:
    """A CheckModel from the texts of a domain and a problem file."""
    m = CheckModel()
    (dom,) = _read(domain_text)
    for sec in dom[2:]:
        if sec[0] == ":types":
            for name, ps in _typed(sec[1:]):
                m.parents.setdefault(name, set()).update(ps)
        elif sec[0] == ":constants":
            for name, ts in _typed(sec[1:]):
                m.objects[name] = ts[0]
        elif sec[0] == ":action":
            kv = dict(zip(sec[2::2], sec[3::2], strict=False))
            m.schemas[sec[1]] = _Schema(
                _typed(kv.get(":parameters", [])), kv.get(":precondition", []), kv[":effect"]
            )
    (prob,) = _read(problem_text)
    for sec in prob[2:]:
        if sec[0] == ":objects":
            for name, ts in _typed(sec[1:]):
                m.objects[name] = ts[0]
        elif sec[0] == ":init":
            for fact in sec[1:]:
                if fact[0] == "=":
                    m.numbers[tuple(fact[1])] = float(fact[2])
                else:
                    m.init.add(tuple(fact))
        elif sec[0] == ":goal":
            m.goal = sec[1]
    return m


def load(domain: str | Path, problem: str | Path) -> CheckModel:
    """A CheckModel from a domain and a problem file."""
    return load_texts(Path(domain).read_text(), Path(problem).read_text())


def parse_action_text(text: str) -> Fact:
    """``"(move a b)"`` -> ``("move", "a", "b")``."""
    (tree,) = _read(text)
    return tuple(tree)


def _sub(tree: Tree, b: dict[str, str]) -> Tree:
    if isinstance(tree, list):
        return [_sub(x, b) for x in tree]
    return b.get(tree, tree)


def _holds(f: Tree, state: set[Fact]) -> bool:
    if not f:
        return True
    if f[0] == "and":
        return all(_holds(x, state) for x in f[1:])
    if f[0] == "not":
        return not _holds(f[1], state)
    if f[0] == "=":
        return bool(f[1] == f[2])
    return tuple(f) in state


def _literals(f: Tree, positive: bool = True) -> Iterable[tuple[bool, Tree]]:
    if not f:
        return
    if f[0] == "and":
        for x in f[1:]:
            yield from _literals(x, positive)
    elif f[0] == "not":
        yield from _literals(f[1], not positive)
    else:
        yield positive, f


@dataclass
class _Inst:
    text: str
    pre: Tree
    pre_pos: set[Fact]
    pre_neg: set[Fact]
    add: set[Fact]
    dele: set[Fact]
    cost: float


def _instantiate(m: CheckModel, act: Fact) -> _Inst:
    text = "(" + " ".join(act) + ")"
    schema = m.schemas.get(act[0])
    assert schema is not None, f"{text}: no such action"
    assert len(act) - 1 == len(schema.params), f"{text}: wrong number of arguments"
    b: dict[str, str] = {}
    for (var, types), obj in zip(schema.params, act[1:], strict=True):
        assert obj in m.objects, f"{text}: unknown object {obj}"
        assert any(m.is_a(m.objects[obj], t) for t in types), f"{text}: {obj} is not a {types}"
        b[var] = obj
    pre = _sub(schema.pre, b)
    inst = _Inst(text, pre, set(), set(), set(), set(), 0.0)
    for pos, lit in _literals(pre):
        if lit[0] != "=":
            (inst.pre_pos if pos else inst.pre_neg).add(tuple(lit))
    for pos, lit in _literals(_sub(schema.eff, b)):
        if lit[0] == "increase":
            amount = lit[2]
            inst.cost += m.numbers[tuple(amount)] if isinstance(amount, list) else float(amount)
        else:
            (inst.add if pos else inst.dele).add(tuple(lit))
    return inst


def _apply(state: set[Fact], acts: Sequence[_Inst]) -> set[Fact]:
    for a in acts:
        assert _holds(a.pre, state), f"{a.text} not applicable in sequence"
        state = (state - a.dele) | a.add
    return state


def check_plan(m: CheckModel, steps: Sequence[Sequence[str | Fact]]) -> float:
    """Raise AssertionError unless the parallel plan solves the problem; return its total cost.

    steps: one sequence of actions a step, each ``"(name a b)"`` or ``("name", "a", "b")``.
    """
    state = set(m.init)
    total = 0.0
    for i, step in enumerate(steps, 1):
        acts = [
            _instantiate(m, parse_action_text(a) if isinstance(a, str) else tuple(a)) for a in step
        ]
        assert len({a.text for a in acts}) == len(acts), f"step {i}: an action twice"
        for a in acts:
            assert _holds(a.pre, state), f"step {i}: {a.text} not applicable"
        for a in acts:
            for b in acts:
                if a is b:
                    continue
                clash = a.dele & (b.pre_pos | b.add)
                assert not clash, f"step {i}: {a.text} deletes {clash} needed/added by {b.text}"
                clash = a.add & b.pre_neg
                assert not clash, f"step {i}: {a.text} adds {clash} that {b.text} needs false"
        forward = _apply(set(state), acts)
        assert forward == _apply(set(state), acts[::-1]), f"step {i}: order matters"
        state = forward
        total += sum(a.cost for a in acts)
    assert _holds(m.goal, state), "goal not reached"
    return total


def _atom_tree(pred: str, args: Iterable[str]) -> list[str]:
    return [pred, *args]


def model_from_problem(problem: Any) -> CheckModel:
    """A CheckModel from a parsed ``PlanningProblem`` (duck-typed; nothing imported).

    For problems built in code or re-rooted with ``with_initial``: it takes the lifted schemas,
    objects, initial state and goal as data and does its own substitution and semantics; only
    the reading of the PDDL text is shared with the planner (``load`` avoids even that).
    """
    m = CheckModel()
    dom = problem.domain
    for t, parent in dom.types.items():
        if parent is not None:
            m.parents.setdefault(t, set()).add(parent)
    for name, s in dom.schemas.items():
        pre: list[Tree] = ["and"]
        pre += [_atom_tree(a.predicate, a.args) for a in s.pre.pos]
        pre += [["not", _atom_tree(a.predicate, a.args)] for a in s.pre.neg]
        pre += [["=", a, b] for a, b in s.pre.eq]
        pre += [["not", ["=", a, b]] for a, b in s.pre.neq]
        eff: list[Tree] = ["and"]
        eff += [["not", _atom_tree(a.predicate, a.args)] for a in s.delete]
        eff += [_atom_tree(a.predicate, a.args) for a in s.add]
        if getattr(s, "cost", 0):
            eff.append(["increase", ["total-cost"], str(s.cost)])
        for term in getattr(s, "cost_terms", ()):
            eff.append(["increase", ["total-cost"], _atom_tree(term.predicate, term.args)])
        params = [(p, list(t)) for p, t in zip(s.params, s.types, strict=True)]
        m.schemas[name] = _Schema(params, pre, eff)
    m.objects = dict(problem.objects)
    m.init = {(a.predicate, *a.args) for a in problem.initial}
    m.numbers = {(a.predicate, *a.args): v for a, v in getattr(problem, "numbers", {}).items()}
    goal: list[Tree] = ["and"]
    goal += [_atom_tree(a.predicate, a.args) for a in problem.goal_pos]
    goal += [["not", _atom_tree(a.predicate, a.args)] for a in problem.goal_neg]
    m.goal = goal
    return m


def plan_steps(plan: Any) -> list[list[str]]:
    """A ParallelPlan's steps as action texts."""
    return [[str(a) for a in step] for step in plan]


def install(monkeypatch: Any, *modules: Any) -> list[Any]:
    """Check every plan that ``make_plan`` or ``graphplan`` returns while a test runs.

    Wraps ``ground`` (to remember each task's problem) and ``graphplan`` in the planner's
    modules and in the given test ``modules``; each returned plan goes through
    :func:`check_plan` on :func:`model_from_problem`, and its reported cost must match.
    Returns the list of checked plans (tests may assert that their plans were seen).
    """
    import importlib

    package = importlib.import_module("pgswarm.planning")
    gp_mod = importlib.import_module("pgswarm.planning.graphplan")
    gr_mod = importlib.import_module("pgswarm.planning.grounding")
    planner_mod = importlib.import_module("pgswarm.planning.planner")

    real_ground, real_graphplan = gr_mod.ground, gp_mod.graphplan
    origin: dict[int, tuple[Any, Any]] = {}
    checked: list[Any] = []

    def ground(problem: Any) -> Any:
        task = real_ground(problem)
        origin[id(task)] = (task, problem)
        return task

    def graphplan(task: Any, **kw: Any) -> Any:
        plan = real_graphplan(task, **kw)
        entry = origin.get(id(task))
        assert entry is not None and entry[0] is task, "plan of a task not made by ground()"
        cost = check_plan(model_from_problem(entry[1]), plan_steps(plan))
        if "cost" in plan.info:
            assert abs(plan.info["cost"] - cost) < 1e-9, (plan.info["cost"], cost)
        checked.append(plan)
        return plan

    for mod in (package, gr_mod, planner_mod, *modules):
        if callable(getattr(mod, "ground", None)):
            monkeypatch.setattr(mod, "ground", ground)
    for mod in (package, gp_mod, planner_mod, *modules):
        if callable(getattr(mod, "graphplan", None)):
            monkeypatch.setattr(mod, "graphplan", graphplan)
    return checked
