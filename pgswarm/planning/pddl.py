"""PDDL front end: domain and problem files -> :class:`PlanningProblem`.

Supported: ``:strips``, ``:typing`` (type hierarchies, ``(either ...)`` for parameters and
predicate arguments), ``:negative-preconditions``, ``:equality``, domain constants and
``:action-costs`` (``(:functions (total-cost) ...)``, ``(increase (total-cost) N)`` or
``(increase (total-cost) (f ?x))`` with static ``(= (f a) N)`` in the init, and
``(:metric minimize (total-cost))``); :data:`FEATURES` is the table. Names are case-insensitive
and lower-cased. Everything else (conditional or quantified effects, disjunctions, numeric
fluents, durative actions) is rejected with a PddlError that names the file, the line, and the
requirement the construct needs.

Lenient by default, where other planners are (Fast Downward, FF, VAL): a type declared twice
(``area - object`` and later ``area - surface``; the more specific parent is kept), ``object``
listed among the types, a predicate declared with a repeated parameter name (``(in ?obj
?obj)``), a variable written against a name (``(aircraft?a)``), ``(total-cost)`` used without
a ``:functions`` declaration. ``strict=True`` refuses all of these with the file and line.
"""

from __future__ import annotations

from pathlib import Path

from pgswarm.errors import choices
from pgswarm.planning.atoms import Atom
from pgswarm.planning.errors import PddlError
from pgswarm.planning.problem import (
    ROOT_TYPE,
    Condition,
    Domain,
    Function,
    LiftedAtom,
    PlanningProblem,
    Predicate,
    Schema,
)
from pgswarm.planning.sexpr import MAX_TEXT_CHARS, SList, Symbol, read_sexprs

__all__ = [
    "FEATURES",
    "SUPPORTED_REQUIREMENTS",
    "load_domain",
    "load_problem",
    "parse_domain",
    "parse_problem",
]

SUPPORTED_REQUIREMENTS = (
    ":strips",
    ":typing",
    ":negative-preconditions",
    ":equality",
    ":action-costs",
)
ADL_REQUIREMENTS = (
    ":adl",
    ":disjunctive-preconditions",
    ":existential-preconditions",
    ":universal-preconditions",
    ":quantified-preconditions",
    ":conditional-effects",
)
"""ADL and its parts: refused, in ``:requirements`` and as the constructs that need them."""
DOMAIN_SECTIONS = (":requirements", ":types", ":constants", ":predicates", ":functions", ":action")
PROBLEM_SECTIONS = (":domain", ":requirements", ":objects", ":init", ":goal", ":metric")
ACTION_KEYS = (":parameters", ":precondition", ":effect")
NEEDS = {
    "or": ":disjunctive-preconditions",
    "imply": ":disjunctive-preconditions",
    "exists": ":existential-preconditions",
    "forall": ":universal-preconditions",
    "when": ":conditional-effects",
    "increase": ":numeric-fluents",
    "decrease": ":numeric-fluents",
    "assign": ":numeric-fluents",
    "scale-up": ":numeric-fluents",
    "scale-down": ":numeric-fluents",
    "<": ":numeric-fluents",
    ">": ":numeric-fluents",
    "<=": ":numeric-fluents",
    ">=": ":numeric-fluents",
    ":derived": ":derived-predicates",
    ":durative-action": ":durative-actions",
    ":constraints": ":constraints",
}
"""The requirement a construct (formula head or section) needs that the planner lacks."""

FEATURES: tuple[tuple[str, str, str], ...] = (
    (":strips", "yes", "conjunctive preconditions, add and delete effects"),
    (":typing", "yes", "type hierarchies, (either ...) types; a type declared twice is merged"),
    (":negative-preconditions", "yes", "(not ATOM) in preconditions and goals"),
    (":equality", "yes", "(= ?a ?b) and (not (= ?a ?b)) in preconditions"),
    ("constants", "yes", "(:constants ...) in the domain, usable in actions"),
    (
        ":action-costs",
        "yes",
        "(increase (total-cost) N | (f ?x)), (:metric minimize (total-cost)); plans stay "
        "step-optimal, report their cost and prefer cheaper achievers (not cost-optimal)",
    ),
    (":adl", "no", "error at the requirement, or at the construct naming its requirement"),
    (":disjunctive-preconditions", "no", "(or ...), (imply ...): error"),
    (":existential-preconditions", "no", "(exists ...): error"),
    (":universal-preconditions", "no", "(forall ...): error"),
    (":conditional-effects", "no", "(when ...): error"),
    (":numeric-fluents", "no", "numbers other than total-cost, comparisons: error"),
    (":derived-predicates", "no", "(:derived ...): error"),
    (":durative-actions", "no", "(:durative-action ...): error"),
)
"""(feature, supported, notes): what the PDDL front end and the planner support."""

