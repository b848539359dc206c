"""Inverse kinematics of the PX100 arm with mink, on a kinematic MuJoCo model of the arm alone.

The model is the robot MJCF (``pgswarm/assets/models/locobot_px100/locobot_px100.xml``) with
every joint but the four arm joints removed (no free joint, wheels, fingers or camera tower), so its
configuration is exactly (waist, shoulder, elbow, wrist_angle) [rad]. Nothing here steps physics:
it is the arm's geometry, the same on the twin and on hardware.

Frames: the robot frame (x forward, y left, z up, origin at the floor contact centre, i.e.
``base_footprint``). The tool point is the site ``ee_gripper`` (between the finger tips); its x axis
is the approach axis and its y axis the axis along which the fingers open.

A 4-DOF arm cannot choose the gripper's yaw: pointing straight down, the fingers open along the
horizontal direction perpendicular to the line from the waist axis to the tool point, i.e. the
gripper yaw equals the waist angle. Top-down targets therefore constrain only the approach axis:
the orientation cost is [0, 1, 1] in the tool frame (roll about the approach axis free), which
converges in a few iterations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mink
import mujoco
import numpy as np

from pgswarm.errors import PgswarmError
from pgswarm.facts import ARM_BASE, ARM_JOINTS, ARM_LIMITS

__all__ = [
    "ARM_BASE",
    "TOOL_SITE",
    "ArmKinematics",
    "IKError",
    "IKResult",
    "top_down_rotation",
]

TOOL_SITE = "ee_gripper"
"""The site IK drives: between the finger tips [robot MJCF]."""


class IKError(PgswarmError):
    """A target the arm cannot reach (outside the workspace or the joint limits)."""


@dataclass(frozen=True)
class IKResult:
    """One IK solution.

    q: (4,) joint angles in ARM_JOINTS order [rad]; position_error: distance of the tool point to
    the target [m]; angle_error: angle between the approach axis and the target's [rad];
    iterations: solver iterations used; converged: both errors within tolerance.
    """

    q: np.ndarray
    position_error: float
    angle_error: float
    iterations: int
    converged: bool


def top_down_rotation(yaw: float) -> np.ndarray:
    """(3, 3) tool rotation pointing straight down (tool x = -z) with fingers opening along
    (-sin yaw, cos yaw, 0), in the robot frame."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[0.0, -s, c], [0.0, c, s], [-1.0, 0.0, 0.0]])


def _arm_model() -> mujoco.MjModel:
    from pgswarm.models import robot_spec

    spec = robot_spec()
    for item in list(spec.keys) + list(spec.sensors) + list(spec.actuators):
        spec.delete(item)
    for item in list(spec.equalities):
        spec.delete(item)
    for joint in list(spec.joints):
        if joint.name not in ARM_JOINTS:
            spec.delete(joint)
    model = spec.compile()
    names = tuple(model.joint(j).name for j in range(model.njnt))
    if names != ARM_JOINTS:  # pragma: no cover - a changed model file
        raise PgswarmError(f"arm model joints {names}, expected {ARM_JOINTS}")
    return model


