"""inspect_rows: the last look at the rows (steady whole views reported once; no driving)."""

from __future__ import annotations

import pytest

from pgswarm.behaviors.inspect_rows import LOOK_EVERY, PATIENCE, STEADY_TIME, VIEWS, InspectRows
from pgswarm.behaviors.registry import make_factory
from pgswarm.core.status import Status
from pgswarm.errors import ConfigError


class _Eyes:
    """Skills enough for InspectRows: rows' whole views set by the test (None: not whole)."""

    def __init__(self, counts_rows: bool = True, dt: float = 0.05):
        self.counts_rows = counts_rows
        self.dt = dt
        self.views: dict[str, dict[str, int] | None] = {"area1": None, "area2": None}
        self.halts = 0
        self.asked = 0

    def areas(self) -> tuple[str, ...]:
        return tuple(self.views)

    def row_view(self, area: str) -> dict[str, int] | None:
        self.asked += 1
        view = self.views[area]
        return None if view is None else dict(view)

    def halt(self) -> None:
        self.halts += 1


def _run(b: InspectRows, seconds: float, dt: float) -> tuple[Status, list]:
    found, status = [], Status.RUNNING
    for _ in range(round(seconds / dt)):
        status = b.tick()
        found += b.short()
        if status is Status.SUCCESS:
            break
    return status, found


def test_a_world_that_cannot_count_rows_passes_at_once_and_looks_at_nothing() -> None:
    eyes = _Eyes(counts_rows=False)
    assert InspectRows(eyes).tick() is Status.SUCCESS and eyes.asked == 0  # type: ignore[arg-type]


def test_steady_whole_views_are_reported_once_each_then_success() -> None:
    """area1 full, area2 short by one: each reported once, with its view, only after VIEWS
    alike whole views spanning STEADY_TIME; the robot stays halted the whole time."""
    dt = 0.05
    eyes = _Eyes(dt=dt)
    eyes.views = {"area1": {"red": 4}, "area2": {"yellow": 3, "green": 0}}
    b = InspectRows(eyes)  # type: ignore[arg-type]
    status, found = _run(b, STEADY_TIME - 2 * LOOK_EVERY, dt)
    assert status is Status.RUNNING and found == []
    status, found = _run(b, 5 * LOOK_EVERY, dt)
    assert status is Status.SUCCESS
    assert sorted(found) == [("area1", {"red": 4}), ("area2", {"yellow": 3})]
    assert eyes.halts == b._clock
    assert VIEWS <= STEADY_TIME / LOOK_EVERY + 1


def test_a_view_that_changes_restarts_its_streak_and_a_view_not_whole_does_not() -> None:
    dt = 0.05
    eyes = _Eyes(dt=dt)
    eyes.views = {"area1": {"red": 4}, "area2": {"yellow": 3}}
    b = InspectRows(eyes)  # type: ignore[arg-type]
    _run(b, STEADY_TIME - 3 * LOOK_EVERY, dt)
    eyes.views["area2"] = {"yellow": 4}  # seen better: the streak starts again
    eyes.views["area1"] = None  # out of view: area1's streak goes on
    _, found = _run(b, 4 * LOOK_EVERY, dt)
    assert found == []
    eyes.views["area1"] = {"red": 4}
    _, found = _run(b, 2 * LOOK_EVERY, dt)
    assert found == [("area1", {"red": 4})]
    status, found = _run(b, STEADY_TIME, dt)
    assert status is Status.SUCCESS and found == [("area2", {"yellow": 4})]


def test_patience_ends_a_look_that_never_sees_the_rows_whole() -> None:
    dt = 0.2
    eyes = _Eyes(dt=dt)
    b = InspectRows(eyes)  # type: ignore[arg-type]
    status, found = _run(b, PATIENCE - 1.0, dt)
    assert status is Status.RUNNING
    status, found = _run(b, 2.0, dt)
    assert status is Status.SUCCESS and found == []


def test_the_registry_builds_it_without_parameters() -> None:
    factory = make_factory(_Eyes(), seed=0)  # type: ignore[arg-type]
    assert factory("inspect_rows", {}).name == "inspect_rows"
    with pytest.raises(ConfigError, match="inspect_rows: parameter 'area' unknown"):
        factory("inspect_rows", {"area": "area1"})
