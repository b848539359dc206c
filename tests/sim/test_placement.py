"""Seeded initial placement: inside the field, never overlapping, reproducible by seed."""

from __future__ import annotations

import numpy as np
import pytest

from pgswarm.errors import ConfigError
from pgswarm.scenario import Region
from pgswarm.sim.placement import place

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
