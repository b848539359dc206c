"""RowWatch: whole views of rows, counted until a row is seen short of a colour for a while.

Used by collect() (the rows behind its destination). Each :meth:`RowWatch.look` asks ``Skills.row_view`` for each watched row:
a whole view full of one colour ends that row's streaks of short views and marks it seen full;
otherwise each colour the row holds (fewer than its slots) adds to that colour's streak, and a
streak of ``SHORT_VIEWS`` views spanning ``SHORT_TIME`` reports the row with its latest view
(:meth:`RowWatch.found`). A view that is not whole (None) changes nothing.
"""

from __future__ import annotations

from collections.abc import Sequence

from pgswarm.core.skills import Skills
from pgswarm.scenario import BRICK_COLORS

__all__ = ["SHORT_TIME", "SHORT_VIEWS", "RowWatch"]

SHORT_VIEWS = 5
"""A row counts as short of a colour after this many whole views of it (``Skills.row_view``)
holding some bricks of that colour but fewer than its slots, none of the views between
showing it full..."""
SHORT_TIME = 10.0
"""... spanning at least this long [s]: twice the ~5 s over which the pose estimate's error
is correlated, so that one bad pose (the rows are 75 mm apart) does not make a full row look
short."""


class RowWatch:
    """Streaks of short whole views of ``areas`` (module doc).

    skills: the robot's skills; areas: the rows to watch; dt: the period of the caller's clock
    [s] (``look`` is given that clock's tick).
    """

    def __init__(self, skills: Skills, areas: Sequence[str], dt: float):
        self.skills = skills
        self.areas = tuple(areas)
        self._short_time = max(1, round(SHORT_TIME / dt))
        # (area, colour) -> (clock tick of the first view of the streak, views in it)
        self._streak: dict[tuple[str, str], tuple[int, int]] = {}
        self._found: list[tuple[str, dict[str, int]]] = []

    def look(self, clock: int) -> None:
        """Count what the robot sees of each watched row now; clock: the caller's tick."""
        for area in self.areas:
            view = self.skills.row_view(area)
            if view is None:
                continue
            size = len(self.skills.slots(area))
            if any(n >= size for n in view.values()):
                for colour in BRICK_COLORS:  # full of one colour: not short
                    self._streak.pop((area, colour), None)
                continue
            short = False
            for colour in BRICK_COLORS:
                key = (area, colour)
                if view.get(colour, 0) == 0:
                    continue  # a colour the row does not hold says nothing of it
                first, views = self._streak.get(key, (clock, 0))
                self._streak[key] = (first, views + 1)
                short |= views + 1 >= SHORT_VIEWS and clock - first >= self._short_time
            if short:
                self._found.append((area, dict(view)))

    def found(self) -> list[tuple[str, dict[str, int]]]:
        """(area, latest view) of the rows seen short since the last call."""
        out, self._found = self._found, []
        return out