class ArmKinematics:
    """Forward and inverse kinematics of the PX100 arm (kinematic model, no dynamics).

    Args:
        position_tolerance: IK convergence radius [m]; angle_tolerance: approach-axis tolerance
            [rad]; max_iterations: IK iterations before giving up; damping: Levenberg-Marquardt
            damping of the IK QP.
    """

    def __init__(
        self,
        position_tolerance: float = 5e-4,
        angle_tolerance: float = math.radians(1.0),
        max_iterations: int = 60,
        damping: float = 1e-3,
    ):
        self.model = _arm_model()
        self.data = mujoco.MjData(self.model)
        self.configuration = mink.Configuration(self.model)
        self.site = self.model.site(TOOL_SITE).id
        self.position_tolerance = position_tolerance
        self.angle_tolerance = angle_tolerance
        self.max_iterations = max_iterations
        self.damping = damping
        self._limits = [mink.ConfigurationLimit(self.model)]
        self._free_roll = mink.FrameTask(
            TOOL_SITE, "site", position_cost=1.0, orientation_cost=[0.0, 1.0, 1.0], lm_damping=1e-3
        )
        self._posture = mink.PostureTask(self.model, cost=1e-3)
        self.lower = np.array([ARM_LIMITS[j][0] for j in ARM_JOINTS])
        self.upper = np.array([ARM_LIMITS[j][1] for j in ARM_JOINTS])

    # Forward kinematics ---------------------------------------------------------
    def fk(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Tool pose for joints q (4,) [rad]: position (3,) [m] and rotation (3, 3), robot frame."""
        self.data.qpos[:] = q
        mujoco.mj_kinematics(self.model, self.data)
        return self.data.site_xpos[self.site].copy(), self.data.site_xmat[self.site].reshape(
            3, 3
        ).copy()

    def jacobian(self, q: np.ndarray) -> np.ndarray:
        """(6, 4) tool-point Jacobian at q: rows 0-2 linear [m/rad], 3-5 angular [rad/rad], in
        the robot frame."""
        self.data.qpos[:] = q
        mujoco.mj_kinematics(self.model, self.data)
        mujoco.mj_comPos(self.model, self.data)
        jacp = np.zeros((3, self.model.nv))
        jacr = np.zeros((3, self.model.nv))
        mujoco.mj_jacSite(self.model, self.data, jacp, jacr, self.site)
        return np.vstack([jacp, jacr])

    # Inverse kinematics ---------------------------------------------------------
    def solve_top_down(
        self, position: np.ndarray | tuple[float, float, float], q0: np.ndarray | None = None
    ) -> IKResult:
        """Joints that put the tool point at ``position`` (3,) [m] pointing straight down.

        q0: (4,) initial guess [rad] (None: a mid-workspace posture). The yaw is the waist
        angle, free. Returns the best iterate, with ``converged`` False if it missed.
        """
        target = np.asarray(position, dtype=float)
        if target.shape != (3,) or not np.all(np.isfinite(target)):
            raise IKError(f"IK target must be 3 finite numbers [m], got {position!r}")
        yaw = math.atan2(target[1] - ARM_BASE[1], target[0] - ARM_BASE[0])
        rotation = top_down_rotation(yaw)
        if q0 is None:
            q0 = np.array([yaw, 0.0, 0.6, 0.9])
        q0 = np.clip(np.asarray(q0, dtype=float), self.lower + 1e-4, self.upper - 1e-4)
        self.configuration.update(q0)
        task = self._free_roll
        task.set_target(
            mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(rotation), target)
        )
        self._posture.set_target(q0)
        best = (math.inf, math.inf, q0.copy())
        dt = 1.0
        for it in range(1, self.max_iterations + 1):
            velocity = mink.solve_ik(
                self.configuration,
                [task, self._posture],
                dt,
                solver="daqp",
                damping=self.damping,
                limits=self._limits,
            )
            self.configuration.integrate_inplace(velocity, dt)
            q = self.configuration.q.copy()
            pos, rot = self.fk(q)
            perr = float(np.linalg.norm(pos - target))
            aerr = float(math.acos(min(1.0, max(-1.0, -rot[2, 0]))))
            if perr + 0.01 * aerr < best[0] + 0.01 * best[1]:
                best = (perr, aerr, q)
            if perr <= self.position_tolerance and aerr <= self.angle_tolerance:
                return IKResult(q, perr, aerr, it, True)
        perr, aerr, q = best
        return IKResult(q, perr, aerr, self.max_iterations, False)

    def require_top_down(
        self, position: np.ndarray | tuple[float, float, float], q0: np.ndarray | None = None
    ) -> np.ndarray:
        """Like :meth:`solve_top_down` but returns q (4,) [rad] or raises :class:`IKError`."""
        result = self.solve_top_down(position, q0)
        if not result.converged:
            raise IKError(
                f"no top-down IK solution for tool point {np.round(position, 4).tolist()} m "
                f"(best: {result.position_error * 1e3:.1f} mm, "
                f"{math.degrees(result.angle_error):.1f} deg off)"
            )
        return result.q
