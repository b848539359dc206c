"""Plan epochs: the deterministic names of the successive plans of a run.

Line 7 of the paper's loop (``successes <- {}``) resets the success tokens at every replan. Taken
literally, that loses counts that span plans and lets stale tokens gossiped back by slow agents
re-complete actions. Instead, tokens are never forgotten, and every token carries the *epoch* it
was produced in; "the current successes" are the current epoch's tokens.

An epoch is named by a hash chain, ``id_k = H(id_{k-1}, sorted initial state of plan k)``, with
``id_0 = H("root", problem.initial)``. Every agent that replans from the same epoch to the same
state computes the same id, with no communication; returning to a previously seen state (after
``(empty-area2 yellow-brick)`` the target is empty again, as at the start) yields a *new* id, so
old fill tokens are not reused. Ids are SHA-1 based, independent of PYTHONHASHSEED.

An :class:`EpochRecord` travels in gossip so that a receiver can adopt a newer epoch without
having seen its parents: it carries the state the plan starts from, the depth in the chain, and
``inherit``: the ground actions whose count continues from the parent epoch (an action of both
plans whose effects do not hold yet, e.g. ``(fill-south1 green-brick)`` of Two Walls when the
parallel north action finished first). Adoption rule: a
deeper record wins; at equal depth the smaller id wins (a total order, so forks converge).
"""

from __future__ import annotations

import hashlib
from collections.abc import Iterable
from dataclasses import dataclass

from pgswarm.planning import Atom

__all__ = ["EpochRecord", "child_epoch", "is_newer", "root_epoch", "state_text"]


def state_text(state: Iterable[Atom]) -> str:
    """Canonical text of a state: its atoms in PDDL text, sorted, space-separated."""
    return " ".join(sorted(str(a) for a in state))


def _hash(parent: str, state: frozenset[Atom]) -> str:
    return hashlib.sha1(f"{parent}|{state_text(state)}".encode()).hexdigest()[:16]


@dataclass(frozen=True, slots=True)
class EpochRecord:
    """One epoch of the chain.

    id: 16 hex digits; depth: 0 for the problem's initial state, +1 per replan; parent: the id
    of the epoch it follows (None at the root); state: the initial state of its plan;
    inherit: PDDL texts of the ground actions whose token count continues from ``parent``;
    sensed_at: time [ticks] of the newest external sensor report the chain is based on
    (metadata, not part of the id: agents ignore older reports, so a late, stale report cannot
    undo what a newer one taught); created_at: the tick at which its creator entered it
    (metadata, not part of the id).
    """

    id: str
    depth: int
    parent: str | None
    state: frozenset[Atom]
    inherit: frozenset[str] = frozenset()
    sensed_at: int = -1
    created_at: int = -1


def root_epoch(state: frozenset[Atom]) -> EpochRecord:
    """Epoch 0 of a run: the problem's initial state."""
    return EpochRecord(_hash("root", state), 0, None, state)


def child_epoch(
    parent: EpochRecord,
    state: frozenset[Atom],
    inherit: Iterable[str] = (),
    sensed_at: int | None = None,
    created_at: int = -1,
) -> EpochRecord:
    """The epoch that follows ``parent`` when the evaluated state becomes ``state``."""
    return EpochRecord(
        _hash(parent.id, state),
        parent.depth + 1,
        parent.id,
        state,
        frozenset(inherit),
        parent.sensed_at if sensed_at is None else max(sensed_at, parent.sensed_at),
        created_at,
    )


def is_newer(candidate: EpochRecord, current: EpochRecord) -> bool:
    """Whether an agent in ``current`` adopts ``candidate``.

    The branch based on the newest sensor information wins (larger ``sensed_at``), then the
    deeper one, then the smaller id: a total order on (sensed_at, depth, id), and a replan's
    child always follows its parent in it (sensed_at never decreases, depth grows), so agents
    only move forward and forks converge. [choice] Sensor news first: a deeper branch made by
    agents that had not heard a report (e.g. they completed a step by tokens meanwhile) must
    not override the branch that replanned on the report; the work counted on the losing
    branch is re-established by the winner's own counts, fresh reports and observations.
    """
    if candidate.sensed_at != current.sensed_at:
        return candidate.sensed_at > current.sensed_at
    if candidate.depth != current.depth:
        return candidate.depth > current.depth
    return candidate.id < current.id
