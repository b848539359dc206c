"""The PDDL front end: what it accepts, and the errors bad input gets (file, line, expectation)."""

from __future__ import annotations

from pathlib import Path

import pytest

from pgswarm.errors import InputError, PgswarmError
from pgswarm.planning import Atom, PddlError, load_domain, load_problem, parse_domain, parse_problem

from .conftest import DATA, SCENARIOS, data_problem

BAD = DATA / "bad"
GRIPPER = DATA / "gripper-domain.pddl"


def test_brick_layering_parses_into_lower_case_model() -> None:
    p = load_problem(
        SCENARIOS / "brick_layering/domain.pddl", SCENARIOS / "brick_layering/problem.pddl"
    )
    assert p.name == "brick-layering-empty"
    assert p.domain_name == "brick-layering"
    assert p.objects == {
        "red-brick": "brick",
        "yellow-brick": "brick",
        "green-brick": "brick",
        "white-brick": "brick",
    }
    assert p.initial == {Atom(f"area{i}-empty") for i in range(1, 5)}
    assert Atom("area1-contains", ("red-brick",)) in p.goal_pos
    assert p.goal_neg == frozenset()
    assert sorted(p.domain.schemas) == [
        f"{verb}-area{i}" for verb in ("empty", "fill") for i in range(1, 5)
    ]


def test_case_is_normalised(tmp_path: Path) -> None:
    dom = parse_domain(
        "(DEFINE (DOMAIN Up) (:Requirements :STRIPS) (:Predicates (On ?X))"
        " (:Action Go :Parameters (?X) :Precondition (On ?X) :Effect (NOT (On ?X))))"
    )
    prob = parse_problem(
        "(define (problem P) (:domain UP) (:objects A) (:init (ON a)) (:goal (not (on A))))", dom
    )
    assert prob.initial == {Atom("on", ("a",))}
    assert prob.goal_neg == {Atom("on", ("a",))}
    assert dom.schemas["go"].params == ("?x",)


def test_types_hierarchy_either_and_constants() -> None:
    dom = parse_domain(
        """(define (domain d) (:requirements :strips :typing :equality)
           (:types truck plane - vehicle vehicle - thing place)
           (:constants depot - place)
           (:predicates (at ?v - vehicle ?p - place) (home ?t - (either truck plane)))
           (:action park :parameters (?v - (either truck plane))
             :precondition (and (at ?v depot) (not (= ?v ?v)))
             :effect (home ?v)))"""
    )
    assert dom.types["truck"] == "vehicle"
    assert dom.types["thing"] == "object"  # declared implicitly as a parent
    assert dom.is_subtype("truck", "thing") and not dom.is_subtype("thing", "truck")
    assert dom.constants == {"depot": "place"}
    assert dom.schemas["park"].types == (("plane", "truck"),)
    assert dom.schemas["park"].pre.neq == (("?v", "?v"),)
    prob = parse_problem(
        "(define (problem q) (:domain d) (:objects t1 - truck p1 - plane x - place)"
        " (:init (at t1 depot)) (:goal (home t1)))",
        dom,
    )
    assert prob.objects["depot"] == "place"  # constants are objects of the problem
    assert prob.objects_of(("vehicle",)) == ("p1", "t1")


def test_classic_domains_parse() -> None:
    for domain, problem in [
        ("gripper-domain", "gripper-4"),
        ("blocksworld-domain", "blocksworld-sussman"),
        ("logistics-domain", "logistics-2cities"),
        ("pigeonhole-domain", "pigeonhole-3in2"),
    ]:
        p = data_problem(domain, problem)
        assert p.goal_pos


# (domain file, problem file or None, file the error must name, line, words it must contain)
BAD_CASES = [
    (
        "unknown-predicate-domain.pddl",
        None,
        "unknown-predicate-domain.pddl",
        7,
        ["unknown predicate 'at-robot'", "'at', 'free'"],
    ),
    (
        "wrong-arity-domain.pddl",
        None,
        "wrong-arity-domain.pddl",
        8,
        ["wrong arity", "takes 2 argument(s), got 1"],
    ),
    (
        GRIPPER,
        "wrong-arity-problem.pddl",
        "wrong-arity-problem.pddl",
        4,
        ["wrong arity", "(at ball1)", "takes 2"],
    ),
    (
        GRIPPER,
        "undefined-object-problem.pddl",
        "undefined-object-problem.pddl",
        5,
        ["undefined object 'ball9'", "'ball1'"],
    ),
    (
        GRIPPER,
        "undefined-type-problem.pddl",
        "undefined-type-problem.pddl",
        3,
        ["undefined type 'box'", "'ball', 'gripper'"],
    ),
    (
        "undefined-variable-domain.pddl",
        None,
        "undefined-variable-domain.pddl",
        7,
        ["undefined variable '?y'", "'?x'"],
    ),
    (
        "duplicate-action-domain.pddl",
        None,
        "duplicate-action-domain.pddl",
        6,
        ["duplicate action 'a'"],
    ),
    (
        GRIPPER,
        "duplicate-object-problem.pddl",
        "duplicate-object-problem.pddl",
        4,
        ["duplicate object 'ball1'"],
    ),
    ("unclosed-domain.pddl", None, "unclosed-domain.pddl", 4, ["syntax error", "never closed"]),
    (
        GRIPPER,
        "extra-paren-problem.pddl",
        "extra-paren-problem.pddl",
        4,
        ["syntax error", "unexpected ')'"],
    ),
    (
        "unsupported-requirement-domain.pddl",
        None,
        "unsupported-requirement-domain.pddl",
        3,
        ["unsupported requirement ':conditional-effects'", "':strips'"],
    ),
    (
        GRIPPER,
        "type-mismatch-problem.pddl",
        "type-mismatch-problem.pddl",
        4,
        ["type mismatch", "'ball1' is a 'ball'", "gripper"],
    ),
    (
        GRIPPER,
        "wrong-domain-problem.pddl",
        "wrong-domain-problem.pddl",
        2,
        ["'blocksworld'", "'gripper'"],
    ),
]


