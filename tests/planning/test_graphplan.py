"""GraphPlan: the scenarios' plans, validity and step-optimality on classic domains,
unsolvable problems (level-off and the nogood termination test), symmetry, determinism."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from pgswarm.planning import (
    Action,
    Atom,
    ParallelPlan,
    PlanningError,
    PlanningProblem,
    UnsolvableError,
    graphplan,
    ground,
    make_plan,
    parse_action,
    parse_domain,
    parse_problem,
    symmetry_classes,
    validate_plan,
)

from .conftest import DATA, brute_force_steps, data_problem, scenario_problem

ROOT = Path(__file__).resolve().parents[2]
FILLS = [
    "(fill-area1 red-brick)",
    "(fill-area2 yellow-brick)",
    "(fill-area3 green-brick)",
    "(fill-area4 white-brick)",
]


def steps_text(plan: ParallelPlan) -> list[list[str]]:
    return [[str(a) for a in step] for step in plan]


def test_brick_layering_from_empty_is_the_four_fills() -> None:
    problem = scenario_problem("brick_layering")
    plan = make_plan(problem)
    validate_plan(problem, plan)
    assert steps_text(plan) == [[a] for a in FILLS]


@pytest.mark.parametrize(
    ("after", "prefix"),
    [
        (2, ["(empty-area2 yellow-brick)"]),
        (3, ["(empty-area3 green-brick)", "(empty-area2 yellow-brick)"]),
        (
            4,
            [
                "(empty-area4 white-brick)",
                "(empty-area3 green-brick)",
                "(empty-area2 yellow-brick)",
            ],
        ),
    ],
)
def test_brick_layering_adaptability_replans(after: int, prefix: list[str]) -> None:
    """The paper's experiment 3: red removed from area1 after step 2, 3 or 4."""
    expected = [[a] for a in prefix + FILLS]
    from_file = scenario_problem("brick_layering", f"problems/after_step{after}.pddl")
    plan = make_plan(from_file)
    validate_plan(from_file, plan)
    assert steps_text(plan) == expected
    # the same state reached by executing the plan and removing the red layer, as the
    # executive does with with_initial()
    base = scenario_problem("brick_layering")
    state = set(base.initial)
    for step in make_plan(base).steps[:after]:
        for act in step:
            ga = ground(base).action(act)
            assert ga is not None
            state = set(ga.apply(state))
    state.discard(Atom("area1-contains", ("red-brick",)))
    state.add(Atom("area1-empty"))
    assert frozenset(state) == from_file.initial
    assert steps_text(make_plan(base.with_initial(state))) == expected


def test_two_walls_has_two_steps_of_two_parallel_actions() -> None:
    problem = scenario_problem("two_walls")
    plan = make_plan(problem)
    validate_plan(problem, plan)
    assert steps_text(plan) == [
        ["(fill-north1 red-brick)", "(fill-south1 green-brick)"],
        ["(fill-north2 yellow-brick)", "(fill-south2 white-brick)"],
    ]


