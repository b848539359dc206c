"""M_act and M_pred as data: the ``mappings:`` section of a scenario YAML, validated on load.

Shape::

    mappings:
      objects: {red-brick: red, ...}          # PDDL object -> world name
      actions:                                # M_act: every action schema of the domain
        fill-area1:
          behavior: collect                   # a registered behaviour (see pgswarm.behaviors.register_behavior)
          params: {item: "?item", source: field, destination: area1}
          complete_when: "count(fill-area1 ?item) >= size(area1)"
      predicates:                             # M_pred: every predicate of the domain
        area1-empty: "<expression>"           # parameters are the domain's (?item ...)

Expressions use the language of :mod:`pgswarm.executive.expressions`. Behaviour parameters are
substituted (``?item`` -> ``red-brick``) and translated through ``objects`` into world names, so
a behaviour receives ``{"item": "red", "source": "field", "destination": "area1"}``. Parameters a
behaviour declares as *places* must name an area of the layout in use or ``field``.

Every error is a :class:`~pgswarm.errors.ConfigError` that names the file and the dotted key
(``mappings.actions.fill-area1.behavior``) and lists the valid choices.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from pgswarm.behaviors.registry import behavior_specs
from pgswarm.errors import ConfigError, choices
from pgswarm.executive.expressions import (
    Compiled,
    Expr,
    ExpressionError,
    Vocabulary,
    compile_expr,
    parse_expr,
)
from pgswarm.planning import (
    Action,
    Atom,
    ParallelPlan,
    PlanningProblem,
    UnsolvableError,
    instantiate,
    load_problem,
    make_plan,
)
from pgswarm.scenario import BRICK_COLORS, Scenario

__all__ = [
    "FIELD",
    "ActionMapping",
    "GroundAction",
    "GroundPredicate",
    "Mappings",
    "PredicateMapping",
    "SwarmProgram",
    "action_text",
]

FIELD = "field"
"""The place name of a layout's field (where loose bricks lie)."""


def action_text(action: Action) -> str:
    """PDDL text of a ground action, ``(fill-area1 red-brick)``: the key of its tokens."""
    return "(" + " ".join((action.name, *action.args)) + ")"


@dataclass(frozen=True)
class ActionMapping:
    """M_act for one action schema: behaviour, parameter template, completion criterion."""

    schema: str
    params: tuple[str, ...]
    behavior: str
    behavior_params: Mapping[str, str]
    complete_when: Expr
    text: str


@dataclass(frozen=True)
class PredicateMapping:
    """M_pred for one predicate: its parameters (the domain's) and its expression."""

    predicate: str
    params: tuple[str, ...]
    expr: Expr
    text: str


@dataclass(frozen=True)
class GroundAction:
    """M_act applied to a ground action.

    key: PDDL text (the action of its tokens); params: behaviour parameters in world names;
    complete: the grounded completion criterion.
    """

    action: Action
    key: str
    behavior: str
    params: Mapping[str, str]
    complete: Compiled


@dataclass(frozen=True)
class GroundPredicate:
    """M_pred applied to a ground atom. key: PDDL text of the atom."""

    atom: Atom
    key: str
    value: Compiled


