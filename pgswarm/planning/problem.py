"""The lifted model: a PDDL domain (types, predicates, action schemas) and a problem on it.

Names are lower case. Variables keep their ``?``. A type list such as ``("a", "b")`` stands for
``(either a b)``; every type descends from ``object``.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path

from pgswarm.errors import choices
from pgswarm.planning.atoms import Atom
from pgswarm.planning.errors import PddlError

__all__ = [
    "ROOT_TYPE",
    "Condition",
    "Domain",
    "Function",
    "LiftedAtom",
    "PlanningProblem",
    "Predicate",
    "Schema",
]

ROOT_TYPE = "object"


@dataclass(frozen=True)
class LiftedAtom:
    """An atom whose arguments are variables (``?x``) or constants."""

    predicate: str
    args: tuple[str, ...]
    line: int | None = field(default=None, compare=False)

    def __str__(self) -> str:
        return "(" + " ".join((self.predicate, *self.args)) + ")"


@dataclass(frozen=True)
class Condition:
    """A conjunction of literals: positive and negative atoms, (= a b) and (not (= a b))."""

    pos: tuple[LiftedAtom, ...] = ()
    neg: tuple[LiftedAtom, ...] = ()
    eq: tuple[tuple[str, str], ...] = ()
    neq: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True)
class Predicate:
    """A predicate: name, parameter names and the types of each argument (either-lists)."""

    name: str
    params: tuple[str, ...]
    types: tuple[tuple[str, ...], ...]

    def signature(self) -> str:
        """``(area1-contains ?item - brick)``, for error messages."""
        parts = [self.name]
        for p, t in zip(self.params, self.types, strict=True):
            parts.append(f"{p} - {_type_text(t)}")
        return "(" + " ".join(parts) + ")"


@dataclass(frozen=True)
class Function:
    """A numeric function of ``:action-costs``: ``(total-cost)`` or ``(road-length ?a ?b)``."""

    name: str
    params: tuple[str, ...]
    types: tuple[tuple[str, ...], ...]


@dataclass(frozen=True)
class Schema:
    """An action schema: STRIPS effects, a conjunctive precondition of literals.

    cost, cost_terms: what the action adds to ``(total-cost)``: the constant ``cost`` plus the
    value of each function term in ``cost_terms`` (static functions set in the problem's init).
    """

    name: str
    params: tuple[str, ...]
    types: tuple[tuple[str, ...], ...]
    pre: Condition
    add: tuple[LiftedAtom, ...]
    delete: tuple[LiftedAtom, ...]
    line: int | None = field(default=None, compare=False)
    cost: float = 0.0
    cost_terms: tuple[LiftedAtom, ...] = ()


@dataclass(frozen=True)
class Domain:
    """A parsed and checked PDDL domain.

    types: type -> parent type (``object`` -> None); constants: constant -> type.
    functions: the numeric functions of ``:action-costs`` (``total-cost`` and static ones).
    """

    name: str
    requirements: tuple[str, ...]
    types: Mapping[str, str | None]
    constants: Mapping[str, str]
    predicates: Mapping[str, Predicate]
    schemas: Mapping[str, Schema]
    path: Path | None = None
    functions: Mapping[str, Function] = field(default_factory=dict)

    @property
    def has_costs(self) -> bool:
        """Whether some action increases ``(total-cost)``."""
        return any(s.cost or s.cost_terms for s in self.schemas.values())

    def is_subtype(self, sub: str, sup: str) -> bool:
        """Whether type ``sub`` equals or descends from ``sup``."""
        t: str | None = sub
        seen: set[str] = set()
        while t is not None and t not in seen:
            if t == sup:
                return True
            seen.add(t)
            t = self.types.get(t)
        return False

    def fits(self, obj_type: str, allowed: tuple[str, ...]) -> bool:
        """Whether an object of ``obj_type`` may fill an argument typed ``allowed``."""
        return any(self.is_subtype(obj_type, t) for t in allowed)


def _type_text(types: tuple[str, ...]) -> str:
    return types[0] if len(types) == 1 else "(either " + " ".join(types) + ")"


@dataclass(frozen=True)
class PlanningProblem:
    """A PDDL problem with its domain, parsed and validated.

    objects: object -> type, domain constants included. initial: the atoms true at the start
    (closed world). goal_pos / goal_neg: atoms that must be true / false at the end.
    numbers: the values of the numeric functions set in the init, ``(= (road-length a b) 5)``.
    metric: ``"minimize total-cost"`` when the problem says so, else None.
    """

    name: str
    domain_name: str
    initial: frozenset[Atom]
    goal_pos: frozenset[Atom]
    goal_neg: frozenset[Atom]
    objects: Mapping[str, str]
    domain: Domain = field(repr=False)
    path: Path | None = field(default=None, compare=False)
    numbers: Mapping[Atom, float] = field(default_factory=dict)
    metric: str | None = None

    def objects_of(self, allowed: tuple[str, ...]) -> tuple[str, ...]:
        """The objects (sorted) that may fill an argument typed ``allowed``."""
        return tuple(sorted(o for o, t in self.objects.items() if self.domain.fits(t, allowed)))

    def atoms(self) -> tuple[Atom, ...]:
        """Every type-correct ground atom of every predicate, sorted."""
        out: list[Atom] = []
        for name in sorted(self.domain.predicates):
            pred = self.domain.predicates[name]
            pools = [self.objects_of(t) for t in pred.types]
            out.extend(Atom(name, args) for args in itertools.product(*pools))
        return tuple(sorted(out))

    def action_parameters(self, schema: str) -> tuple[str, ...]:
        """The parameter names of an action schema, e.g. ``("?item",)`` for fill-area1."""
        key = schema.lower()
        if key not in self.domain.schemas:
            raise PddlError(
                f"unknown action '{schema}'; actions: {choices(self.domain.schemas)}",
                self.domain.path,
            )
        return self.domain.schemas[key].params

    def check_atom(
        self,
        atom: Atom,
        what: str = "atom",
        line: int | None = None,
        path: Path | None = None,
    ) -> None:
        """Raise PddlError unless ``atom`` names a known predicate with fitting objects.

        path, line: where the atom was written, for the message (None for atoms given in code).
        """
        pred = self.domain.predicates.get(atom.predicate)
        if pred is None:
            raise PddlError(
                f"unknown predicate '{atom.predicate}' in {what} {atom}; "
                f"predicates: {choices(self.domain.predicates)}",
                path,
                line,
            )
        if len(atom.args) != len(pred.params):
            raise PddlError(
                f"wrong arity in {what} {atom}: predicate {pred.signature()} takes "
                f"{len(pred.params)} argument(s), got {len(atom.args)}",
                path,
                line,
            )
        for i, (arg, allowed) in enumerate(zip(atom.args, pred.types, strict=True)):
            if arg not in self.objects:
                raise PddlError(
                    f"undefined object '{arg}' in {what} {atom}; objects: {choices(self.objects)}",
                    path,
                    line,
                )
            if not self.domain.fits(self.objects[arg], allowed):
                raise PddlError(
                    f"type mismatch in {what} {atom}: object '{arg}' is a "
                    f"'{self.objects[arg]}', argument {i + 1} of {pred.signature()} "
                    f"expects {_type_text(allowed)}",
                    path,
                    line,
                )

    def with_initial(self, atoms: Iterable[Atom]) -> PlanningProblem:
        """The same problem from a new initial state (closed world). Raises PddlError."""
        state = frozenset(atoms)
        for atom in sorted(state):
            if not isinstance(atom, Atom):
                raise PddlError(f"initial state holds {atom!r}, expected Atom objects")
            self.check_atom(atom, "initial atom")
        return replace(self, initial=state)

    def with_goal(self, pos: Iterable[Atom], neg: Iterable[Atom] = ()) -> PlanningProblem:
        """The same problem with a new goal (atoms true / false at the end). Raises PddlError."""
        gp, gn = frozenset(pos), frozenset(neg)
        for atom in sorted(gp | gn):
            self.check_atom(atom, "goal atom")
        return replace(self, goal_pos=gp, goal_neg=gn)
