"""The contract between the executive and behaviours.

The executive's Execute(behaviour, parameters, criteria) is incremental: each agent tick calls
:meth:`Behavior.tick` once, which advances the behaviour by one control period and never blocks.
A tick that returns :attr:`Status.SUCCESS` reports one success event (for collect(): one brick
delivered); the executive turns it into a success token. A behaviour keeps working across
successes until the executive stops calling it (its action is complete or the agent switched).

Optional: a behaviour may also offer ``observed() -> int``, the successes that its robot's own
sensing shows reached (collect(): the destination's slot count once every slot was seen
occupied; 0: nothing established). The executive turns a value above its count into an
observation token (see pgswarm/executive/README.md).

Optional: ``removed() -> list[tuple[str, str]]``, the (area, colour) of every brick the robot
took out of a row since the last call, other than the bricks its own action is there to take
out (its source area's item). The executive turns each into a removal token of the action that
fills that row with that colour, so that the swarm's counts follow the world down as well as up.

Optional: ``short() -> list[tuple[str, dict[str, int]]]``, (area, {colour: bricks seen}) of rows
the robot's own whole views show (collect(): rows behind its destination seen short for a while;
inspect_rows: every row, steady, in the last look before the agent is done). The executive takes
such a view as a sensor report of that row when it changes the state, so a row knocked short
after it was finished is refilled (pgswarm/executive/README.md).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Protocol

from pgswarm.core.status import Status

__all__ = ["Behavior", "BehaviorFactory", "Status"]


class Behavior(Protocol):
    """One running behaviour of one robot."""

    name: str

    def tick(self) -> Status:
        """Advance by one control period; SUCCESS reports one success event."""
        ...

    def stop(self) -> None:
        """The executive no longer runs this behaviour: leave the robot in a safe state."""
        ...


BehaviorFactory = Callable[[str, Mapping[str, str]], Behavior]
"""Makes a behaviour bound to one robot's skills: ``factory(name, parameters)``."""
