"""Shared types below every layer: status, the Skills protocol and its sightings, skill events
and deliveries. Behaviours, skills, worlds and the runner all import from here; this package
imports nothing of theirs."""

from pgswarm.core.events import (
    DELIVERY_KINDS,
    SKILL_EVENT_KINDS,
    Delivery,
    SkillEvent,
    SkillEventKind,
    delivery_of,
)
from pgswarm.core.skills import FIELD, SLOT_FREE, SLOT_OCCUPIED, SLOT_UNSEEN, Sighting, Skills
from pgswarm.core.status import Status

__all__ = [
    "DELIVERY_KINDS",
    "FIELD",
    "SKILL_EVENT_KINDS",
    "SLOT_FREE",
    "SLOT_OCCUPIED",
    "SLOT_UNSEEN",
    "Delivery",
    "Sighting",
    "SkillEvent",
    "SkillEventKind",
    "Skills",
    "Status",
    "delivery_of",
]
