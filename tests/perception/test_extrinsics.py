"""Camera extrinsics of the LoCoBot's pan/tilt tower against the reference facts."""

from __future__ import annotations

import numpy as np
import pytest

from pgswarm.perception.extrinsics import camera_in_robot, robot_pose_from_camera


def test_camera_height_and_axes_at_zero_pan_tilt() -> None:
    r, p = camera_in_robot(0.0, 0.0)
    # Reference: camera ~0.50 m above the floor (derived from the URDF chain).
    assert p[2] == pytest.approx(0.0102 + 0.08823 + 0.38425 + 0.019, abs=1e-9)
    assert 0.49 < p[2] < 0.51
    assert np.allclose(r[:, 2], [1, 0, 0])  # optical z looks forward
    assert np.allclose(r[:, 0], [0, -1, 0])  # optical x points to the robot's right
    assert np.allclose(r @ r.T, np.eye(3)) and np.linalg.det(r) == pytest.approx(1.0)


def test_positive_tilt_looks_down_and_pan_turns_left() -> None:
    r, _ = camera_in_robot(0.0, 0.5)
    assert r[2, 2] < 0  # optical axis points below the horizon
    r, _ = camera_in_robot(0.5, 0.0)
    assert r[1, 2] > 0  # optical axis turned toward +y (left)


def test_robot_pose_round_trip() -> None:
    rng = np.random.default_rng(3)
    for _ in range(20):
        x, y, yaw = rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-np.pi, np.pi)
        pan, tilt = rng.uniform(-1.5, 1.5), rng.uniform(-0.5, 1.2)
        c, s = np.cos(yaw), np.sin(yaw)
        r_wr = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
        r_rc, p_rc = camera_in_robot(pan, tilt)
        r_wc, p_wc = r_wr @ r_rc, np.array([x, y, 0.0]) + r_wr @ p_rc
        est = robot_pose_from_camera(r_wc, p_wc, pan, tilt)
        assert np.allclose(est, [x, y, yaw], atol=1e-9)