class Mappings:
    """Validated M_act and M_pred of a scenario, bound to one layout's area sizes."""

    def __init__(
        self,
        raw: Mapping[str, Any],
        problem: PlanningProblem,
        area_sizes: Mapping[str, int],
        path: str | Path | None = None,
    ) -> None:
        self.path = None if path is None else Path(path)
        self.problem = problem
        self.area_sizes = dict(area_sizes)
        if not isinstance(raw, Mapping):
            raise self._fail("mappings", f"expected a mapping, got {type(raw).__name__}")
        known = {"objects", "actions", "predicates"}
        for key in raw:
            if key not in known:
                raise self._fail(f"mappings.{key}", f"unknown key; keys: {choices(known)}")
        domain = problem.domain
        self.objects = self._objects(raw.get("objects", {}) or {})
        self.vocab = Vocabulary(
            actions={
                n: tuple(problem.objects_of(t) for t in s.types) for n, s in domain.schemas.items()
            },
            predicates={
                n: tuple(problem.objects_of(t) for t in p.types)
                for n, p in domain.predicates.items()
            },
            areas=self.area_sizes,
            world=self.objects,
        )
        self.actions = self._actions(raw.get("actions"))
        self.predicates = self._predicates(raw.get("predicates"))
        self._ground_actions: dict[Action, GroundAction] = {}
        self._ground_predicates: tuple[GroundPredicate, ...] | None = None

    # -- loading ---------------------------------------------------------------------------

    def _fail(self, key: str, detail: str) -> ConfigError:
        return ConfigError(detail, self.path, key)

    def _section(self, value: Any, key: str) -> Mapping[str, Any]:
        if value is None:
            raise self._fail(key, "is required")
        if not isinstance(value, Mapping):
            raise self._fail(key, f"expected a mapping, got {type(value).__name__}")
        return value

    def _objects(self, value: Any) -> dict[str, str]:
        """Every PDDL object of the problem -> a world item of a known kind: a brick colour,
        an area of the layout or the field."""
        spec = self._section(value, "mappings.objects")
        kinds = {*BRICK_COLORS, *self.area_sizes, FIELD}
        out: dict[str, str] = {}
        for obj, world in spec.items():
            key = f"mappings.objects.{obj}"
            if obj not in self.problem.objects:
                raise self._fail(key, f"unknown object; objects: {choices(self.problem.objects)}")
            if not isinstance(world, str) or not world:
                raise self._fail(key, f"expected a world name (string), got {world!r}")
            if world not in kinds:
                raise self._fail(
                    key,
                    f"unknown world item {world!r}; items: {choices(kinds)} (brick colours, "
                    "areas of the layout, field)",
                )
            out[str(obj)] = world
        missing = [o for o in self.problem.objects if o not in out]
        if missing:
            raise self._fail(
                f"mappings.objects.{missing[0]}",
                f"PDDL object of the problem has no world item; unmapped: {choices(missing)}",
            )
        return out

    def _boolean(self, expr: Expr, key: str, text: str) -> None:
        """Refuse an expression whose value is a number rather than true/false."""
        if not _is_boolean(expr):
            raise self._fail(
                key,
                f"expression {text!r} is a number, not a condition; write a comparison such "
                "as 'count(...) >= size(...)'",
            )

    def _expr(self, text: Any, key: str) -> Expr:
        try:
            return parse_expr(text)
        except ExpressionError as exc:
            raise self._fail(key, f"bad expression {text!r}: {exc}") from exc

    def _check_grounding(
        self, expr: Expr, key: str, text: str, bindings: list[dict[str, str]]
    ) -> None:
        for binding in bindings:
            try:
                compile_expr(expr, self.vocab, binding, text)
            except ExpressionError as exc:
                raise self._fail(key, f"bad expression {text!r}: {exc}") from exc

    @staticmethod
    def _bindings(
        params: tuple[str, ...], pools: tuple[tuple[str, ...], ...]
    ) -> list[dict[str, str]]:
        out: list[dict[str, str]] = [{}]
        for p, pool in zip(params, pools, strict=True):
            out = [{**b, p: o} for b in out for o in pool]
        return out

    def _actions(self, value: Any) -> dict[str, ActionMapping]:
        spec = self._section(value, "mappings.actions")
        schemas = self.problem.domain.schemas
        for name in spec:
            if name not in schemas:
                raise self._fail(
                    f"mappings.actions.{name}",
                    f"unknown action schema; actions: {choices(schemas)}",
                )
        out: dict[str, ActionMapping] = {}
        for name in sorted(schemas):
            key = f"mappings.actions.{name}"
            if name not in spec:
                raise self._fail(key, "action schema of the domain has no mapping")
            entry = self._section(spec[name], key)
            allowed = {"behavior", "params", "complete_when"}
            for k in entry:
                if k not in allowed:
                    raise self._fail(f"{key}.{k}", f"unknown key; keys: {choices(allowed)}")
            behavior = entry.get("behavior")
            specs = behavior_specs()
            if behavior not in specs:
                raise self._fail(
                    f"{key}.behavior",
                    f"unknown behaviour {behavior!r}; behaviours: {choices(specs)}",
                )
            bspec = specs[behavior]
            params = self._section(entry.get("params", {}) or {}, f"{key}.params")
            schema_params = schemas[name].params
            for p in bspec.params:
                if p not in params:
                    raise self._fail(f"{key}.params.{p}", f"required by behaviour '{behavior}'")
            places = set(self.area_sizes) | {FIELD}
            template: dict[str, str] = {}
            for p, v in params.items():
                pkey = f"{key}.params.{p}"
                if p not in bspec.params:
                    raise self._fail(
                        pkey,
                        f"unknown parameter of '{behavior}'; parameters: {choices(bspec.params)}",
                    )
                if not isinstance(v, str) or not v:
                    raise self._fail(pkey, f"expected a string, got {v!r}")
                if v.startswith("?"):
                    if v not in schema_params:
                        raise self._fail(
                            pkey,
                            f"unknown parameter {v!r} of action '{name}'; "
                            f"parameters: {choices(schema_params) or 'none'}",
                        )
                elif p in bspec.places and v not in places:
                    raise self._fail(pkey, f"unknown area {v!r}; areas: {choices(places)}")
                template[p] = v
            text = entry.get("complete_when")
            ckey = f"{key}.complete_when"
            if text is None:
                raise self._fail(ckey, "is required")
            expr = self._expr(text, ckey)
            self._boolean(expr, ckey, str(text))
            pools = self.vocab.actions[name]
            self._check_grounding(expr, ckey, str(text), self._bindings(schema_params, pools))
            out[name] = ActionMapping(name, schema_params, behavior, template, expr, str(text))
        return out

    def _predicates(self, value: Any) -> dict[str, PredicateMapping]:
        spec = self._section(value, "mappings.predicates")
        preds = self.problem.domain.predicates
        for name in spec:
            if name not in preds:
                raise self._fail(
                    f"mappings.predicates.{name}",
                    f"unknown predicate; predicates: {choices(preds)}",
                )
        out: dict[str, PredicateMapping] = {}
        for name in sorted(preds):
            key = f"mappings.predicates.{name}"
            if name not in spec:
                raise self._fail(key, "predicate of the domain has no mapping")
            text = spec[name]
            params = preds[name].params
            expr = self._expr(text, key)
            self._boolean(expr, key, str(text))
            bindings = self._bindings(params, self.vocab.predicates[name])
            self._check_grounding(expr, key, str(text), bindings)
            out[name] = PredicateMapping(name, params, expr, str(text))
        return out

    # -- grounding -------------------------------------------------------------------------

    def ground_action(self, action: Action) -> GroundAction:
        """M_act of a ground action (cached). Raises ConfigError for an unmapped schema."""
        got = self._ground_actions.get(action)
        if got is not None:
            return got
        m = self.actions.get(action.name)
        if m is None:
            raise self._fail(f"mappings.actions.{action.name}", "no mapping for this action")
        binding = dict(zip(m.params, action.args, strict=True))
        params = {}
        for p, v in m.behavior_params.items():
            obj = binding.get(v, v) if v.startswith("?") else v
            params[p] = self.objects.get(obj, obj)
        compiled = compile_expr(m.complete_when, self.vocab, binding, m.text)
        got = GroundAction(action, action_text(action), m.behavior, params, compiled)
        self._ground_actions[action] = got
        return got

    def ground_predicates(self) -> tuple[GroundPredicate, ...]:
        """M_pred for every type-correct ground atom of the problem, in sorted atom order."""
        if self._ground_predicates is None:
            out = []
            for atom in self.problem.atoms():
                m = self.predicates[atom.predicate]
                binding = dict(zip(m.params, atom.args, strict=True))
                compiled = compile_expr(m.expr, self.vocab, binding, m.text)
                out.append(GroundPredicate(atom, str(atom), compiled))
            self._ground_predicates = tuple(out)
        return self._ground_predicates


