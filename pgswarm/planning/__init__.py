"""Planning: PDDL -> grounded STRIPS -> GraphPlan -> step-optimal ParallelPlan.

Planning knows nothing of robots. Every robot runs the same deterministic planner on the same
problem and gets the identical plan::

    problem = load_problem("domain.pddl", "problem.pddl")
    plan = make_plan(problem)                    # raises UnsolvableError
    validate_plan(problem, plan)                 # raises InvalidPlanError
    replan = make_plan(problem.with_initial(observed_atoms))
"""

from pgswarm.planning.atoms import Action, Atom, parse_action, parse_atom
from pgswarm.planning.errors import InvalidPlanError, PddlError, PlanningError, UnsolvableError
from pgswarm.planning.graphplan import graphplan, symmetry_classes
from pgswarm.planning.grounding import GroundAction, Task, ground, instantiate
from pgswarm.planning.pddl import load_domain, load_problem, parse_domain, parse_problem
from pgswarm.planning.plan import ParallelPlan, Step
from pgswarm.planning.planner import make_plan, plan_files
from pgswarm.planning.problem import Domain, PlanningProblem
from pgswarm.planning.validate import validate_plan

__all__ = [
    "Action",
    "Atom",
    "Domain",
    "GroundAction",
    "InvalidPlanError",
    "ParallelPlan",
    "PddlError",
    "PlanningError",
    "PlanningProblem",
    "Step",
    "Task",
    "UnsolvableError",
    "graphplan",
    "ground",
    "instantiate",
    "load_domain",
    "load_problem",
    "make_plan",
    "parse_action",
    "parse_atom",
    "parse_domain",
    "parse_problem",
    "plan_files",
    "symmetry_classes",
    "validate_plan",
]
