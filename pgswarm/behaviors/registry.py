"""The one behaviour registry: what M_act may name, and how each behaviour is built.

Each entry holds a :class:`BehaviorSpec` (parameter names, and which of them name places: an area
or the field), which the executive's mapping validation reads, and a builder, which
``make_factory(skills, seed)`` uses: the :data:`pgswarm.behaviors.base.BehaviorFactory` that the
executive calls as ``factory(name, params)`` builds the named behaviour bound to that robot's
skills and its own seeded Generator. Worlds or experiments add behaviours with
:func:`register_behavior`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass

import numpy as np

from pgswarm.behaviors.base import Behavior, BehaviorFactory
from pgswarm.behaviors.collect import Collect
from pgswarm.behaviors.inspect_rows import InspectRows
from pgswarm.core.skills import Skills
from pgswarm.errors import ConfigError, choices

__all__ = [
    "BehaviorBuilder",
    "BehaviorSpec",
    "behavior_names",
    "behavior_specs",
    "make_factory",
    "register_behavior",
]

BehaviorBuilder = Callable[[Skills, Mapping[str, str], np.random.Generator], Behavior]
"""Builds a behaviour: ``builder(skills, params, rng)``."""


@dataclass(frozen=True)
class BehaviorSpec:
    """A behaviour the mappings may name.

    params: its parameter names (all required); places: those that name an area or ``field``.
    """

    name: str
    params: tuple[str, ...]
    places: tuple[str, ...] = ()


_SPECS: dict[str, BehaviorSpec] = {}
_BUILDERS: dict[str, BehaviorBuilder] = {}


def register_behavior(
    name: str, builder: BehaviorBuilder, params: Iterable[str], places: Iterable[str] = ()
) -> None:
    """Add (or replace) a behaviour: its builder, parameter names and place parameters."""
    spec = BehaviorSpec(name, tuple(params), tuple(places))
    unknown = set(spec.places) - set(spec.params)
    if unknown:
        raise ConfigError(f"behaviour '{name}': places {sorted(unknown)} are not parameters")
    _SPECS[name] = spec
    _BUILDERS[name] = builder


def behavior_names() -> tuple[str, ...]:
    """Names of the registered behaviours, sorted."""
    return tuple(sorted(_BUILDERS))


def behavior_specs() -> dict[str, BehaviorSpec]:
    """The registered behaviours' specs, by name."""
    return dict(_SPECS)


register_behavior(
    "collect", Collect.from_params, ("item", "source", "destination"), ("source", "destination")
)
register_behavior("inspect_rows", InspectRows.from_params, ())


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
