"""Grounding: a lifted :class:`PlanningProblem` -> a STRIPS :class:`Task` of reachable parts.

Reachability is the relaxed fixpoint from the initial state (delete effects and negative
preconditions on fluents ignored): only atoms that some sequence of actions could make true and
actions whose positive preconditions are all such atoms are kept. Negative preconditions on
static predicates (never in an effect) and equality constraints are decided here.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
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
    added ends up true).
    """

    action: Action
    pre_pos: frozenset[Atom]
    pre_neg: frozenset[Atom]
    add: frozenset[Atom]
    delete: frozenset[Atom]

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
    """

    name: str
    facts: tuple[Atom, ...]
    actions: tuple[GroundAction, ...]
    initial: frozenset[Atom]
    goal_pos: frozenset[Atom]
    goal_neg: frozenset[Atom]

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


def _build(schema: Schema, binding: dict[str, str]) -> GroundAction:
    add = _subst(schema.add, binding)
    return GroundAction(
        Action(schema.name, tuple(binding[p] for p in schema.params)),
        _subst(schema.pre.pos, binding),
        _subst(schema.pre.neg, binding),
        add,
        _subst(schema.delete, binding) - add,
    )


def instantiate(problem: PlanningProblem, action: Action) -> GroundAction | None:
    """The ground action for ``action`` from its schema, reachable or not.

    Returns None when the arguments violate the schema's equality constraints. Raises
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
    return _build(schema, binding)


def _bindings(
    schema: Schema,
    reached: dict[str, set[tuple[str, ...]]],
    pools: dict[str, tuple[str, ...]],
    pool_sets: dict[str, frozenset[str]],
    static_false: AbstractSet[Atom],
) -> Iterator[dict[str, str]]:
    """Every parameter binding whose positive preconditions are all in ``reached``."""
    pos = schema.pre.pos

    def rec(i: int, binding: dict[str, str]) -> Iterator[dict[str, str]]:
        if i == len(pos):
            free = [p for p in schema.params if p not in binding]
            for combo in itertools.product(*(pools[p] for p in free)):
                full = dict(binding)
                full.update(zip(free, combo, strict=True))
                if not _equalities_hold(schema, full):
                    continue
                if static_false and any(
                    Atom(a.predicate, tuple(full.get(x, x) for x in a.args)) in static_false
                    for a in schema.pre.neg
                ):
                    continue
                yield full
            return
        atom = pos[i]
        for args in reached.get(atom.predicate, ()):
            new = binding
            ok = True
            for term, value in zip(atom.args, args, strict=True):
                if term.startswith("?"):
                    bound = new.get(term)
                    if bound is None:
                        if value not in pool_sets[term]:
                            ok = False
                            break
                        if new is binding:
                            new = dict(binding)
                        new[term] = value
                    elif bound != value:
                        ok = False
                        break
                elif term != value:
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
    changed = True
    while changed:
        changed = False
        new_atoms: list[Atom] = []
        for schema, pools, sets in per_schema:
            for binding in _bindings(schema, reached, pools, sets, static_true):
                act = Action(schema.name, tuple(binding[p] for p in schema.params))
                if act in actions:
                    continue
                ga = _build(schema, binding)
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
    )
