"""Errors of the planning layer, all under :class:`pgswarm.errors.PgswarmError`."""

from __future__ import annotations

from pgswarm.errors import InputError, PgswarmError

__all__ = ["InvalidPlanError", "PddlError", "PlanningError", "UnsolvableError"]


class PlanningError(PgswarmError):
    """Root of the planning layer's errors."""


class PddlError(PlanningError, InputError):
    """Bad PDDL input: names the file, the line where known, and what was expected.

    Raised for syntax errors, unknown predicates or types, wrong arity, undefined objects,
    duplicate names and unsupported requirements.
    """


class UnsolvableError(PlanningError):
    """The problem has no plan: the planning graph levelled off and the search proved it.

    Attributes:
        problem: name of the PDDL problem.
        reason: why (goals never reachable, goals mutex at the fixpoint, or nogoods stopped
            changing at the levelled-off level).
        levels: number of planning-graph levels built before giving up.
    """

    def __init__(self, problem: str, reason: str, levels: int):
        self.problem = problem
        self.reason = reason
        self.levels = levels
        super().__init__(f"problem '{problem}' is unsolvable: {reason} ({levels} graph levels)")


class InvalidPlanError(PlanningError):
    """A plan does not solve its problem.

    Attributes:
        step: 0-based index of the offending step, or None when the goal check failed.
        action: textual form of the offending action, or None.
    """

    def __init__(self, detail: str, step: int | None = None, action: str | None = None):
        self.step = step
        self.action = action
        self.detail = detail
        where = "plan"
        if step is not None:
            where += f" step {step + 1}"
        if action is not None:
            where += f" action {action}"
        super().__init__(f"{where}: {detail}")