Node = SList | Symbol


class _Reader:
    """Shared helpers for one file: error construction and shape checks."""

    def __init__(self, path: Path | None, strict: bool = False):
        self.path = path
        self.strict = strict

    def fail(self, detail: str, node: Node | int | None) -> PddlError:
        line = node if isinstance(node, int) or node is None else node.line
        return PddlError(detail, self.path, line)

    def slist(self, node: Node, what: str) -> SList:
        if not isinstance(node, SList):
            raise self.fail(f"expected {what} in parentheses, got '{node}'", node)
        return node

    def symbol(self, node: Node, what: str) -> str:
        if not isinstance(node, Symbol):
            raise self.fail(f"expected {what}, got '{node}'", node)
        return node.text

    def name(self, node: Node, what: str) -> str:
        text = self.symbol(node, what)
        if text.startswith(("?", ":", "-")) or text in ("(", ")"):
            raise self.fail(f"expected {what}, got '{text}'", node)
        return text

    def header(self, root: SList, kind: str) -> tuple[str, tuple[Node, ...]]:
        """Check ``(define (KIND name) ...)``; return the name and the sections."""
        items = root.items
        if not items or not isinstance(items[0], Symbol) or items[0].text != "define":
            raise self.fail(f"expected '(define ({kind} NAME) ...)'", root)
        if len(items) < 2 or not isinstance(items[1], SList) or len(items[1]) != 2:
            raise self.fail(f"expected '({kind} NAME)' after 'define'", root)
        head = items[1]
        if self.symbol(head.items[0], kind) != kind:
            raise self.fail(f"expected a {kind} file '(define ({kind} NAME) ...)'", head)
        return self.name(head.items[1], f"{kind} name"), items[2:]

    def typed_list(
        self, items: tuple[Node, ...], variables: bool, what: str
    ) -> list[tuple[str, tuple[str, ...], int]]:
        """Parse ``a b - t c - (either u v) d`` into (name, types, line); untyped -> object."""
        out: list[tuple[str, tuple[str, ...], int]] = []
        pending: list[tuple[str, int]] = []
        i = 0
        while i < len(items):
            node = items[i]
            if isinstance(node, Symbol) and node.text == "-":
                if not pending:
                    raise self.fail(f"'-' with no {what} before it", node)
                if i + 1 >= len(items):
                    raise self.fail(f"expected a type after '-' in the {what} list", node)
                types = self.type_spec(items[i + 1])
                out.extend((n, types, ln) for n, ln in pending)
                pending = []
                i += 2
                continue
            text = self.symbol(node, what)
            if variables and not text.startswith("?"):
                raise self.fail(
                    f"expected a variable like '?x' in the {what} list, got '{text}'", node
                )
            if not variables:
                text = self.name(node, what)
            pending.append((text, node.line))
            i += 1
        out.extend((n, (ROOT_TYPE,), ln) for n, ln in pending)
        return out

    def type_spec(self, node: Node) -> tuple[str, ...]:
        if isinstance(node, Symbol):
            return (self.name(node, "type name"),)
        items = node.items
        if not items or not isinstance(items[0], Symbol) or items[0].text != "either":
            raise self.fail(f"expected a type name or '(either t1 t2 ...)', got '{node}'", node)
        if len(items) < 2:
            raise self.fail("'(either)' needs at least one type", node)
        return tuple(sorted({self.name(t, "type name") for t in items[1:]}))

    def requirements(self, section: SList) -> tuple[str, ...]:
        reqs: list[str] = []
        for node in section.items[1:]:
            req = self.symbol(node, "a requirement like ':strips'")
            if req not in SUPPORTED_REQUIREMENTS:
                part = " (part of :adl)" if req in ADL_REQUIREMENTS[1:] else ""
                raise self.fail(
                    f"unsupported requirement '{req}'{part}; supported: "
                    f"{choices(SUPPORTED_REQUIREMENTS)}",
                    node,
                )
            reqs.append(req)
        return tuple(reqs)

    def unsupported(self, head: str, where: str, node: Node) -> PddlError:
        """The error for a construct the planner lacks, naming the requirement it needs."""
        need = NEEDS.get(head)
        what = f"formula '({head} ...)'" if not head.startswith(":") else f"section '{head}'"
        if need is None:
            return self.fail(f"unsupported {what} in {where}", node)
        part = " (part of :adl)" if need in ADL_REQUIREMENTS else ""
        return self.fail(
            f"unsupported {what} in {where}: it needs the requirement '{need}'{part}, which "
            f"pgswarm's planner does not support; supported: {choices(SUPPORTED_REQUIREMENTS)}",
            node,
        )


