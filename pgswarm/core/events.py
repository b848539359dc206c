"""What skills report happened, as typed values: :class:`SkillEvent`, and :class:`Delivery`.

A skill implementation (the flat world's robots, :class:`pgswarm.skills.RobotSkills` on any
robot) appends a :class:`SkillEvent` whenever a pick, place or put-down ends, a held brick is
lost, or a robot notices a brick where it should not be. Worlds turn the events into their
:class:`Delivery` records with :func:`delivery_of`, so every world counts deliveries the same
way, and the runner reads bricks taken out of rows from the same events.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, get_args

__all__ = [
    "DELIVERY_KINDS",
    "SKILL_EVENT_KINDS",
    "Delivery",
    "SkillEvent",
    "SkillEventKind",
    "delivery_of",
]

SkillEventKind = Literal[
    "picked",
    "pick_failed",
    "placed",
    "place_failed",
    "slipped_into_row",
    "missed_row",
    "put_down",
    "put_down_failed",
    "release_failed",
    "dropped",
    "tipped",
    "tip_failed",
]
"""What a skill event says happened.

picked: a brick is in the gripper (``area`` says which row it came from, None for the floor);
placed: the held brick is in ``area`` (at ``slot``, or beside it after slipped_into_row);
put_down: the held brick is on the floor; dropped: a held brick fell out of the gripper;
tipped: a brick on its side was pushed over onto its flat face before a pick (tip_failed: it
was not);
the ``*_failed`` kinds, missed_row and slipped_into_row explain an outcome (``detail``).
"""

SKILL_EVENT_KINDS: tuple[str, ...] = get_args(SkillEventKind)
DELIVERY_KINDS: tuple[str, ...] = ("placed", "put_down")
"""Event kinds that end a delivery (into an area, or onto the field's floor)."""


@dataclass(frozen=True)
class SkillEvent:
    """One thing a robot's skills did or noticed.

    time: simulated time [s]; kind: see :data:`SkillEventKind`; colour: the brick's colour (one
    of pgswarm.scenario.BRICK_COLORS) or None when unknown; area: the area (or 'field') the
    event is about, None when none; slot: the slot index in ``area``, or None; brick: the
    brick's handle in the robot's brick source, or None; detail: words for people (not parsed).
    """

    time: float
    kind: SkillEventKind
    colour: str | None = None
    area: str | None = None
    slot: int | None = None
    brick: int | None = None
    detail: str = ""


@dataclass(frozen=True)
class Delivery:
    """A brick put into a slot (area is its name) or onto the floor (area is 'field').

    tick: the world tick at which the world saw it; agent: the robot's id; colour: the brick's.
    """

    tick: int
    agent: str
    colour: str
    area: str


def delivery_of(event: SkillEvent, robot_id: str, tick: int) -> Delivery | None:
    """The delivery a skill event ends, or None (the one rule every world uses).

    A ``placed`` event delivers into its area; ``put_down`` onto the field ('field').
    """
    if event.kind not in DELIVERY_KINDS:
        return None
    area = event.area if event.kind == "placed" and event.area is not None else "field"
    return Delivery(tick, robot_id, event.colour or "?", area)
