"""The skills a robot offers to behaviours: the seam between behaviours and a world.

A behaviour (collect(), ...) is a state machine over these skills; the flat 2D world
(:class:`pgswarm.flat.FlatRobot`) and the MuJoCo twin implement the same :class:`Skills`
protocol, so behaviours are written once. The skills are what a LoCoBot PX100 can really do
and know:

- its own pose *estimate* (:meth:`Skills.pose`),
- drive toward a point with local obstacle avoidance, one control period at a time
  (:meth:`Skills.drive_to`), or wander within a region (:meth:`Skills.wander`),
- the bricks its camera sees now, within a sensing range and field of view
  (:meth:`Skills.visible_bricks`),
- pick up a brick within reach of the arm (:meth:`Skills.pick`, several ticks, may fail),
  what it holds (:meth:`Skills.holding`), place the held brick into a slot of an area
  (:meth:`Skills.place`) or put it down on the floor (:meth:`Skills.put_down`),
- where a named region of the layout is (:meth:`Skills.region`, the map it was given) and which
  slots of an area it can see as occupied or free right now (:meth:`Skills.slot_states`), and how
  many bricks of each colour a whole row it sees holds (:meth:`Skills.row_view`).

A world exposes no global state through this protocol: no other robot's pose, no brick it
cannot see. Multi-tick skills (pick, place, put_down) are called once per tick with the same
arguments until they return SUCCESS or FAILURE. Motion skills only record an intent; the world
applies the intents of all robots together in its next step. What the skills did (a brick
picked, placed, put down, dropped) is appended to :attr:`Skills.events` as typed
:class:`pgswarm.core.events.SkillEvent` values, which worlds count and runners read.
"""

from __future__ import annotations

from typing import NamedTuple, Protocol

import numpy as np

from pgswarm.core.events import SkillEvent
from pgswarm.core.status import Status
from pgswarm.scenario import Region

__all__ = ["FIELD", "SLOT_FREE", "SLOT_OCCUPIED", "SLOT_UNSEEN", "Sighting", "Skills"]

FIELD = "field"
"""Name of the field region (where loose bricks lie) in every layout."""

SLOT_FREE = 0
"""slot_states value: the robot sees the slot and it is empty."""
SLOT_OCCUPIED = 1
"""slot_states value: the robot sees a brick in the slot."""
SLOT_UNSEEN = -1
"""slot_states value: the slot is out of the robot's view right now."""


class Sighting(NamedTuple):
    """One brick seen by the robot's camera in the current tick.

    handle: an opaque detection id, valid for :meth:`Skills.pick` while the brick stays in view
    (the flat world uses its brick index); colour: one of pgswarm.scenario.BRICK_COLORS;
    x, y: position estimate in the world frame [m]; distance: from the robot's centre [m];
    area: name of the area whose slot holds the brick, or None for a brick on the floor;
    seated: False for a brick the robot attributes to ``area`` that does not lie well inside
    it (pushed into the gap between rows, or out in front of its row): a misplaced brick that
    the robot filling that area tidies (see pgswarm.behaviors.collect). Always True for a brick
    on the floor, and in the flat world, whose bricks are in slots or on the floor.
    """

    handle: int
    colour: str
    x: float
    y: float
    distance: float
    area: str | None
    seated: bool = True


class Skills(Protocol):
    """What one robot can do and know, one control period at a time."""

    @property
    def events(self) -> list[SkillEvent]:
        """Append-only: the robot's skill events, oldest first (readers keep their own
        cursor)."""
        ...

    @property
    def reach(self) -> float:
        """Arm reach from the robot's centre [m]: pick and place targets must lie within it."""
        ...

    @property
    def dt(self) -> float:
        """Control period [s]: the time between two calls of a behaviour's tick."""
        ...

    @property
    def sighting_lifetime(self) -> float | None:
        """How long [s] a sighting of a row's slot stays good enough to count the row full, or
        None: forever (a world where bricks in rows move only by the robots' counted actions).
        In physics, bricks are pushed off rows and other robots tidy them away unseen."""
        ...

    def pose(self) -> tuple[float, float, float]:
        """The robot's own pose estimate (x [m], y [m], heading [rad])."""
        ...

    def drive_to(self, x: float, y: float, tolerance: float) -> Status:
        """Drive one tick toward (x, y) [m] with local avoidance.

        Returns SUCCESS (and stops) when the robot's centre is within tolerance [m] of the
        point, else RUNNING. The robot may not get there (walls, crowding): callers time out.
        """
        ...

    def wander(self, region: str) -> None:
        """Wander one tick inside the named region (random waypoints, local avoidance)."""
        ...

    def halt(self) -> None:
        """Stop the base this tick (zero velocity)."""
        ...

    def visible_bricks(self, colour: str | None = None) -> list[Sighting]:
        """Bricks seen now (within sensing range and field of view), nearest first.

        colour: only bricks of this colour (the detector's class filter); None for all.
        Bricks held by a robot are not reported.
        """
        ...

    def pick(self, handle: int) -> Status:
        """Grasp the seen brick ``handle``: RUNNING while the arm works, then SUCCESS/FAILURE.

        Fails at once when the hand is full, the brick is out of reach or already being taken.
        """
        ...

    def holding(self) -> str | None:
        """Colour of the brick in the gripper, or None."""
        ...

    def place(self, area: str, slot: int) -> Status:
        """Place the held brick into slot ``slot`` of ``area``: RUNNING, then SUCCESS/FAILURE.

        Fails when nothing is held, the slot is out of reach or occupied.
        """
        ...

    def put_down(self) -> Status:
        """Put the held brick on the floor in front of the robot: RUNNING, then SUCCESS/FAILURE."""
        ...

    def region(self, name: str) -> Region:
        """The named region of the layout ('field' or an area name), from the robot's map.

        Raises:
            ConfigError: unknown region name (the message lists the names).
        """
        ...

    def areas(self) -> tuple[str, ...]:
        """Names of the map's areas, in the layout's order."""
        ...

    def slots(self, area: str) -> np.ndarray:
        """(capacity, 2) slot centres of an area [m], from the robot's map."""
        ...

    def slot_states(self, area: str, colour: str | None = None) -> np.ndarray:
        """(capacity,) int8 per slot as seen now: SLOT_FREE, SLOT_OCCUPIED or SLOT_UNSEEN.

        colour: only a brick of this colour makes a slot occupied (a slot holding another
        colour is then free); None: any brick does."""
        ...

    @property
    def counts_rows(self) -> bool:
        """Whether :meth:`row_view` can ever count a row (False: the world's rows change only
        by the robots' counted actions, and it always returns None)."""
        ...

    def row_view(self, area: str) -> dict[str, int] | None:
        """Bricks of each colour seen lying seated in ``area`` now, {colour: n}, when the
        robot sees the whole row well enough to count it (every slot in view, near enough,
        no neighbour in the line of sight); else None. A world whose rows change only by the
        robots' counted actions (the flat world) returns None: there is nothing to count
        that the tokens do not already know."""
        ...
