"""Behaviours: state machines over a robot's skills, shared by the flat world and the twin."""

from pgswarm.behaviors.base import Behavior, BehaviorFactory, Status
from pgswarm.behaviors.collect import Collect, Phase
from pgswarm.behaviors.registry import (
    BehaviorBuilder,
    BehaviorSpec,
    behavior_names,
    behavior_specs,
    make_factory,
    register_behavior,
)
from pgswarm.core.skills import (
    FIELD,
    SLOT_FREE,
    SLOT_OCCUPIED,
    SLOT_UNSEEN,
    Sighting,
    Skills,
)

__all__ = [
    "FIELD",
    "SLOT_FREE",
    "SLOT_OCCUPIED",
    "SLOT_UNSEEN",
    "Behavior",
    "BehaviorBuilder",
    "BehaviorFactory",
    "BehaviorSpec",
    "Collect",
    "Phase",
    "Sighting",
    "Skills",
    "Status",
    "behavior_names",
    "behavior_specs",
    "make_factory",
    "register_behavior",
]
