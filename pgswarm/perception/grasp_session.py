"""A grasp session: the camera held on one tracked brick from ``begin_grasp`` to ``end_grasp``.

The skills open a session with :meth:`~pgswarm.core.bricks.BrickSource.begin_grasp` before a
pick's first ``estimate(handle)`` and close it with ``end_grasp()`` when the pick program
finishes (success, failure or cancellation). While it is open a
:class:`~pgswarm.perception.grasp_estimate.CameraBrickEstimator` (colour of the track, hint = the
track's position) takes over the pan/tilt, aims at the brick and fits its top face every
``estimator.period`` [s] (0.1 s; measured in ``tests/perception/test_camera_sources.py``: first
fix 0.25 s after the first call, 1.1 mm and 0.7-1.2 deg off); the estimate returned is the
estimator's once it has a fix, else the track's (yaw from an earlier fit, or 0 when never
fitted). The session's fixes also move the track (so the brick being picked keeps its handle
and is not mistaken for an obstacle). During a session, if no tag fix was accepted for
``session_glance_after`` [s], the camera glances at a tag for ``glance_time`` while the
estimator's fix is fresh (it follows the odometry meanwhile).

When the session ends the camera goes back to the driving pose, and a brick then seen held
between the fingers (gap between ``empty_gap`` and ``open_gap``) loses its track. A session that
is never ended (a caller that forgot) ends ``session_idle`` [s] after its begin or its last
``estimate()``: a safety timeout, not the protocol.
"""

from __future__ import annotations

import numpy as np

from pgswarm.core.bricks import BrickEstimate
from pgswarm.core.geometry import to_world, wrap
from pgswarm.perception.brick_tracker import BrickTrack
from pgswarm.perception.camera_config import CameraPerceptionConfig
from pgswarm.perception.detector.protocol import BoxDetector
from pgswarm.perception.gaze import Gaze
from pgswarm.perception.grasp_estimate import CameraBrickEstimator
from pgswarm.robot import Robot

__all__ = ["GraspSession"]

_FRESH = 1.0  # [s] an estimator fix younger than this lets the camera glance away at a tag


class GraspSession:
    """One grasp session on one tracked brick.

    Args:
        robot: the robot (any backend; camera frames, odometry, joint states, pan/tilt).
        detector: the brick box detector (shared with the pipeline's frame).
        track: the brick's track (its colour and position seed the estimator).
        pose: (3,) the robot pose estimate now (x, y [m], yaw [rad]).
        config: the numbers (estimator, session_*, glance_time, empty_gap, open_gap).
    """

    def __init__(
        self,
        robot: Robot,
        detector: BoxDetector,
        track: BrickTrack,
        pose: np.ndarray,
        config: CameraPerceptionConfig,
    ):
        self.robot = robot
        self.config = config
        self.handle = track.handle
        hint = track.local(pose)
        self.estimator = CameraBrickEstimator(
            robot, detector, track.colour, (hint.x, hint.y), config.estimator
        )
        self.last_asked = robot.time()  # begin or the last estimate() [s]
        self._absorbed = 0

    def idle(self, now: float) -> bool:
        """Whether ``session_idle`` [s] passed since the begin or the last estimate (now [s])."""
        return now - self.last_asked > self.config.session_idle

    def update(self, now: float, pose: np.ndarray, last_fix: float, gaze: Gaze) -> None:
        """Let the estimator aim and look, except during a tag glance: one when no tag fix was
        accepted for ``session_glance_after`` [s] (since ``last_fix`` [s] or the last session
        glance) and the estimator's last fix is fresh (under 1 s old; it follows the odometry
        meanwhile). pose: (3,) the robot pose estimate [m, m, rad]."""
        est = self.estimator
        cfg = self.config
        look: tuple[float, float] | None = None
        since = now - max(last_fix, gaze.last_glance)
        if now >= gaze.glance_until and since > cfg.session_glance_after:
            fresh = est.fix is not None and now - est.fix.stamp < _FRESH
            if fresh and gaze.tag_look(pose) is not None:
                gaze.glance_until = now + cfg.glance_time
                gaze.last_glance = now  # one glance per session_glance_after, fix or not
        if now < gaze.glance_until:
            look = gaze.tag_look(pose)
        if look is None:
            est.update()
        else:
            est.update(aim=False)
            self.robot.set_pan_tilt(*look)

    def new_fix(self, pose: np.ndarray) -> tuple[np.ndarray, float] | None:
        """The estimator's latest accepted fix in the world, once: (centre (3,) [m], long-axis
        yaw [rad]) through the robot pose estimate ``pose`` ((3,) [m, m, rad]), or None when
        there is no fix it has not reported yet."""
        est = self.estimator
        if est.fixes == self._absorbed:
            return None
        self._absorbed = est.fixes
        local = est.estimate()
        if local is None:
            return None
        x, y, yaw = (float(v) for v in pose)
        xyz = np.array([*to_world((x, y, yaw), (local.x, local.y)), local.z])
        return xyz, wrap(local.yaw + yaw)

    def estimate(self) -> BrickEstimate | None:
        """The estimator's robot-frame pose of the brick, or None before its first fix."""
        return self.estimator.estimate()

    def holding(self) -> bool:
        """Whether the finger gap says a brick is between the fingers (``empty_gap`` <= gap <
        ``open_gap`` [m])."""
        pos = self.robot.joint_states().position
        gap = float(pos["left_finger"] - pos["right_finger"])
        return self.config.empty_gap <= gap < self.config.open_gap