class _DomainParser(_Reader):
    def parse(self, text: str) -> Domain:
        roots = read_sexprs(text, self.path, strict=self.strict)
        if len(roots) != 1 or not isinstance(roots[0], SList):
            raise self.fail(
                "expected exactly one '(define (domain NAME) ...)' form",
                roots[1] if len(roots) > 1 else 1,
            )
        name, sections = self.header(roots[0], "domain")
        requirements: tuple[str, ...] = ()
        types: dict[str, str | None] = {ROOT_TYPE: None}
        functions: dict[str, Function] = {}
        constants: dict[str, str] = {}
        predicates: dict[str, Predicate] = {}
        schemas: dict[str, Schema] = {}
        type_lines: dict[str, int] = {}
        pred_lines: dict[str, int] = {}
        const_nodes: list[tuple[str, tuple[str, ...], int]] = []
        action_nodes: list[SList] = []
        seen: set[str] = set()
        for node in sections:
            section = self.slist(node, "a domain section")
            key = self.symbol(section.items[0], "a section keyword") if section.items else ""
            if key in NEEDS:
                raise self.unsupported(key, f"domain '{name}'", section)
            if key not in DOMAIN_SECTIONS:
                raise self.fail(
                    f"unknown or unsupported domain section '{key}'; sections: "
                    f"{choices(DOMAIN_SECTIONS)}",
                    section,
                )
            if key != ":action" and key in seen:
                raise self.fail(f"duplicate section '{key}'", section)
            seen.add(key)
            if key == ":requirements":
                requirements = self.requirements(section)
            elif key == ":types":
                declared: dict[str, list[tuple[str, int]]] = {}
                for tname, parents, line in self.typed_list(section.items[1:], False, "type"):
                    if len(parents) != 1:
                        raise self.fail(f"type '{tname}' cannot have an (either ...) parent", line)
                    if self.strict and (tname in declared or tname == ROOT_TYPE):
                        raise self.fail(f"duplicate type '{tname}'", line)
                    if tname == ROOT_TYPE:
                        if parents[0] != ROOT_TYPE:
                            raise self.fail(f"type '{ROOT_TYPE}' cannot have a parent", line)
                        continue
                    declared.setdefault(tname, []).append((parents[0], line))
                self.merge_types(declared, types, type_lines)
            elif key == ":functions":
                for fn, line in self.functions(section):
                    if fn.name in functions:
                        raise self.fail(f"duplicate function '{fn.name}'", line)
                    functions[fn.name] = fn
            elif key == ":constants":
                const_nodes = self.typed_list(section.items[1:], False, "constant")
            elif key == ":predicates":
                for pnode in section.items[1:]:
                    pred = self.predicate(pnode)
                    if pred.name in predicates:
                        raise self.fail(f"duplicate predicate '{pred.name}'", pnode)
                    predicates[pred.name] = pred
                    pred_lines[pred.name] = pnode.line
            else:
                action_nodes.append(section)
        # A parent type named only after '-' is declared implicitly, under object.
        for parent in sorted({p for p in types.values() if p is not None}):
            types.setdefault(parent, ROOT_TYPE)
        self.check_cycles(types, type_lines)
        domain = Domain(
            name, requirements, types, constants, predicates, schemas, self.path, functions
        )
        for fn in functions.values():
            for tlist in fn.types:
                self.check_types(domain, tlist, None, f"function '{fn.name}'")
        for pred in predicates.values():
            for tlist in pred.types:
                self.check_types(domain, tlist, pred_lines[pred.name], f"predicate '{pred.name}'")
        for cname, ctypes, line in const_nodes:
            if len(ctypes) != 1:
                raise self.fail(f"constant '{cname}' cannot have an (either ...) type", line)
            self.check_types(domain, ctypes, line, f"constant '{cname}'")
            if cname in constants:
                raise self.fail(f"duplicate constant '{cname}'", line)
            constants[cname] = ctypes[0]
        for anode in action_nodes:
            schema = self.action(domain, anode)
            if schema.name in schemas:
                raise self.fail(f"duplicate action '{schema.name}'", anode)
            schemas[schema.name] = schema
        return Domain(
            name,
            requirements,
            types,
            constants,
            predicates,
            dict(sorted(schemas.items())),
            self.path,
            functions,
        )

    def merge_types(
        self,
        declared: dict[str, list[tuple[str, int]]],
        types: dict[str, str | None],
        lines: dict[str, int],
    ) -> None:
        """Record each declared type's parent; a type declared twice keeps its specific parent.

        ``area - object`` then ``area - surface`` gives ``area - surface``; two unrelated parents
        other than object are an error (PDDL types have one parent).
        """
        for tname, decls in declared.items():
            if tname in lines:
                raise self.fail(f"duplicate type '{tname}'", decls[0][1])
            parents = list(dict.fromkeys(p for p, _ in decls if p != ROOT_TYPE)) or [ROOT_TYPE]
            if len(parents) > 1:
                raise self.fail(
                    f"type '{tname}' declared with two parents, {parents[0]} and {parents[1]}; "
                    "a type has one parent",
                    decls[-1][1],
                )
            types[tname] = parents[0]
            lines[tname] = decls[0][1]

    def functions(self, section: SList) -> list[tuple[Function, int]]:
        """``(:functions (total-cost) - number (f ?a - t) ...)``: the numeric functions."""
        out: list[tuple[Function, int]] = []
        items = section.items[1:]
        i = 0
        while i < len(items):
            node = items[i]
            if isinstance(node, Symbol) and node.text == "-":
                ftype = items[i + 1] if i + 1 < len(items) else None
                if not isinstance(ftype, Symbol):
                    raise self.fail("expected 'number' after '-' in ':functions'", node)
                if ftype.text != "number":
                    raise self.fail(
                        f"function type '{ftype}' is not supported (object fluents); "
                        "expected 'number'",
                        ftype,
                    )
                i += 2
                continue
            fnode = self.slist(node, "a function like '(total-cost)'")
            if not fnode.items:
                raise self.fail("empty function declaration '()'", fnode)
            fname = self.name(fnode.items[0], "a function name")
            params = self.typed_list(fnode.items[1:], True, "function parameter")
            out.append(
                (
                    Function(fname, tuple(p for p, _, _ in params), tuple(t for _, t, _ in params)),
                    fnode.line,
                )
            )
            i += 1
        return out

    def check_cycles(self, types: dict[str, str | None], lines: dict[str, int]) -> None:
        for start in sorted(types):
            seen = [start]
            t = types[start]
            while t is not None:
                if t in seen:
                    raise self.fail(
                        f"cyclic type hierarchy: {' - '.join([*seen, t])}", lines.get(start)
                    )
                seen.append(t)
                t = types.get(t)

    def check_types(
        self, domain: Domain, tlist: tuple[str, ...], line: int | None, what: str
    ) -> None:
        for t in tlist:
            if t not in domain.types:
                raise self.fail(
                    f"undefined type '{t}' in {what}; types: {choices(domain.types)}", line
                )

    def predicate(self, node: Node) -> Predicate:
        pnode = self.slist(node, "a predicate like '(at ?x - place)'")
        if not pnode.items:
            raise self.fail("empty predicate declaration '()'", pnode)
        name = self.name(pnode.items[0], "a predicate name")
        params = self.typed_list(pnode.items[1:], True, "predicate parameter")
        names = [p for p, _, _ in params]
        for p, _, line in params:
            if self.strict and names.count(p) > 1:
                raise self.fail(f"duplicate parameter '{p}' in predicate '{name}'", line)
        return Predicate(name, tuple(names), tuple(t for _, t, _ in params))

    def action(self, domain: Domain, node: SList) -> Schema:
        items = node.items
        if len(items) < 2:
            raise self.fail("expected '(:action NAME :parameters (...) ...)'", node)
        name = self.name(items[1], "an action name")
        fields: dict[str, Node] = {}
        i = 2
        while i < len(items):
            key = self.symbol(items[i], f"a keyword in action '{name}'")
            if key not in ACTION_KEYS:
                raise self.fail(
                    f"unknown key '{key}' in action '{name}'; keys: {choices(ACTION_KEYS)}",
                    items[i],
                )
            if key in fields:
                raise self.fail(f"duplicate key '{key}' in action '{name}'", items[i])
            if i + 1 >= len(items):
                raise self.fail(f"expected a value after '{key}' in action '{name}'", items[i])
            fields[key] = items[i + 1]
            i += 2
        params: list[tuple[str, tuple[str, ...], int]] = []
        if ":parameters" in fields:
            plist = self.slist(fields[":parameters"], f"the parameters of action '{name}'")
            params = self.typed_list(plist.items, True, "parameter")
        var_types: dict[str, tuple[str, ...]] = {}
        for p, t, line in params:
            if p in var_types:
                raise self.fail(f"duplicate parameter '{p}' in action '{name}'", line)
            self.check_types(domain, t, line, f"parameter '{p}' of action '{name}'")
            var_types[p] = t
        scope = _Scope(self, domain, name, var_types)
        pre = Condition()
        if ":precondition" in fields:
            pre = scope.condition(fields[":precondition"])
        if ":effect" not in fields:
            raise self.fail(f"action '{name}' has no ':effect'", node)
        add, delete, cost, terms = scope.effect(fields[":effect"])
        return Schema(
            name,
            tuple(var_types),
            tuple(var_types.values()),
            pre,
            add,
            delete,
            node.line,
            cost,
            terms,
        )


