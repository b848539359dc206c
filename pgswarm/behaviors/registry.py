"""The behaviour registry: names the executive's M_act may use, and per-robot factories.

``make_factory(skills, seed)`` gives the :data:`pgswarm.behaviors.base.BehaviorFactory` that the
executive calls as ``factory(name, params)``; it builds the named behaviour bound to that robot's
skills and its own seeded Generator. Worlds or experiments can add behaviours with
:func:`register_behavior`.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import numpy as np

from pgswarm.behaviors.base import Behavior, BehaviorFactory
from pgswarm.behaviors.collect import Collect
from pgswarm.behaviors.skills import Skills
from pgswarm.errors import ConfigError, choices

__all__ = ["BehaviorBuilder", "behavior_names", "make_factory", "register_behavior"]

BehaviorBuilder = Callable[[Skills, Mapping[str, str], np.random.Generator], Behavior]
"""Builds a behaviour: ``builder(skills, params, rng)``."""

_BUILDERS: dict[str, BehaviorBuilder] = {"collect": Collect.from_params}


def register_behavior(name: str, builder: BehaviorBuilder) -> None:
    """Add (or replace) a behaviour under a name."""
    _BUILDERS[name] = builder


def behavior_names() -> tuple[str, ...]:
    """Names of the registered behaviours, sorted."""
    return tuple(sorted(_BUILDERS))


def make_factory(skills: Skills, seed: int) -> BehaviorFactory:
    """A factory bound to one robot's skills; every behaviour it builds shares one Generator.

    seed: seeds that robot's behaviour Generator (drop points, tie-breaks).
    The factory raises ConfigError for an unknown behaviour name (listing the names) or bad
    parameters.
    """
    rng = np.random.default_rng(seed)

    def factory(name: str, params: Mapping[str, str]) -> Behavior:
        builder = _BUILDERS.get(name)
        if builder is None:
            raise ConfigError(
                f"unknown behaviour '{name}'; behaviours: {choices(_BUILDERS)}", key="behavior"
            )
        return builder(skills, params, rng)

    return factory
