"""IK of the PX100 arm: reaches the workspace, agrees with FK, fails cleanly outside it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pgswarm.grasp.kinematics import ARM_BASE, ArmKinematics, IKError, top_down_rotation


@pytest.fixture(scope="module")
def kin() -> ArmKinematics:
    return ArmKinematics()


def _workspace() -> list[tuple[float, float, float]]:
    """Top-down targets: 11-19 cm from the waist axis at grasp height on the floor (12 mm),
    up to 20 cm higher up, bearings -60..55 deg."""
    points = []
    for r in (0.11, 0.14, 0.17, 0.19, 0.2):
        for bearing in np.radians([-60, -30, 0, 25, 55]):
            for z in (0.012, 0.05, 0.1):
                if r > 0.19 and z < 0.05:
                    continue  # beyond the arm's reach at floor level
                points.append(
                    (ARM_BASE[0] + r * math.cos(bearing), ARM_BASE[1] + r * math.sin(bearing), z)
                )
    return points


def test_ik_reaches_the_workspace_within_2_mm(kin: ArmKinematics) -> None:
    worst = 0.0
    for target in _workspace():
        result = kin.solve_top_down(target)
        assert result.converged, target
        position, rotation = kin.fk(result.q)
        error = float(np.linalg.norm(position - np.array(target)))
        worst = max(worst, error)
        assert error < 0.002, (target, error)
        # Approach axis (tool x) straight down, fingers opening across the radial line.
        assert rotation[:, 0] @ np.array([0.0, 0.0, -1.0]) > math.cos(math.radians(1.5))
        assert np.all(result.q >= kin.lower - 1e-6)
        assert np.all(result.q <= kin.upper + 1e-6)
    assert worst < kin.position_tolerance + 1e-9


def test_ik_converges_in_few_iterations(kin: ArmKinematics) -> None:
    iterations = [kin.solve_top_down(t).iterations for t in _workspace()]
    assert np.median(iterations) <= 8


def test_gripper_yaw_equals_waist_angle(kin: ArmKinematics) -> None:
    target = (0.2, 0.09, 0.03)
    q = kin.require_top_down(target)
    _, rotation = kin.fk(q)
    yaw = math.atan2(target[1] - ARM_BASE[1], target[0] - ARM_BASE[0])
    assert q[0] == pytest.approx(yaw, abs=1e-3)
    np.testing.assert_allclose(rotation, top_down_rotation(yaw), atol=0.02)


def test_jacobian_matches_finite_differences_of_fk(kin: ArmKinematics) -> None:
    rng = np.random.default_rng(3)
    eps = 1e-6
    for _ in range(5):
        q = rng.uniform(kin.lower * 0.8, kin.upper * 0.8)
        jac = kin.jacobian(q)
        p0, r0 = kin.fk(q)
        for j in range(4):
            dq = np.zeros(4)
            dq[j] = eps
            p1, r1 = kin.fk(q + dq)
            np.testing.assert_allclose((p1 - p0) / eps, jac[:3, j], atol=1e-5)
            # Angular velocity from the rotation difference: (R1 R0^T - I) ~ [w]x * eps.
            skew = (r1 @ r0.T - np.eye(3)) / eps
            omega = np.array([skew[2, 1], skew[0, 2], skew[1, 0]])
            np.testing.assert_allclose(omega, jac[3:, j], atol=1e-5)


def test_unreachable_target_is_reported(kin: ArmKinematics) -> None:
    result = kin.solve_top_down((0.6, 0.0, 0.02))
    assert not result.converged
    assert result.position_error > 0.1
    with pytest.raises(IKError, match="no top-down IK solution"):
        kin.require_top_down((0.6, 0.0, 0.02))


def test_nan_target_rejected(kin: ArmKinematics) -> None:
    with pytest.raises(IKError, match="finite"):
        kin.solve_top_down((math.nan, 0.0, 0.1))
