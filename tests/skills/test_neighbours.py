"""NeighbourTable: latest broadcasts, stale entries ignored, forgetting."""

from __future__ import annotations

from pgswarm.skills.neighbours import NeighbourTable


def test_latest_broadcast_wins_and_stale_entries_are_ignored() -> None:
    table = NeighbourTable(max_age=1.0)
    table.update("r2", 1.0, 2.0, stamp=0.0)
    table.update("r1", 0.5, 0.5, stamp=0.0)
    table.update("r1", 0.6, 0.4, stamp=0.5)
    assert table.positions(now=0.9) == [(0.6, 0.4), (1.0, 2.0)]  # name order, newest r1
    assert table.positions(now=1.2) == [(0.6, 0.4)]  # r2 is 1.2 s old
    table.forget("r1")
    assert table.positions(now=1.2) == []
    assert len(table) == 1
