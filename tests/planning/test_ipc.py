"""The planner on the planning community's files and idioms: lenient reading with a strict mode,
action costs, the standard parallel semantics (lock atoms), and the independent plan checker.

The IPC files are read in place from ``../shared/testdata/ipc_strips/`` (never copied into the
project; see its README for the source); tests that need them skip when it is absent.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from pgswarm.planning import (
    PddlError,
    graphplan,
    ground,
    load_problem,
    make_plan,
    parse_domain,
    parse_problem,
    validate_plan,
)
from pgswarm.planning.errors import InvalidPlanError
from pgswarm.planning.plan import ParallelPlan

from . import plan_check

IPC = Path(__file__).resolve().parents[3] / "shared" / "testdata" / "ipc_strips"
needs_ipc = pytest.mark.skipif(not IPC.is_dir(), reason="../shared/testdata/ipc_strips absent")

# (folder, domain file, problem file): quick ones (< 1 s each on one core).
QUICK = [
    ("logistics00", "domain.pddl", "probLOGISTICS-4-0.pddl"),
    ("storage", "domain.pddl", "p01.pddl"),
    ("zenotravel", "domain.pddl", "p01.pddl"),
    ("rovers", "domain.pddl", "p01.pddl"),
    ("transport-opt08-strips", "domain.pddl", "p01.pddl"),
    ("woodworking-opt08-strips", "domain.pddl", "p21.pddl"),
    ("pegsol-08-strips", "domain.pddl", "p01.pddl"),
    ("scanalyzer-08-strips", "domain.pddl", "p22.pddl"),
    ("parcprinter-08-strips", "p01-domain.pddl", "p01.pddl"),
]


@needs_ipc
@pytest.mark.parametrize(("folder", "dfile", "pfile"), QUICK, ids=[q[0] for q in QUICK])
def test_ipc_problem_plans_and_passes_the_independent_checker(
    folder: str, dfile: str, pfile: str
) -> None:
    d, p = IPC / folder / dfile, IPC / folder / pfile
    problem = load_problem(d, p)
    plan = make_plan(problem)
    validate_plan(problem, plan)
    cost = plan_check.check_plan(plan_check.load(d, p), plan_check.plan_steps(plan))
    if problem.domain.has_costs:
        assert plan.info["cost"] == pytest.approx(cost)
        assert plan.info["cost"] <= plan.info["cost_first_found"]


@needs_ipc
@pytest.mark.parametrize(
    ("folder", "dfile", "words"),
    [
        ("logistics00", "domain.pddl", ["duplicate parameter '?obj' in predicate 'in'"]),
        ("storage", "domain.pddl", ["duplicate type 'area'"]),
        ("tidybot-opt11-strips", "domain.pddl", ["duplicate type 'object'"]),
        ("zenotravel", "domain.pddl", ["'?' inside the symbol 'aircraft?a'"]),
    ],
)
def test_ipc_idioms_are_errors_only_when_strict(folder: str, dfile: str, words: list[str]) -> None:
    text = (IPC / folder / dfile).read_text()
    parse_domain(text, IPC / folder / dfile)
    with pytest.raises(PddlError) as info:
        parse_domain(text, IPC / folder / dfile, strict=True)
    assert info.value.line is not None
    for w in words:
        assert w in str(info.value)


@needs_ipc
def test_adl_domain_names_the_requirement() -> None:
    with pytest.raises(PddlError, match="unsupported requirement ':adl'") as info:
        load_problem(IPC / "pathways" / "domain_p01.pddl", IPC / "pathways" / "p01.pddl")
    assert info.value.line == 5


LENIENT = """
(define (domain d) (:requirements :strips :typing)
  (:types area - object place - object area - place)
  (:predicates (in ?o ?o) (at?x - area))
  (:action go :parameters (?a - area ?b - area) :precondition (at ?a)
     :effect (and (not (at ?a)) (at?b))))
