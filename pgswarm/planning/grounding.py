"""Grounding: a lifted :class:`PlanningProblem` -> a STRIPS :class:`Task` of reachable parts.

Reachability is the relaxed fixpoint from the initial state (delete effects and negative
preconditions on fluents ignored): only atoms that some sequence of actions could make true and
actions whose positive preconditions are all such atoms are kept. Negative preconditions on
static predicates (never in an effect) and equality constraints are decided here. Action costs
are evaluated here from the problem's numeric init (an action whose cost term has no value is
not applicable, as in PDDL, and is dropped).
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator, Mapping
from collections.abc import Set as AbstractSet
from dataclasses import dataclass
from functools import cached_property

from pgswarm.errors import choices
from pgswarm.planning.atoms import Action, Atom
from pgswarm.planning.errors import PddlError
from pgswarm.planning.problem import LiftedAtom, PlanningProblem, Schema

__all__ = ["GroundAction", "Task", "ground", "instantiate"]


@dataclass(frozen=True)
class GroundAction:
    """A STRIPS action with its ground precondition and effects.

    ``delete`` never overlaps ``add`` (PDDL applies deletes first, so an atom both deleted and
    added ends up true): ``delete`` is what the action makes false. ``readd`` holds the atoms
    the action deletes and adds again (a lock such as ``(channel_free ?c)``): they end up true,
    but under the standard parallel semantics they count as deleted, so two actions that both
    re-add a lock interfere (:attr:`deletes_all`). cost: what the action adds to total-cost.
    """

    action: Action
    pre_pos: frozenset[Atom]
    pre_neg: frozenset[Atom]
    add: frozenset[Atom]
    delete: frozenset[Atom]
    readd: frozenset[Atom] = frozenset()
    cost: float = 0.0

    @property
    def deletes_all(self) -> frozenset[Atom]:
        """Every atom the action deletes, re-added ones included (for interference)."""
        return self.delete | self.readd if self.readd else self.delete

    @property
    def name(self) -> str:
        """Schema name, e.g. ``fill-area1``."""
        return self.action.name

    @property
    def args(self) -> tuple[str, ...]:
        """Object arguments, e.g. ``("red-brick",)``."""
        return self.action.args

    def applicable(self, state: AbstractSet[Atom]) -> bool:
        """Whether the precondition holds in ``state`` (the set of true atoms)."""
        return self.pre_pos <= state and not (self.pre_neg & state)

    def apply(self, state: AbstractSet[Atom]) -> frozenset[Atom]:
        """The state after this action (no applicability check)."""
        return frozenset((set(state) - self.delete) | self.add)

    def __str__(self) -> str:
        return str(self.action)


@dataclass(frozen=True)
class Task:
    """A grounded STRIPS task with negative preconditions and goals.

    facts: every reachable atom, sorted (the initial atoms included).
    actions: every reachable ground action, sorted by (name, args).
    has_costs: whether the domain has action costs (``(increase (total-cost) ...)``).
    """

    name: str
    facts: tuple[Atom, ...]
    actions: tuple[GroundAction, ...]
    initial: frozenset[Atom]
    goal_pos: frozenset[Atom]
    goal_neg: frozenset[Atom]
    has_costs: bool = False

    def action(self, action: Action) -> GroundAction | None:
        """The ground action named ``action``, or None when it is not reachable."""
        return self._index.get(action)

    @cached_property
    def _index(self) -> dict[Action, GroundAction]:
        return {ga.action: ga for ga in self.actions}

    def goal_reached(self, state: AbstractSet[Atom]) -> bool:
        """Whether ``state`` satisfies the goal."""
        return self.goal_pos <= state and not (self.goal_neg & state)


def _subst(atoms: tuple[LiftedAtom, ...], binding: dict[str, str]) -> frozenset[Atom]:
    return frozenset(Atom(a.predicate, tuple(binding.get(x, x) for x in a.args)) for a in atoms)


def _equalities_hold(schema: Schema, binding: dict[str, str]) -> bool:
    for a, b in schema.pre.eq:
        if binding.get(a, a) != binding.get(b, b):
            return False
    return all(binding.get(a, a) != binding.get(b, b) for a, b in schema.pre.neq)


def _cost(schema: Schema, binding: dict[str, str], numbers: Mapping[Atom, float]) -> float | None:
    """The action's cost; None when a cost term has no value in the init."""
    cost = schema.cost
    for term in schema.cost_terms:
        value = numbers.get(Atom(term.predicate, tuple(binding.get(x, x) for x in term.args)))
        if value is None:
            return None
        cost += value
    return cost


