"""What one robot knows of its neighbours: their broadcast pose estimates, with age.

On a real robot the table is fed by the neighbours' radio broadcasts of their own pose
estimates (not ground truth); in the twin, :class:`pgswarm.sim.twin_world.TwinWorld` feeds it
the same way, from each robot's :meth:`RobotSkills.pose` within radio range. Stale entries
(older than ``max_age``) are ignored: a robot that stopped broadcasting is forgotten.
"""

from __future__ import annotations

__all__ = ["NeighbourTable"]


class NeighbourTable:
    """Latest broadcast position of each neighbour.

    Args:
        max_age: entries older than this are ignored [s].
    """

    def __init__(self, max_age: float = 1.0):
        self.max_age = max_age
        self._entries: dict[str, tuple[float, float, float]] = {}

    def update(self, name: str, x: float, y: float, stamp: float) -> None:
        """Record a broadcast of ``name`` at (x, y) [m], sent at time stamp [s]."""
        self._entries[name] = (float(x), float(y), float(stamp))

    def forget(self, name: str) -> None:
        """Drop a neighbour (it left the swarm)."""
        self._entries.pop(name, None)

    def positions(self, now: float) -> list[tuple[float, float]]:
        """(x, y) [m] of the neighbours heard within ``max_age`` of ``now`` [s], in name order."""
        return [(x, y) for _, (x, y, t) in sorted(self._entries.items()) if now - t <= self.max_age]

    def __len__(self) -> int:
        return len(self._entries)
