"""Seeded initial placement: inside the field, never overlapping, reproducible by seed."""

from __future__ import annotations

import numpy as np
import pytest

from pgswarm.errors import ConfigError
from pgswarm.scenario import Region
from pgswarm.sim.placement import garage, place

FIELD = Region((0.0, -0.35), (2.0, 1.0))
BRICKS = {"red": 4, "yellow": 4, "green": 4, "white": 4}


def _discs(p, robot_r: float, brick_r: float) -> tuple[np.ndarray, np.ndarray]:
    xy = np.concatenate([p.robots[:, :2], np.array([b[:2] for b in p.bricks.values()])])
    radii = np.array([robot_r] * len(p.robots) + [brick_r] * len(p.bricks))
    return xy, radii


@pytest.mark.parametrize("seed", [0, 1, 2, 12345])
def test_no_overlap_and_inside_the_field(seed: int) -> None:
    p = place(FIELD, 4, BRICKS, seed, robot_radius=0.2, brick_radius=0.036, clearance=0.03)
    assert p.robots.shape == (4, 3) and len(p.bricks) == 16
    assert list(p.bricks)[:5] == ["red_0", "red_1", "red_2", "red_3", "yellow_0"]
    xy, radii = _discs(p, 0.2, 0.036)
    gaps = np.hypot(*(xy[:, None] - xy[None]).transpose(2, 0, 1)) - radii[:, None] - radii[None]
    np.fill_diagonal(gaps, np.inf)
    assert gaps.min() >= 0.03 - 1e-9
    assert np.all(xy - radii[:, None] >= FIELD.low - 1e-9)
    assert np.all(xy + radii[:, None] <= FIELD.high + 1e-9)
    yaws = np.concatenate([p.robots[:, 2], [b[2] for b in p.bricks.values()]])
    assert np.all((yaws >= -np.pi) & (yaws < np.pi)) and np.ptp(yaws) > 1.0


def test_seed_reproduces_and_differs() -> None:
    a = place(FIELD, 3, BRICKS, 7, 0.2, 0.036)
    b = place(FIELD, 3, BRICKS, 7, 0.2, 0.036)
    c = place(FIELD, 3, BRICKS, 8, 0.2, 0.036)
    assert np.array_equal(a.robots, b.robots)
    assert all(np.array_equal(a.bricks[k], b.bricks[k]) for k in a.bricks)
    assert not np.allclose(a.robots, c.robots)


def test_crowded_field_is_a_clear_error() -> None:
    with pytest.raises(ConfigError, match="too crowded"):
        place(FIELD, 30, {}, 0, robot_radius=0.2, brick_radius=0.036)
    with pytest.raises(ConfigError, match="too small"):
        place(Region((0, 0), (0.3, 0.3)), 1, {}, 0, robot_radius=0.2, brick_radius=0.036)
    with pytest.raises(ConfigError, match=">= 0"):
        place(FIELD, -1, {}, 0, 0.2, 0.036)


def test_garage_slots_lane_and_gate_keep_robots_apart_outside_the_east_wall() -> None:
    g = garage((2.4, 2.0), 0.02, 5, 0.2, gate_y=0.4)
    assert g.outer_x == pytest.approx(1.22) and g.wall_x == pytest.approx(1.2)
    assert g.gate == pytest.approx((0.4, 0.56))
    assert np.all(g.slots[:, 0] - 0.2 >= g.lane_x + 0.2 + 0.1 - 1e-9)  # row clear of the lane
    assert g.lane_x - 0.2 >= g.outer_x + 0.07 - 1e-9  # lane clear of the wall
    ys = g.slots[:, 1]
    assert list(np.abs(ys - 0.4)) == sorted(np.abs(ys - 0.4))  # nearest the gate first
    assert np.min(np.diff(np.sort(ys))) == pytest.approx(2 * 0.2 + 0.12)
    assert np.all(g.slots[:, 2] == pytest.approx(np.pi))  # facing the arena
    assert g.mouth == pytest.approx((g.lane_x, 0.4))
    assert g.threshold[0] + 0.2 < g.wall_x  # inside
    with pytest.raises(ConfigError, match="at least 1 slot"):
        garage((2.4, 2.0), 0.02, 0, 0.2)