def _build(schema: Schema, binding: dict[str, str], cost: float = 0.0) -> GroundAction:
    add = _subst(schema.add, binding)
    delete = _subst(schema.delete, binding)
    return GroundAction(
        Action(schema.name, tuple(binding[p] for p in schema.params)),
        _subst(schema.pre.pos, binding),
        _subst(schema.pre.neg, binding),
        add,
        delete - add,
        delete & add,
        cost,
    )


def instantiate(problem: PlanningProblem, action: Action) -> GroundAction | None:
    """The ground action for ``action`` from its schema, reachable or not.

    Returns None when the arguments violate the schema's equality constraints (or the action's
    cost term has no value in the problem's init). Raises
    PddlError for an unknown schema, wrong arity, an undefined object or a type mismatch.
    """
    schema = problem.domain.schemas.get(action.name)
    if schema is None:
        raise PddlError(
            f"unknown action '{action.name}' in {action}; actions: "
            f"{choices(problem.domain.schemas)}"
        )
    if len(action.args) != len(schema.params):
        raise PddlError(
            f"wrong arity in {action}: action '{schema.name}' takes {len(schema.params)} "
            f"argument(s) ({' '.join(schema.params)}), got {len(action.args)}"
        )
    for arg, param, allowed in zip(action.args, schema.params, schema.types, strict=True):
        if arg not in problem.objects:
            raise PddlError(
                f"undefined object '{arg}' in {action}; objects: {choices(problem.objects)}"
            )
        if not problem.domain.fits(problem.objects[arg], allowed):
            raise PddlError(
                f"type mismatch in {action}: '{arg}' is a '{problem.objects[arg]}', parameter "
                f"{param} expects {' or '.join(allowed)}"
            )
    binding = dict(zip(schema.params, action.args, strict=True))
    if not _equalities_hold(schema, binding):
        return None
    cost = _cost(schema, binding, problem.numbers)
    if cost is None:
        return None
    return _build(schema, binding, cost)


class _Index:
    """The atoms reached so far, with lookup tables by bound argument positions (one round)."""

    def __init__(self, reached: dict[str, set[tuple[str, ...]]]):
        self.reached = reached
        self._distinct: dict[tuple[str, int], int] = {}
        self._tables: dict[tuple[str, tuple[int, ...]], dict[tuple[str, ...], list]] = {}

    def distinct(self, pred: str, j: int) -> int:
        """How many different values argument j of ``pred`` takes (at least 1)."""
        key = (pred, j)
        n = self._distinct.get(key)
        if n is None:
            n = max(1, len({args[j] for args in self.reached.get(pred, ())}))
            self._distinct[key] = n
        return n

    def table(self, pred: str, bound: tuple[int, ...]) -> dict[tuple[str, ...], list]:
        """The tuples of ``pred`` keyed by their values at the ``bound`` positions."""
        key = (pred, bound)
        t = self._tables.get(key)
        if t is None:
            t = {}
            for args in sorted(self.reached.get(pred, ())):
                t.setdefault(tuple(args[j] for j in bound), []).append(args)
            self._tables[key] = t
        return t


def _join_order(
    schema: Schema, index: _Index
) -> list[tuple[LiftedAtom, tuple[int, ...], tuple[int, ...]]] | None:
    """The positive preconditions in a selective join order: (atom, bound, free positions).

    Greedy: next the atom with the fewest expected matches given the variables bound so far
    (its size over the distinct values of its bound positions). None when an atom has no match.
    """
    bound_vars: set[str] = set()
    left = list(schema.pre.pos)
    out = []
    while left:
        best: tuple[float, int] | None = None
        for i, atom in enumerate(left):
            n = len(index.reached.get(atom.predicate, ()))
            if n == 0:
                return None
            est = float(n)
            for j, t in enumerate(atom.args):
                if not t.startswith("?") or t in bound_vars:
                    est /= index.distinct(atom.predicate, j)
            if best is None or est < best[0]:
                best = (est, i)
        assert best is not None
        atom = left.pop(best[1])
        bound = tuple(
            j for j, t in enumerate(atom.args) if not t.startswith("?") or t in bound_vars
        )
        free = tuple(j for j in range(len(atom.args)) if j not in bound)
        out.append((atom, bound, free))
        bound_vars.update(t for t in atom.args if t.startswith("?"))
    return out