class _Scope:
    """Checks formulas of one action (or goal) against the domain and the variables in scope."""

    def __init__(
        self,
        reader: _Reader,
        domain: Domain,
        owner: str,
        var_types: dict[str, tuple[str, ...]],
        objects: dict[str, str] | None = None,
    ):
        self.r = reader
        self.domain = domain
        self.owner = owner
        self.var_types = var_types
        self.kind = "constant" if objects is None else "object"
        self.objects = dict(domain.constants) if objects is None else objects
        self.increases: list[SList] | None = None

    def term_types(self, node: Symbol) -> tuple[str, ...]:
        text = node.text
        if text.startswith("?"):
            if text not in self.var_types:
                raise self.r.fail(
                    f"undefined variable '{text}' in {self.owner}; parameters: "
                    f"{choices(self.var_types) if self.var_types else 'none'}",
                    node,
                )
            return self.var_types[text]
        if text not in self.objects:
            kind = self.kind
            raise self.r.fail(
                f"undefined {kind} '{text}' in {self.owner}; "
                f"{kind}s: {choices(self.objects) if self.objects else 'none'}",
                node,
            )
        return (self.objects[text],)

    def atom(self, node: SList) -> LiftedAtom:
        name = self.r.name(node.items[0], "a predicate name")
        pred = self.domain.predicates.get(name)
        if pred is None:
            raise self.r.fail(
                f"unknown predicate '{name}' in {self.owner}; predicates: "
                f"{choices(self.domain.predicates)}",
                node,
            )
        args = node.items[1:]
        if len(args) != len(pred.params):
            raise self.r.fail(
                f"wrong arity in {self.owner}: predicate {pred.signature()} takes "
                f"{len(pred.params)} argument(s), got {len(args)} in '{node}'",
                node,
            )
        names: list[str] = []
        for i, (arg, allowed) in enumerate(zip(args, pred.types, strict=True)):
            if not isinstance(arg, Symbol):
                raise self.r.fail(f"expected a variable or object in '{node}', got '{arg}'", arg)
            have = self.term_types(arg)
            related = any(
                self.domain.is_subtype(h, a) or self.domain.is_subtype(a, h)
                for h in have
                for a in allowed
            )
            if not related:
                raise self.r.fail(
                    f"type mismatch in {self.owner}: '{arg.text}' is "
                    f"{' or '.join(have)}, argument {i + 1} of {pred.signature()} expects "
                    f"{' or '.join(allowed)}",
                    arg,
                )
            names.append(arg.text)
        return LiftedAtom(name, tuple(names), node.line)

    def literals(self, node: Node, allow_eq: bool) -> list[tuple[bool, SList]]:
        """Flatten nested ``and``; return (positive, atom-or-equality node) pairs."""
        lst = self.r.slist(node, f"a formula in {self.owner}")
        if not lst.items:
            return []
        head = self.r.symbol(lst.items[0], f"a formula in {self.owner}")
        if head == "and":
            out: list[tuple[bool, SList]] = []
            for sub in lst.items[1:]:
                out.extend(self.literals(sub, allow_eq))
            return out
        if head == "not":
            if len(lst.items) != 2:
                raise self.r.fail(f"'(not ...)' takes one atom in {self.owner}", lst)
            inner = self.r.slist(lst.items[1], f"an atom inside 'not' in {self.owner}")
            if not inner.items or not isinstance(inner.items[0], Symbol):
                raise self.r.fail(f"expected an atom inside 'not' in {self.owner}", inner)
            if inner.items[0].text in ("and", "not", *NEEDS):
                if inner.items[0].text in NEEDS:
                    raise self.r.unsupported(inner.items[0].text, self.owner, inner)
                raise self.r.fail(
                    f"unsupported formula '(not ({inner.items[0].text} ...))' in {self.owner}; "
                    "expected 'and', atoms and '(not ATOM)' (STRIPS with negative preconditions)",
                    inner,
                )
            return [(False, inner)]
        if head == "increase" and self.increases is not None:
            self.increases.append(lst)
            return []
        if head in NEEDS:
            raise self.r.unsupported(head, self.owner, lst)
        if head == "=" and not allow_eq:
            raise self.r.fail(f"'(= ...)' is not allowed in {self.owner}", lst)
        return [(True, lst)]

    def condition(self, node: Node) -> Condition:
        pos: list[LiftedAtom] = []
        neg: list[LiftedAtom] = []
        eq: list[tuple[str, str]] = []
        neq: list[tuple[str, str]] = []
        for positive, lit in self.literals(node, allow_eq=True):
            if isinstance(lit.items[0], Symbol) and lit.items[0].text == "=":
                if len(lit.items) != 3 or not all(isinstance(x, Symbol) for x in lit.items[1:]):
                    raise self.r.fail(f"'(= a b)' takes two terms in {self.owner}", lit)
                terms = [x for x in lit.items[1:] if isinstance(x, Symbol)]
                for t in terms:
                    self.term_types(t)
                (eq if positive else neq).append((terms[0].text, terms[1].text))
                continue
            (pos if positive else neg).append(self.atom(lit))
        return Condition(tuple(pos), tuple(neg), tuple(eq), tuple(neq))

    def effect(
        self, node: Node
    ) -> tuple[tuple[LiftedAtom, ...], tuple[LiftedAtom, ...], float, tuple[LiftedAtom, ...]]:
        """(adds, deletes, constant cost, cost function terms) of an effect."""
        add: list[LiftedAtom] = []
        delete: list[LiftedAtom] = []
        self.increases = []
        for positive, lit in self.literals(node, allow_eq=False):
            (add if positive else delete).append(self.atom(lit))
        cost = 0.0
        terms: list[LiftedAtom] = []
        for inc in self.increases:
            amount = self.cost_increase(inc)
            if isinstance(amount, LiftedAtom):
                terms.append(amount)
            else:
                cost += amount
        self.increases = None
        return tuple(add), tuple(delete), cost, tuple(terms)

    def cost_increase(self, node: SList) -> float | LiftedAtom:
        """``(increase (total-cost) N)`` -> N; ``(increase (total-cost) (f ?x))`` -> (f ?x)."""
        items = node.items
        target = items[1] if len(items) == 3 else None
        if not (
            isinstance(target, SList)
            and len(target.items) == 1
            and isinstance(target.items[0], Symbol)
            and target.items[0].text == "total-cost"
        ):
            raise self.r.fail(
                f"unsupported '{node}' in {self.owner}: only '(increase (total-cost) N)' is "
                "supported (:action-costs); other numeric effects need ':numeric-fluents'",
                node,
            )
        if "total-cost" not in self.domain.functions and self.r.strict:
            raise self.r.fail(
                f"'(total-cost)' in {self.owner} is not declared in '(:functions ...)'", target
            )
        amount = items[2]
        if isinstance(amount, Symbol):
            try:
                value = float(amount.text)
            except ValueError:
                raise self.r.fail(
                    f"expected a number or a function term like '(road-length ?a ?b)' as the "
                    f"cost in '{node}', got '{amount}'",
                    amount,
                ) from None
            if value < 0 or value != value or value == float("inf"):
                raise self.r.fail(
                    f"action costs must be finite and >= 0, got {amount} in {self.owner}", amount
                )
            return value
        if not amount.items:
            raise self.r.fail(f"empty function term '()' in {self.owner}", amount)
        fname = self.r.name(amount.items[0], "a function name")
        fn = self.domain.functions.get(fname)
        if fn is None or fname == "total-cost":
            known = [f for f in self.domain.functions if f != "total-cost"]
            raise self.r.fail(
                f"unknown function '{fname}' in the cost of {self.owner}; functions: "
                f"{choices(known) if known else 'none'}",
                amount,
            )
        args = amount.items[1:]
        if len(args) != len(fn.params):
            raise self.r.fail(
                f"wrong arity in {self.owner}: function '{fname}' takes {len(fn.params)} "
                f"argument(s), got {len(args)} in '{amount}'",
                amount,
            )
        names = []
        for arg in args:
            if not isinstance(arg, Symbol):
                raise self.r.fail(f"expected a variable or constant in '{amount}'", arg)
            self.term_types(arg)
            names.append(arg.text)
        return LiftedAtom(fname, tuple(names), amount.line)