"""


def test_lenient_reading_of_common_idioms() -> None:
    dom = parse_domain(LENIENT)
    assert dom.types["area"] == "place"
    assert dom.predicates["in"].params == ("?o", "?o")
    assert [a.predicate for a in dom.schemas["go"].add] == ["at"]
    with pytest.raises(PddlError, match=r"'\?' inside the symbol 'at\?x'"):
        parse_domain(LENIENT, strict=True)
    with pytest.raises(PddlError, match="duplicate type 'area'"):
        parse_domain(LENIENT.replace("?x", " ?x").replace("?b)", " ?b)"), strict=True)


@pytest.mark.parametrize(
    ("text", "words"),
    [
        (
            "(define (domain d) (:predicates (p)) (:action a :effect (increase (fuel) 1)))",
            ["only '(increase (total-cost) N)'", ":numeric-fluents"],
        ),
        (
            "(define (domain d) (:functions (total-cost)) (:predicates (p))"
            " (:action a :effect (increase (total-cost) -1)))",
            [">= 0"],
        ),
        (
            "(define (domain d) (:functions (total-cost)) (:predicates (p))"
            " (:action a :effect (increase (total-cost) (len))))",
            ["unknown function 'len'"],
        ),
        (
            "(define (domain d) (:predicates (p)) (:action a :precondition (forall (?x) (p))"
            " :effect (p)))",
            ["'(forall ...)'", "':universal-preconditions' (part of :adl)"],
        ),
        (
            "(define (domain d) (:predicates (p)) (:action a :precondition (< 1 2) :effect (p)))",
            [":numeric-fluents"],
        ),
    ],
)
def test_cost_and_adl_errors_name_line_and_requirement(text: str, words: list[str]) -> None:
    with pytest.raises(PddlError) as info:
        parse_domain(text, "d.pddl")
    assert str(info.value).startswith("d.pddl:1: ")
    for w in words:
        assert w in str(info.value)


def test_undeclared_total_cost_is_an_error_only_when_strict() -> None:
    text = "(define (domain d) (:predicates (p)) (:action a :effect (and (p) (increase (total-cost) 2))))"
    assert parse_domain(text).schemas["a"].cost == 2
    with pytest.raises(PddlError, match="not declared"):
        parse_domain(text, strict=True)


# Two routes to the goal in the same number of steps: a cheap and a dear action, and a
# redundant dear action the search might add; costs from a static function in the init.
COSTS = """
(define (domain costs) (:requirements :strips :typing :action-costs)
  (:types place)
  (:predicates (at ?p - place) (road ?a ?b - place) (visited ?p - place))
  (:functions (total-cost) - number (len ?a ?b - place) - number)
  (:action drive :parameters (?a ?b - place)
     :precondition (and (at ?a) (road ?a ?b))
     :effect (and (not (at ?a)) (at ?b) (visited ?b) (increase (total-cost) (len ?a ?b))))
  (:action teleport :parameters (?a ?b - place)
     :precondition (and (at ?a))
     :effect (and (not (at ?a)) (at ?b) (visited ?b) (increase (total-cost) 100))))
"""
COSTS_PROBLEM = """
(define (problem c1) (:domain costs)
  (:objects a b c - place)
  (:init (at a) (road a b) (road b c) (road a c) (= (len a b) 3) (= (len b c) 4) (= (len a c) 9)
         (= (total-cost) 0))
  (:goal (and (at c)))
  (:metric minimize (total-cost)))
"""


def test_action_costs_are_parsed_reported_and_cheaper_achievers_preferred() -> None:
    dom = parse_domain(COSTS)
    problem = parse_problem(COSTS_PROBLEM, dom)
    assert problem.metric == "minimize total-cost"
    plan = make_plan(problem)
    # One step is optimal; drive a c (9) is preferred to teleport a c (100).
    assert [[str(a) for a in s] for s in plan] == [["(drive a c)"]]
    assert plan.info["cost"] == 9
    task = ground(problem)
    assert {str(ga.action): ga.cost for ga in task.actions}["(drive a b)"] == 3


def test_missing_cost_value_makes_the_action_inapplicable() -> None:
    dom = parse_domain(COSTS)
    problem = parse_problem(COSTS_PROBLEM.replace("(= (len a c) 9)", ""), dom)
    names = {str(ga.action) for ga in ground(problem).actions}
    assert "(drive a c)" not in names and "(drive a b)" in names


# Two rovers share one channel: communicating deletes and re-adds (channel-free ?c).
LOCK = """
(define (domain lock) (:requirements :strips)
  (:predicates (channel-free ?c) (has ?r) (sent ?r) (rover ?r) (channel ?c))
  (:action send :parameters (?r ?c)
     :precondition (and (rover ?r) (channel ?c) (has ?r) (channel-free ?c))
     :effect (and (not (channel-free ?c)) (channel-free ?c) (sent ?r))))
"""
LOCK_PROBLEM = """
(define (problem two) (:domain lock)
  (:objects r1 r2 ch)
  (:init (rover r1) (rover r2) (channel ch) (has r1) (has r2) (channel-free ch))
  (:goal (and (sent r1) (sent r2))))
"""


def test_a_lock_atom_keeps_its_users_in_separate_steps() -> None:
    problem = parse_problem(LOCK_PROBLEM, parse_domain(LOCK))
    task = ground(problem)
    send = task.actions[0]
    assert send.readd == {a for a in send.pre_pos if a.predicate == "channel-free"}
    assert not (send.delete & send.add)  # the final effect: the lock stays free
    plan = graphplan(task)
    assert [len(s) for s in plan] == [1, 1]
    validate_plan(problem, plan)
    both = ParallelPlan.of([[a for s in plan for a in s]])
    with pytest.raises(InvalidPlanError, match="interfere"):
        validate_plan(problem, both)
    with pytest.raises(AssertionError, match="deletes"):
        plan_check.check_plan(plan_check.model_from_problem(problem), plan_check.plan_steps(both))


def test_the_checker_catches_bad_plans() -> None:
    problem = parse_problem(LOCK_PROBLEM, parse_domain(LOCK))
    model = plan_check.model_from_problem(problem)
    assert plan_check.check_plan(model, [["(send r1 ch)"], ["(send r2 ch)"]]) == 0
    with pytest.raises(AssertionError, match="goal"):
        plan_check.check_plan(model, [["(send r1 ch)"]])
    with pytest.raises(AssertionError, match="not applicable"):
        plan_check.check_plan(model, [["(send ch r1)"]])


def test_every_plan_of_a_test_is_checked(every_plan_checked: list) -> None:
    problem = parse_problem(LOCK_PROBLEM, parse_domain(LOCK))
    make_plan(problem)
    assert len(every_plan_checked) == 1
