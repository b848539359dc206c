"""The run log of the executive: what each agent decided, tick by tick.

Kinds: ``plan`` (a plan adopted; detail: its steps as text, see :func:`plan_text`), ``replan``
(the evaluated state changed; detail: the new epoch and state), ``adopt`` (a newer epoch heard
from a neighbour), ``step`` (a plan step found complete), ``token`` (a success), ``switch``
(P_switchGroups moved the agent to another group), ``done`` (the goal holds), ``unsolvable``, ``observe`` (the agent's behaviour saw its action's
target reached and the agent made an observation token).

Agents format the detail only when a log is given and enabled, so a disabled log costs nothing.
"""

from __future__ import annotations

import json
from collections.abc import Iterator
from typing import NamedTuple

from pgswarm.planning import ParallelPlan

__all__ = ["EVENT_KINDS", "Event", "EventLog", "plan_text"]

EVENT_KINDS = (
    "plan",
    "replan",
    "adopt",
    "step",
    "token",
    "switch",
    "done",
    "unsolvable",
    "observe",
)


class Event(NamedTuple):
    """One logged event. tick: [ticks]; agent: id; kind: one of EVENT_KINDS; detail: text."""

    tick: int
    agent: str
    kind: str
    detail: str


def plan_text(plan: ParallelPlan) -> str:
    """A plan as one line: steps joined by ``' -> '``, parallel actions by ``' + '``.

    e.g. ``(empty-area2 yellow-brick) -> (fill-area1 red-brick) -> (fill-area2 yellow-brick)``.
    """
    return " -> ".join(" + ".join(str(a) for a in step.actions) for step in plan.steps)


class EventLog:
    """An append-only list of :class:`Event`. enabled: False turns recording off."""

    def __init__(self, enabled: bool = True) -> None:
        self.enabled = enabled
        self.events: list[Event] = []

    def record(self, tick: int, agent: str, kind: str, detail: str = "") -> None:
        """Append one event (no-op when disabled)."""
        if self.enabled:
            self.events.append(Event(tick, agent, kind, detail))

    def of_kind(self, kind: str) -> list[Event]:
        """The events of one kind, in order."""
        return [e for e in self.events if e.kind == kind]

    def __iter__(self) -> Iterator[Event]:
        return iter(self.events)

    def __len__(self) -> int:
        return len(self.events)

    def to_json(self) -> str:
        """The log as a JSON list of {tick, agent, kind, detail} objects."""
        return json.dumps([e._asdict() for e in self.events])