class _ProblemParser(_Reader):
    def parse(self, text: str, domain: Domain) -> PlanningProblem:
        roots = read_sexprs(text, self.path, strict=self.strict)
        if len(roots) != 1 or not isinstance(roots[0], SList):
            raise self.fail(
                "expected exactly one '(define (problem NAME) ...)' form",
                roots[1] if len(roots) > 1 else 1,
            )
        name, sections = self.header(roots[0], "problem")
        objects: dict[str, str] = dict(domain.constants)
        init_node: SList | None = None
        goal_node: Node | None = None
        metric: str | None = None
        seen: dict[str, SList] = {}
        for node in sections:
            section = self.slist(node, "a problem section")
            key = self.symbol(section.items[0], "a section keyword") if section.items else ""
            if key in NEEDS:
                raise self.unsupported(key, f"problem '{name}'", section)
            if key not in PROBLEM_SECTIONS:
                raise self.fail(
                    f"unknown or unsupported problem section '{key}'; sections: "
                    f"{choices(PROBLEM_SECTIONS)}",
                    section,
                )
            if key in seen:
                raise self.fail(f"duplicate section '{key}'", section)
            seen[key] = section
            if key == ":domain":
                if len(section.items) != 2:
                    raise self.fail("expected '(:domain NAME)'", section)
                dname = self.name(section.items[1], "a domain name")
                if dname != domain.name:
                    raise self.fail(
                        f"problem '{name}' is for domain '{dname}', but the domain file "
                        f"defines '{domain.name}'",
                        section,
                    )
            elif key == ":requirements":
                self.requirements(section)
            elif key == ":objects":
                for oname, otypes, line in self.typed_list(section.items[1:], False, "object"):
                    if len(otypes) != 1:
                        raise self.fail(f"object '{oname}' cannot have an (either ...) type", line)
                    if otypes[0] not in domain.types:
                        raise self.fail(
                            f"undefined type '{otypes[0]}' of object '{oname}'; types: "
                            f"{choices(domain.types)}",
                            line,
                        )
                    if oname in objects:
                        what = "a domain constant" if oname in domain.constants else "an object"
                        raise self.fail(f"duplicate object '{oname}': already {what}", line)
                    objects[oname] = otypes[0]
            elif key == ":init":
                init_node = section
            elif key == ":metric":
                metric = self.metric(section)
            else:
                if len(section.items) != 2:
                    raise self.fail("expected '(:goal FORMULA)'", section)
                goal_node = section.items[1]
        if ":domain" not in seen:
            raise self.fail(f"problem '{name}' has no '(:domain NAME)'", roots[0])
        if goal_node is None:
            raise self.fail(f"problem '{name}' has no '(:goal ...)'", roots[0])
        problem = PlanningProblem(
            name, domain.name, frozenset(), frozenset(), frozenset(), objects, domain, self.path
        )
        initial: set[Atom] = set()
        numbers: dict[Atom, float] = {}
        if init_node is not None:
            for anode in init_node.items[1:]:
                if (
                    isinstance(anode, SList)
                    and anode.items
                    and isinstance(anode.items[0], Symbol)
                    and anode.items[0].text == "="
                ):
                    term, value = self.number_fact(domain, objects, anode)
                    if term in numbers and numbers[term] != value:
                        raise self.fail(f"{term} is given two values in the init", anode)
                    numbers[term] = value
                    continue
                initial.add(self.ground_atom(problem, anode, "initial atom"))
        scope = _Scope(self, domain, f"the goal of problem '{name}'", {}, objects)
        goal_pos: set[Atom] = set()
        goal_neg: set[Atom] = set()
        for positive, lit in scope.literals(goal_node, allow_eq=False):
            atom = self.ground_atom(problem, lit, "goal atom")
            (goal_pos if positive else goal_neg).add(atom)
        both = goal_pos & goal_neg
        if both:
            raise self.fail(f"the goal asks for {min(both)} to be both true and false", goal_node)
        return PlanningProblem(
            name,
            domain.name,
            frozenset(initial),
            frozenset(goal_pos),
            frozenset(goal_neg),
            objects,
            domain,
            self.path,
            numbers,
            metric,
        )

    def metric(self, section: SList) -> str:
        """``(:metric minimize (total-cost))`` is the one metric understood."""
        items = section.items[1:]
        ok = (
            len(items) == 2
            and isinstance(items[0], Symbol)
            and items[0].text == "minimize"
            and isinstance(items[1], SList)
            and len(items[1].items) == 1
            and isinstance(items[1].items[0], Symbol)
            and items[1].items[0].text == "total-cost"
        )
        if not ok:
            raise self.fail(
                f"unsupported metric '{section}'; only '(:metric minimize (total-cost))' "
                "(:action-costs) is supported",
                section,
            )
        return "minimize total-cost"

    def number_fact(
        self, domain: Domain, objects: dict[str, str], node: SList
    ) -> tuple[Atom, float]:
        """``(= (road-length a b) 5)`` in the init: the function term and its value."""
        items = node.items
        if len(items) != 3 or not isinstance(items[1], SList) or not isinstance(items[2], Symbol):
            raise self.fail(
                f"expected '(= (FUNCTION OBJ ...) NUMBER)' in the init, got '{node}'", node
            )
        term = items[1]
        words = [self.symbol(x, f"a name in '{node}'") for x in term.items]
        if not words:
            raise self.fail(f"empty function term in '{node}'", term)
        fn = domain.functions.get(words[0])
        if fn is None and not (words[0] == "total-cost" and not self.strict):
            raise self.fail(
                f"unknown function '{words[0]}' in the init; functions: "
                f"{choices(domain.functions) if domain.functions else 'none'}",
                term,
            )
        arity = 0 if fn is None else len(fn.params)
        if len(words) - 1 != arity:
            raise self.fail(
                f"wrong arity in '{node}': function '{words[0]}' takes {arity} argument(s)", term
            )
        for w, allowed in zip(words[1:], () if fn is None else fn.types, strict=True):
            if w not in objects:
                raise self.fail(
                    f"undefined object '{w}' in '{node}'; objects: {choices(objects)}", term
                )
            if not domain.fits(objects[w], allowed):
                raise self.fail(f"type mismatch in '{node}': '{w}' is a '{objects[w]}'", term)
        try:
            value = float(items[2].text)
        except ValueError:
            raise self.fail(f"expected a number in '{node}', got '{items[2]}'", items[2]) from None
        if value < 0 or value != value or value == float("inf"):
            raise self.fail(f"function values must be finite and >= 0, got '{node}'", items[2])
        return Atom(words[0], tuple(words[1:])), value

    def ground_atom(self, problem: PlanningProblem, node: Node, what: str) -> Atom:
        lst = self.slist(node, f"an {what} like '(at ball1 rooma)'")
        if not lst.items:
            raise self.fail(f"empty {what} '()'", lst)
        head = lst.items[0]
        if isinstance(head, Symbol) and head.text in ("not", "=", "and", "or"):
            raise self.fail(
                f"expected a ground atom as {what}, got '{lst}' (the initial state is a list "
                "of true atoms; everything else is false)",
                lst,
            )
        words = []
        for item in lst.items:
            text = self.symbol(item, f"an object name in {what} '{lst}'")
            if text.startswith("?"):
                raise self.fail(f"variable '{text}' in {what} '{lst}'; expected objects", item)
            words.append(text)
        atom = Atom(words[0], tuple(words[1:]))
        problem.check_atom(atom, what, lst.line, self.path)
        return atom


