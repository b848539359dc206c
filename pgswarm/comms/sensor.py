"""Reports of an external sensor (not a swarm member) that reach agents near it, and the same
kind of report made from a robot's own view of a row.

The adaptability experiment of the paper places a sensor near the drop-off that counts the bricks
of each colour in each target area. The world (or the hardware) produces a
:class:`SensorReading`; the runner hands it to the agents in range through
``Agent.sense_external``. Only the executive interprets it (through M_pred).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

__all__ = ["SensorReading"]


@dataclass(frozen=True)
class SensorReading:
    """Brick counts observed at one instant.

    time: the tick at which the counts were observed [ticks]; counts: (area name, world colour)
    -> number of bricks of that colour in the area. An area that appears in no key was not
    observed; an observed area's colours that appear in no key count 0. by_robot: the counts
    are a swarm robot's own whole view of the area (collect()'s row watch; M_pred tells it
    apart with ``viewed(area)``), not the external sensor's report.
    """

    time: int
    counts: Mapping[tuple[str, str], int]
    by_robot: bool = False

    def areas(self) -> frozenset[str]:
        """The areas this reading observed."""
        return frozenset(area for area, _ in self.counts)