def _bindings(
    schema: Schema,
    index: _Index,
    pools: dict[str, tuple[str, ...]],
    pool_sets: dict[str, frozenset[str]],
    static_false: AbstractSet[Atom],
) -> Iterator[dict[str, str]]:
    """Every parameter binding whose positive preconditions are all reached atoms."""
    order = _join_order(schema, index)
    if order is None:
        return
    plan = [
        (atom, index.table(atom.predicate, bound), tuple(atom.args[j] for j in bound), free)
        for atom, bound, free in order
    ]

    def rec(i: int, binding: dict[str, str]) -> Iterator[dict[str, str]]:
        if i == len(plan):
            free_params = [p for p in schema.params if p not in binding]
            for combo in itertools.product(*(pools[p] for p in free_params)):
                full = dict(binding)
                full.update(zip(free_params, combo, strict=True))
                if not _equalities_hold(schema, full):
                    continue
                if static_false and any(
                    Atom(a.predicate, tuple(full.get(x, x) for x in a.args)) in static_false
                    for a in schema.pre.neg
                ):
                    continue
                yield full
            return
        atom, table, key_terms, free = plan[i]
        key = tuple(binding[t] if t.startswith("?") else t for t in key_terms)
        for args in table.get(key, ()):
            new = dict(binding)
            ok = True
            for j in free:
                term, value = atom.args[j], args[j]
                have = new.get(term)
                if have is None:
                    if value not in pool_sets[term]:
                        ok = False
                        break
                    new[term] = value
                elif have != value:
                    ok = False
                    break
            if ok:
                yield from rec(i + 1, new)

    yield from rec(0, {})


def ground(problem: PlanningProblem) -> Task:
    """Ground ``problem`` into a Task holding only reachable atoms and actions."""
    domain = problem.domain
    schemas = [domain.schemas[name] for name in sorted(domain.schemas)]
    fluents = {a.predicate for s in schemas for a in (*s.add, *s.delete)}
    static_true = frozenset(a for a in problem.initial if a.predicate not in fluents)
    reached: dict[str, set[tuple[str, ...]]] = {}
    for atom in problem.initial:
        reached.setdefault(atom.predicate, set()).add(atom.args)
    per_schema = []
    for s in schemas:
        pools = {p: problem.objects_of(t) for p, t in zip(s.params, s.types, strict=True)}
        sets = {p: frozenset(v) for p, v in pools.items()}
        per_schema.append((s, pools, sets))
    actions: dict[Action, GroundAction] = {}
    dropped: set[Action] = set()
    changed = True
    while changed:
        changed = False
        new_atoms: list[Atom] = []
        index = _Index(reached)
        for schema, pools, sets in per_schema:
            for binding in _bindings(schema, index, pools, sets, static_true):
                act = Action(schema.name, tuple(binding[p] for p in schema.params))
                if act in actions or act in dropped:
                    continue
                cost = _cost(schema, binding, problem.numbers)
                if cost is None:
                    dropped.add(act)
                    continue
                ga = _build(schema, binding, cost)
                actions[act] = ga
                new_atoms.extend(ga.add)
        for atom in new_atoms:
            bucket = reached.setdefault(atom.predicate, set())
            if atom.args not in bucket:
                bucket.add(atom.args)
                changed = True
    facts = tuple(sorted(Atom(p, args) for p, group in reached.items() for args in group))
    return Task(
        problem.name,
        facts,
        tuple(actions[a] for a in sorted(actions)),
        problem.initial,
        problem.goal_pos,
        problem.goal_neg,
        domain.has_costs,
    )