def parse_domain(text: str, path: str | Path | None = None, *, strict: bool = False) -> Domain:
    """Parse domain text. path names the file in error messages. Raises PddlError.

    strict: the pedantic reading (no duplicate types, duplicate predicate parameter names,
    glued variables or undeclared total-cost); see the module docstring.
    """
    return _DomainParser(None if path is None else Path(path), strict).parse(text)


def parse_problem(
    text: str, domain: Domain, path: str | Path | None = None, *, strict: bool = False
) -> PlanningProblem:
    """Parse problem text against a parsed domain. Raises PddlError."""
    return _ProblemParser(None if path is None else Path(path), strict).parse(text, domain)


def _read(path: str | Path, what: str) -> str:
    p = Path(path)
    try:
        size = p.stat().st_size
        if size > 4 * MAX_TEXT_CHARS:  # UTF-8 takes at most 4 bytes a character
            raise PddlError(
                f"{what} file too large: {size:,} bytes; the PDDL reader's limit is "
                f"{MAX_TEXT_CHARS:,} characters",
                p,
                1,
            )
        data = p.read_bytes()
    except FileNotFoundError:
        raise PddlError(f"{what} file not found", p) from None
    except OSError as exc:
        raise PddlError(f"cannot read {what} file: {exc}", p) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise PddlError(
            f"cannot read {what} file: not UTF-8 text (byte {data[exc.start]:#04x} at offset "
            f"{exc.start})",
            p,
            line,
        ) from None


def load_domain(path: str | Path, *, strict: bool = False) -> Domain:
    """Read and parse a domain file. Raises PddlError."""
    return parse_domain(_read(path, "domain"), path, strict=strict)


def load_problem(
    domain_path: str | Path, problem_path: str | Path, *, strict: bool = False
) -> PlanningProblem:
    """Read a domain and a problem file into a validated PlanningProblem. Raises PddlError.

    strict: the pedantic reading (see :func:`parse_domain`).
    """
    domain = load_domain(domain_path, strict=strict)
    return parse_problem(_read(problem_path, "problem"), domain, problem_path, strict=strict)