_BOOLEAN_OPS = ("==", "!=", ">=", "<=", ">", "<", "and", "or")


def _is_boolean(expr: Expr) -> bool:
    """Whether an expression's value is a truth value: a comparison, and/or/not, init(),
    sensed(), true/false (0/1), or an if() whose branches are."""
    if expr.kind == "op":
        return expr.op in _BOOLEAN_OPS
    if expr.kind in ("not", "init", "sensed", "viewed"):
        return True
    if expr.kind == "num":
        return expr.value in (0, 1)
    if expr.kind == "if":
        return all(_is_boolean(c) for c in expr.children[1:])
    return False


@dataclass
class SwarmProgram:
    """What every agent of a run shares, read-only: the problem, mappings and area sizes.

    It also holds a plan cache by initial state: plans are a deterministic function of the
    state, so sharing the cache between agents of one process changes no decision, it only
    saves each agent from running GraphPlan again for a state another agent already planned.
    """

    problem: PlanningProblem
    mappings: Mappings
    area_sizes: Mapping[str, int]
    name: str = ""
    layout: str = ""
    _plans: dict[frozenset[Atom], ParallelPlan | None] = field(default_factory=dict, repr=False)
    _effects: dict[Action, tuple[frozenset[Atom], frozenset[Atom]]] = field(
        default_factory=dict, repr=False
    )

    @classmethod
    def from_scenario(cls, scenario: Scenario, layout_name: str | None = None) -> SwarmProgram:
        """Load the scenario's PDDL, validate its mappings against the layout's areas."""
        layout = scenario.layout(layout_name)
        problem = load_problem(scenario.domain_path, scenario.problem_path)
        sizes = layout.area_sizes()
        mappings = Mappings(scenario.mappings, problem, sizes, scenario.directory / "scenario.yaml")
        return cls(problem, mappings, sizes, scenario.name, layout.name)

    def plan_for(self, state: frozenset[Atom]) -> ParallelPlan | None:
        """The plan from ``state`` to the goal (cached); None when the problem is unsolvable."""
        if state in self._plans:
            return self._plans[state]
        try:
            plan: ParallelPlan | None = make_plan(self.problem.with_initial(state))
        except UnsolvableError:
            plan = None
        self._plans[state] = plan
        return plan

    def effects_hold(self, action: Action, state: frozenset[Atom]) -> bool:
        """Whether ``action``'s effects already hold in ``state`` (adds true, deletes false)."""
        eff = self._effects.get(action)
        if eff is None:
            ground = instantiate(self.problem, action)
            eff = (frozenset(), frozenset()) if ground is None else (ground.add, ground.delete)
            self._effects[action] = eff
        add, delete = eff
        return add <= state and not (delete & state)

    def goal_holds(self, state: frozenset[Atom]) -> bool:
        """Whether every goal atom holds in ``state`` (and no negated goal atom)."""
        return self.problem.goal_pos <= state and not (self.problem.goal_neg & state)