@pytest.mark.parametrize(
    ("domain", "problem", "named", "line", "words"), BAD_CASES, ids=[c[2] for c in BAD_CASES]
)
def test_bad_input_names_file_line_and_expectation(
    domain: str | Path, problem: str | None, named: str, line: int, words: list[str]
) -> None:
    dpath = domain if isinstance(domain, Path) else BAD / domain
    with pytest.raises(PddlError) as info:
        if problem is None:
            load_domain(dpath)
        else:
            load_problem(dpath, BAD / problem)
    err = info.value
    assert isinstance(err, InputError) and isinstance(err, PgswarmError)
    assert err.path is not None and err.path.name == named
    assert err.line == line, str(err)
    text = str(err)
    assert text.startswith(f"{err.path}:{line}: ")
    for word in words:
        assert word in text, text


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("(define (domain d) (:predicates (p) (p)))", ["duplicate predicate 'p'"]),
        ("(define (domain d) (:types a - b a - c))", ["two parents, b and c"]),
        ("(define (domain d) (:types a - b b - a))", ["cyclic type hierarchy"]),
        ("(define (domain d) (:predicates (p ?x - thing)))", ["undefined type 'thing'"]),
        (
            "(define (domain d) (:functions (f) - object))",
            ["function type 'object' is not supported"],
        ),
        (
            "(define (domain d) (:derived (p) (q)))",
            ["unsupported section ':derived'", "':derived-predicates'"],
        ),
        (
            "(define (domain d) (:predicates (p)) (:action a :effect (when (p) (p))))",
            ["unsupported formula '(when ...)'"],
        ),
        (
            "(define (domain d) (:predicates (p)) (:action a :precondition (or (p) (p)) :effect (p)))",
            ["unsupported formula '(or ...)'"],
        ),
        ("(define (domain d) (:predicates (p)) (:action a :parameters ()))", ["has no ':effect'"]),
        (
            "(define (domain d) (:predicates (p)) (:action a :cost 1 :effect (p)))",
            ["unknown key ':cost'"],
        ),
        ("(define (problem d))", ["expected a domain file"]),
        ("(define (domain d)) (define (domain e))", ["exactly one"]),
        (
            "(define (domain d) (:constants k) (:predicates (p ?x)) (:action a :effect (p j)))",
            ["undefined constant 'j'", "'k'"],
        ),
    ],
)
def test_domain_errors(text: str, words: list[str]) -> None:
    with pytest.raises(PddlError) as info:
        parse_domain(text, "d.pddl")
    assert info.value.line is not None
    for word in words:
        assert word in str(info.value)


@pytest.mark.parametrize(
    ("text", "words"),
    [
        ("(define (problem q) (:domain gripper) (:init) )", ["has no '(:goal ...)'"]),
        ("(define (problem q) (:init) (:goal (and)))", ["has no '(:domain NAME)'"]),
        (
            "(define (problem q) (:domain gripper) (:objects r - room) (:init (at-robby ?r)) (:goal (and)))",
            ["variable '?r'"],
        ),
        (
            "(define (problem q) (:domain gripper) (:objects r - room) (:init (not (at-robby r))) (:goal (and)))",
            ["expected a ground atom"],
        ),
        (
            "(define (problem q) (:domain gripper) (:objects r - room) (:init) (:goal (or (at-robby r))))",
            ["unsupported formula '(or ...)'"],
        ),
        (
            "(define (problem q) (:domain gripper) (:objects r - room) (:init) (:goal (and (at-robby r) (not (at-robby r)))))",
            ["both true and false"],
        ),
        (
            "(define (problem q) (:domain gripper) (:objects r - room) (:init) (:init) (:goal (and)))",
            ["duplicate section ':init'"],
        ),
    ],
)
def test_problem_errors(text: str, words: list[str]) -> None:
    dom = load_domain(GRIPPER)
    with pytest.raises(PddlError) as info:
        parse_problem(text, dom, "q.pddl")
    assert str(info.value).startswith("q.pddl:")
    for word in words:
        assert word in str(info.value)


def test_missing_file_is_a_pddl_error(tmp_path: Path) -> None:
    with pytest.raises(PddlError, match="domain file not found"):
        load_problem(tmp_path / "nope.pddl", tmp_path / "nope2.pddl")
    with pytest.raises(PddlError, match="problem file not found"):
        load_problem(GRIPPER, tmp_path / "nope2.pddl")
