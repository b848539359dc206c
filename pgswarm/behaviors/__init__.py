"""Behaviours: state machines over a robot's skills, shared by the flat world and the twin."""

from pgswarm.behaviors.base import Behavior, BehaviorFactory, Status

__all__ = ["Behavior", "BehaviorFactory", "Status"]
