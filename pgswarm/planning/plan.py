"""Parallel plans: a sequence of steps, each a set of pairwise non-mutex ground actions.

The actions of a step may run in any order or at the same time (the swarm splits into one group
per action). Steps keep their actions in the canonical sorted order, so two robots that plan
the same problem hold identical plans.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass, field
from typing import Any

from pgswarm.planning.atoms import Action, parse_action
from pgswarm.planning.errors import PddlError

__all__ = ["ParallelPlan", "Step"]


@dataclass(frozen=True)
class Step:
    """One plan step: its actions, sorted by (name, args)."""

    actions: tuple[Action, ...]

    def __post_init__(self) -> None:
        ordered = tuple(sorted(set(self.actions)))
        if ordered != self.actions:
            object.__setattr__(self, "actions", ordered)

    def __len__(self) -> int:
        return len(self.actions)

    def __iter__(self) -> Iterator[Action]:
        return iter(self.actions)

    def __str__(self) -> str:
        return "  ".join(str(a) for a in self.actions)


@dataclass(frozen=True)
class ParallelPlan:
    """A parallel plan. ``info`` holds planner facts (not compared): planner, levels, time_s.

    len(plan) is the number of steps; iterating yields the steps.
    """

    steps: tuple[Step, ...]
    info: Mapping[str, Any] = field(default_factory=dict, compare=False, repr=False)

    @classmethod
    def of(cls, steps: Iterable[Iterable[Action]], **info: Any) -> ParallelPlan:
        """Build a plan from nested iterables of actions."""
        return cls(tuple(Step(tuple(s)) for s in steps), dict(info))

    def __len__(self) -> int:
        return len(self.steps)

    def __iter__(self) -> Iterator[Step]:
        return iter(self.steps)

    def __getitem__(self, index: int) -> Step:
        return self.steps[index]

    def actions(self) -> list[Action]:
        """Every action of the plan, step by step."""
        return [a for step in self.steps for a in step.actions]

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict: ``{"steps": [["(fill-area1 red-brick)"], ...], "length": 4, ...}``."""
        out: dict[str, Any] = {
            "steps": [[str(a) for a in step.actions] for step in self.steps],
            "length": len(self.steps),
            "actions": sum(len(step) for step in self.steps),
            "max_parallel": max((len(step) for step in self.steps), default=0),
        }
        for key in sorted(self.info):
            out.setdefault(key, self.info[key])
        return out

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> ParallelPlan:
        """Inverse of :meth:`to_json` (the extra fields go to ``info``). Raises PddlError."""
        steps = data.get("steps")
        if not isinstance(steps, list) or not all(isinstance(s, list) for s in steps):
            raise PddlError("plan JSON needs 'steps': a list of lists of action strings")
        info = {k: v for k, v in data.items() if k not in ("steps", "length", "actions")}
        return cls.of(([parse_action(str(a)) for a in s] for s in steps), **info)

    def format(self) -> str:
        """One line per step, parallel actions side by side: ``1: (a x)  (b y)``."""
        width = len(str(len(self.steps)))
        return "\n".join(f"{i + 1:>{width}}: {step}" for i, step in enumerate(self.steps))

    def __str__(self) -> str:
        return self.format()
