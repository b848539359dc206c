"""The World contract: what the runner and its events need of any world.

A world holds robots (each offering the :class:`pgswarm.core.skills.Skills` protocol to its
behaviours), bricks and the layout's areas, and advances by one tick of ``dt`` seconds per
:meth:`World.step`. The flat 2D world (:class:`pgswarm.flat.FlatWorld`), the MuJoCo twin
(:class:`pgswarm.sim.twin_world.TwinWorld`) and the hardware backend implement it with these
signatures; the runner asks nothing else of a world and never which kind it has.

Ground truth (:meth:`World.positions`, :meth:`World.area_counts`) is for the run's bookkeeping,
its external sensor and its statistics: it never reaches a behaviour except through the
external sensor's reports, as in the paper. The hardware backend
(:class:`pgswarm.hardware.dds_world.DdsWorld`) has no ground truth: its positions are the robots'
own estimates and its area counts the external sensor's readings over DDS (none without one).
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

from pgswarm.core.events import Delivery
from pgswarm.core.skills import Skills
from pgswarm.scenario import Layout

__all__ = ["World"]


@runtime_checkable
class World(Protocol):
    """A world of robots and bricks that a run ticks."""

    layout: Layout
    """The scenario layout the world was built from."""

    deliveries: list[Delivery]
    """Append-only: every delivery the robots' skill events ended (see
    :func:`pgswarm.core.events.delivery_of`), oldest first."""

    @property
    def dt(self) -> float:
        """One tick [s]."""
        ...

    @property
    def fidelity(self) -> str:
        """What the world simulates, for result files: 'flat', or the twin's levels."""
        ...

    @property
    def can_add_robots(self) -> bool:
        """Whether :meth:`add_robot` may be called during a run."""
        ...

    @property
    def robot_ids(self) -> list[str]:
        """Ids of the robots in the run, in the order they joined."""
        ...

    def add_robot(self) -> str:
        """Bring a new robot into the run (a late joiner); returns its id.

        Raises:
            PgswarmError: the world cannot add robots now (see :attr:`can_add_robots`).
        """
        ...

    def remove_robot(self, robot_id: str) -> None:
        """Take a robot out of the run (halted; a brick it held goes back to the field).

        Raises:
            PgswarmError: unknown robot.
        """
        ...

    def robot(self, robot_id: str) -> Skills:
        """The skills of a robot in the run.

        Raises:
            PgswarmError: unknown robot (the message lists the robots).
        """
        ...

    def positions(self) -> dict[str, tuple[float, float]]:
        """True positions of the robots in the run, by id [m] (radio range, drawing)."""
        ...

    def agents_near(self, xy: tuple[float, float], range_m: float) -> list[str]:
        """Ids of the robots within ``range_m`` [m] of ``xy`` [m] (the external sensor)."""
        ...

    def area_counts(self) -> dict[tuple[str, str], int]:
        """Ground truth: bricks of each colour in each area, ``{(area, colour): n}``."""
        ...

    def remove_from_areas(self, colour: str, areas: tuple[str, ...] | None = None) -> int:
        """Take every ``colour`` brick out of the areas (all, or ``areas``) into the field (the
        adaptability experiment's disturbance, an operator's act). Returns the bricks moved."""
        ...

    def step(self) -> None:
        """Apply every robot's commands and advance the world by one tick of :attr:`dt`."""
        ...