def gripper_steps(n: int) -> int:
    """Optimal parallel length: ceil(n/2) round trips of pick, move, drop, move, less the last
    move back (2n - 1 for even n)."""
    return 4 * ((n + 1) // 2) - 1


@pytest.mark.parametrize("n", [1, 2, 3, 4, 6, 8, 10])
def test_gripper_plans_are_valid_and_step_optimal(
    n: int, gripper: Callable[[int], PlanningProblem]
) -> None:
    problem = gripper(n)
    plan = make_plan(problem)
    validate_plan(problem, plan)
    validate_plan(ground(problem), plan)
    assert len(plan) == gripper_steps(n)
    if n % 2 == 0:
        assert len(plan) == 2 * n - 1
    if n <= 6:  # no plan one step shorter (GraphPlan's exhaustive search at that length)
        with pytest.raises(PlanningError, match=f"no plan within {len(plan) - 1} steps"):
            graphplan(ground(problem), max_steps=len(plan) - 1)


@pytest.mark.parametrize(
    ("domain", "problem"),
    [
        ("gripper-domain", "gripper-4"),
        ("blocksworld-domain", "blocksworld-sussman"),
        ("blocksworld-domain", "blocksworld-reverse4"),
        ("logistics-domain", "logistics-2cities"),
        ("pigeonhole-domain", "pigeonhole-2in2"),
    ],
)
def test_classic_plans_match_brute_force_optimum(domain: str, problem: str) -> None:
    p = data_problem(domain, problem)
    task = ground(p)
    plan = graphplan(task)
    validate_plan(p, plan)
    assert len(plan) == brute_force_steps(task)


def test_logistics_uses_parallel_steps() -> None:
    plan = make_plan(data_problem("logistics-domain", "logistics-2cities"))
    assert plan[0].actions == (
        parse_action("(load p1 t1 po1)"),
        parse_action("(load p2 t2 po2)"),
    )


def brick_states(rng: np.random.Generator, count: int) -> list[frozenset[Atom]]:
    """Random Brick Layering states: each area empty or holding one brick."""
    bricks = ["green-brick", "red-brick", "white-brick", "yellow-brick"]
    out = []
    for _ in range(count):
        state = set()
        for area in range(1, 5):
            pick = int(rng.integers(0, 5))
            if pick == 4:
                state.add(Atom(f"area{area}-empty"))
            else:
                state.add(Atom(f"area{area}-contains", (bricks[pick],)))
        out.append(frozenset(state))
    return out


def test_brick_layering_random_states_are_step_optimal() -> None:
    base = scenario_problem("brick_layering")
    for state in brick_states(np.random.default_rng(7), 12):
        problem = base.with_initial(state)
        task = ground(problem)
        plan = graphplan(task)
        validate_plan(problem, plan)
        assert len(plan) == brute_force_steps(task), sorted(state)


def test_goal_already_true_gives_the_empty_plan() -> None:
    base = scenario_problem("brick_layering")
    plan = make_plan(base.with_initial(base.goal_pos))
    assert len(plan) == 0 and plan.actions() == []
    validate_plan(base.with_initial(base.goal_pos), plan)


def test_negative_goal_and_canonical_tie_break() -> None:
    """Any brick makes area4 non-empty; the canonical (sorted) first one is chosen."""
    base = scenario_problem("brick_layering")
    problem = base.with_goal([], [Atom("area4-empty")])
    plan = make_plan(problem)
    validate_plan(problem, plan)
    assert steps_text(plan) == [["(fill-area4 green-brick)"]]


def test_negative_preconditions_keep_holes_single() -> None:
    p = data_problem("pigeonhole-domain", "pigeonhole-2in2")
    plan = make_plan(p)
    validate_plan(p, plan)
    assert steps_text(plan) == [["(place p1 h1)", "(place p2 h2)"]]


def test_unsolvable_by_nogood_termination_test() -> None:
    """Three pigeons, two holes: every pair of goals is fine at the fixpoint, so only
    Blum & Furst's nogood test (with or without symmetry) can prove it unsolvable."""
    p = data_problem("pigeonhole-domain", "pigeonhole-3in2")
    for symmetry in (True, False):
        with pytest.raises(UnsolvableError) as info:
            graphplan(ground(p), symmetry=symmetry)
        assert "termination test" in info.value.reason
        assert info.value.problem == "pigeonhole-3in2"
    # sanity: two of the three goals are reachable together
    two = p.with_goal([Atom("placed", ("p1",)), Atom("placed", ("p2",))])
    assert len(make_plan(two)) == 1


def test_unsolvable_by_mutex_goals_at_level_off() -> None:
    base = scenario_problem("brick_layering")
    problem = base.with_goal(
        [Atom("area1-contains", ("red-brick",)), Atom("area1-contains", ("yellow-brick",))]
    )
    with pytest.raises(UnsolvableError, match="mutex once the planning graph has levelled off"):
        make_plan(problem)


def test_unsolvable_by_unreachable_goal(gripper: Callable[[int], PlanningProblem]) -> None:
    p = gripper(2)
    stuck = p.with_initial(a for a in p.initial if a.predicate != "free")  # no free gripper
    with pytest.raises(UnsolvableError, match=r"never reachable: \(at ball1 roomb\)"):
        make_plan(stuck)


def test_symmetry_classes_are_sound(gripper: Callable[[int], PlanningProblem]) -> None:
    assert symmetry_classes(ground(gripper(4))) == [
        ["ball1", "ball2", "ball3", "ball4"],
        ["left", "right"],
    ]
    # distinct goals break the brick symmetry
    assert symmetry_classes(ground(scenario_problem("brick_layering"))) == []
    # ball1 already in roomb is not interchangeable with the others
    p = gripper(3)
    moved = p.with_initial(
        (p.initial - {Atom("at", ("ball1", "rooma"))}) | {Atom("at", ("ball1", "roomb"))}
    )
    assert symmetry_classes(ground(moved)) == [["ball2", "ball3"], ["left", "right"]]


@pytest.mark.parametrize(
    ("domain", "problem"),
    [("gripper-domain", "gripper-4"), ("logistics-domain", "logistics-2cities")],
)
def test_symmetry_does_not_change_the_plan(domain: str, problem: str) -> None:
    task = ground(data_problem(domain, problem))
    with_sym = graphplan(task, symmetry=True)
    without = graphplan(task, symmetry=False)
    assert with_sym == without
    if domain.startswith("gripper"):
        assert with_sym.info["nodes"] < without.info["nodes"]


def test_gripper_six_same_plan_without_symmetry(gripper: Callable[[int], PlanningProblem]) -> None:
    task = ground(gripper(6))
    assert graphplan(task, symmetry=False) == graphplan(task)


def test_plan_info_fields() -> None:
    plan = make_plan(scenario_problem("brick_layering"))
    info = plan.info
    assert info["planner"] == "graphplan"
    assert info["levels"] == 5
    assert info["time_s"] > 0
    assert info["problem"] == "brick-layering-empty"


SCRIPT = """
import json, sys
sys.path.insert(0, {tests!r})
from planning.conftest import data_problem, scenario_problem
from pgswarm.planning import make_plan
out = {{}}
for name, p in [
    ("gripper", data_problem("gripper-domain", "gripper-4")),
    ("logistics", data_problem("logistics-domain", "logistics-2cities")),
    ("two_walls", scenario_problem("two_walls")),
    ("sussman", data_problem("blocksworld-domain", "blocksworld-sussman")),
]:
    out[name] = make_plan(p).to_json()["steps"]
print(json.dumps(out, sort_keys=True))
"""


def test_plans_identical_across_hash_seeds() -> None:
    script = SCRIPT.format(tests=str(ROOT / "tests"))
    outputs = []
    for seed in ("0", "1", "12345"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        res = subprocess.run(
            [sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True
        )
        outputs.append(res.stdout)
    assert outputs[0] == outputs[1] == outputs[2]
    here = json.loads(outputs[0])
    assert (
        here["gripper"] == make_plan(data_problem("gripper-domain", "gripper-4")).to_json()["steps"]
    )
    assert len(here["two_walls"]) == 2


def test_actions_in_steps_are_sorted_and_non_mutex(
    gripper: Callable[[int], PlanningProblem],
) -> None:
    plan = make_plan(gripper(4))
    for step in plan:
        assert list(step.actions) == sorted(step.actions)
    assert plan[0].actions == (
        Action("pick", ("ball1", "rooma", "left")),
        Action("pick", ("ball2", "rooma", "right")),
    )


@pytest.mark.parametrize(("pigeons", "holes"), [(1, 1), (2, 1), (2, 3), (3, 3), (4, 3), (5, 4)])
def test_pigeonhole_solvable_iff_enough_holes(pigeons: int, holes: int) -> None:
    dom = data_problem("pigeonhole-domain", "pigeonhole-2in2").domain
    objs = " ".join(f"p{i}" for i in range(pigeons)) + " - pigeon "
    objs += " ".join(f"h{i}" for i in range(holes)) + " - hole"
    goal = " ".join(f"(placed p{i})" for i in range(pigeons))
    problem = parse_problem(
        f"(define (problem ph) (:domain pigeonhole) (:objects {objs}) (:init) (:goal (and {goal})))",
        dom,
    )
    for symmetry in (True, False):
        if pigeons <= holes:
            plan = graphplan(ground(problem), symmetry=symmetry)
            validate_plan(problem, plan)
            assert len(plan) == 1 and len(plan[0]) == pigeons
        else:
            with pytest.raises(UnsolvableError):
                graphplan(ground(problem), symmetry=symmetry)


def random_strips(rng: np.random.Generator, facts: int, actions: int) -> PlanningProblem:
    """A random propositional problem with negative preconditions and goals."""
    schemas = []
    for j in range(actions):
        # per fact: 0 untouched, 1 precondition, 2 add, 3 delete, 4 precondition + delete,
        # 5 negative precondition + add
        roles = rng.integers(0, 6, size=facts)
        pre = [f"(p{i})" for i in range(facts) if roles[i] in (1, 4)]
        pre += [f"(not (p{i}))" for i in range(facts) if roles[i] == 5]
        eff = [f"(p{i})" for i in range(facts) if roles[i] in (2, 5)]
        eff += [f"(not (p{i}))" for i in range(facts) if roles[i] in (3, 4)] or [f"(p{j % facts})"]
        schemas.append(
            f"(:action a{j} :parameters () :precondition (and {' '.join(pre)})"
            f" :effect (and {' '.join(eff)}))"
        )
    preds = " ".join(f"(p{i})" for i in range(facts))
    dom = parse_domain(
        "(define (domain r) (:requirements :strips :negative-preconditions)"
        f" (:predicates {preds}) {' '.join(schemas)})"
    )
    init = " ".join(f"(p{i})" for i in range(facts) if rng.random() < 0.4)
    chosen = rng.choice(facts, size=int(rng.integers(1, 4)), replace=False)
    goal = " ".join(f"(p{i})" if rng.random() < 0.7 else f"(not (p{i}))" for i in chosen)
    return parse_problem(
        f"(define (problem q) (:domain r) (:init {init}) (:goal (and {goal})))", dom
    )


def test_random_problems_agree_with_brute_force() -> None:
    """Solvable exactly when breadth-first search finds a plan, and then equally short;
    unsolvable ones must be caught by the termination tests (the loop would not end)."""
    rng = np.random.default_rng(2026)
    outcomes = {"plan": 0, "unsolvable": 0}
    for _ in range(120):
        problem = random_strips(rng, facts=int(rng.integers(4, 8)), actions=int(rng.integers(3, 9)))
        task = ground(problem)
        best = brute_force_steps(task, limit=200)
        try:
            plan = graphplan(task)
        except UnsolvableError:
            assert best is None
            outcomes["unsolvable"] += 1
            continue
        validate_plan(problem, plan)
        assert len(plan) == best
        outcomes["plan"] += 1
    assert min(outcomes.values()) >= 20  # both kinds exercised


def test_plan_does_not_depend_on_the_order_of_the_file() -> None:
    """Objects, initial atoms, goals and action schemas written in another order, in other
    case: the same plan (tie-breaking follows sorted names, not the text)."""
    dom_text = (DATA / "logistics-domain.pddl").read_text()
    prob_text = (DATA / "logistics-2cities.pddl").read_text()
    reference = make_plan(parse_problem(prob_text, parse_domain(dom_text)))
    # swap the order of the four action schemas
    head, *actions = dom_text.split("  (:action ")
    last = actions[-1].rstrip()
    assert last.endswith("))")
    actions[-1] = last[:-1] + "\n"
    reordered_dom = head + "".join("  (:action " + a for a in reversed(actions)) + ")"
    # reverse the objects and initial atoms, upper-case everything
    reordered_prob = """(define (problem LOGISTICS-2CITIES) (:domain LOGISTICS)
      (:objects AP2 AP1 - AIRPORT PO2 PO1 - LOCATION PLANE - AIRPLANE T2 T1 - TRUCK
                P2 P1 - PACKAGE C2 C1 - CITY)
      (:init (AT P2 PO2) (AT P1 PO1) (AT PLANE AP1) (AT T2 PO2) (AT T1 PO1)
             (IN-CITY AP2 C2) (IN-CITY PO2 C2) (IN-CITY AP1 C1) (IN-CITY PO1 C1))
      (:goal (and (AT P2 PO1) (AT P1 PO2))))"""
    dom = parse_domain(reordered_dom)
    assert list(dom.schemas) == ["drive", "fly", "load", "unload"]
    assert reordered_dom.index("(:action fly") < reordered_dom.index("(:action load")
    assert make_plan(parse_problem(reordered_prob, dom)) == reference
