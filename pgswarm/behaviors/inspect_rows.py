"""inspect_rows: a last look at the rows before a robot believes the goal reached.

Not one of the paper's behaviours: the executive runs it (a [choice], pgswarm/executive/README.md)
when its state says the goal holds and the robot's skills can count rows
(``Skills.counts_rows``; the flat world's cannot, and there it succeeds at once). The robot
halts where it stands (the one that laid the last brick has just backed off from the rows)
and looks once every ``LOOK_EVERY`` seconds. A row seen whole (``Skills.row_view``: in view,
near enough, no neighbour in the line of sight) the same way ``VIEWS`` times over at least
``STEADY_TIME`` is reported by :meth:`InspectRows.short` with that view, once; the executive
takes it as a sensor report of that row when it contradicts the state (as collect()'s row
watch: a row short of its colour, or empty, makes the swarm replan and refill it) and drops it
otherwise. The behaviour succeeds once every row was reported, or after ``PATIENCE``: the
world's own check still decides whether the run completed.

It does not drive. A version that drove the robots to viewpoints in front of the rows, round
each other, shoved bricks out of the front row in 2 of 3 two-robot runs (one brick a row): a
robot that is done moves no brick.

Why: the last row has no watcher. A brick knocked out of it (or placed just off it) while its
success tokens count it made runs end with the agents done and the world short of the goal
(measured in the twin: 2 of 16 runs, 3 and 4 robots).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from pgswarm.behaviors.row_watch import SHORT_TIME, SHORT_VIEWS
from pgswarm.core.skills import Skills
from pgswarm.core.status import Status
from pgswarm.errors import ConfigError

__all__ = ["InspectRows"]

VIEWS = SHORT_VIEWS
"""Whole views alike that make a row's view steady (as collect()'s row watch)..."""
STEADY_TIME = SHORT_TIME
"""... spanning at least this long [s] (twice the pose error's correlation time)."""
LOOK_EVERY = 1.0
"""Seconds between looks at the rows."""
PATIENCE = 20.0
"""Seconds after which the inspection ends (SUCCESS) whatever it saw."""


class InspectRows:
    """Look at every row once the goal seems reached (module doc).

    skills: the robot's skills.
    """

    name = "inspect_rows"

    def __init__(self, skills: Skills):
        self.skills = skills
        self.areas = skills.areas()
        dt = skills.dt
        self._look = max(1, round(LOOK_EVERY / dt))
        self._patience = max(1, round(PATIENCE / dt))
        self._steady = max(1, round(STEADY_TIME / dt))
        # area -> (clock tick of the streak's first view, views in it, the view)
        self._streak: dict[str, tuple[int, int, dict[str, int]]] = {}
        self._reported: set[str] = set()
        self._found: list[tuple[str, dict[str, int]]] = []
        self._clock = 0

    def tick(self) -> Status:
        """One control period; SUCCESS once every row was reported (or patience ran out)."""
        self._clock += 1
        if not self.skills.counts_rows or not self.areas:
            return Status.SUCCESS
        self.skills.halt()
        if self._clock % self._look == 0:
            self._view_rows()
        if self._reported >= set(self.areas) or self._clock >= self._patience:
            return Status.SUCCESS
        return Status.RUNNING

    def short(self) -> list[tuple[str, dict[str, int]]]:
        """(area, {colour: bricks seen}) of each row whose view became steady since the last
        call (module doc)."""
        out, self._found = self._found, []
        return out

    def stop(self) -> None:
        """Halt."""
        self.skills.halt()

    @classmethod
    def from_params(
        cls, skills: Skills, params: Mapping[str, str], rng: np.random.Generator
    ) -> InspectRows:
        """Build for the registry (no parameters: it looks at every area; no random draws)."""
        if params:
            bad = sorted(params)[0]
            raise ConfigError(f"inspect_rows: parameter '{bad}' unknown; it takes none", key=bad)
        return cls(skills)

    def _view_rows(self) -> None:
        """Extend each unreported row's streak of alike whole views; report steady ones."""
        for area in self.areas:
            if area in self._reported:
                continue
            view = self.skills.row_view(area)
            if view is None:
                continue  # not whole: neither counts nor breaks the streak
            view = {c: n for c, n in view.items() if n}
            first, views, last = self._streak.get(area, (self._clock, 0, view))
            if last != view:
                first, views = self._clock, 0
            self._streak[area] = (first, views + 1, view)
            if views + 1 >= VIEWS and self._clock - first >= self._steady:
                self._reported.add(area)
                self._found.append((area, view))
