"""The ``camera`` perception level of the robot skills: pose and bricks from RGB-D frames.

:class:`CameraPose` and :class:`CameraBricks` are the :class:`~pgswarm.core.bricks.PoseSource`
and :class:`~pgswarm.core.bricks.BrickSource` that :class:`~pgswarm.skills.RobotSkills` takes,
built over one :class:`CameraPerception` per robot (:func:`camera_sources`). They use only the
robot interface (:class:`pgswarm.robot.Robot`: camera frames, wheel odometry, joint states,
pan/tilt commands) and the map (tag positions, arena), never a backend's ``oracle_*`` accessors
or ground truth; the same code runs on the twin and on a real robot.

What one robot's perception does (its parts have their own modules):

- **Ticks.** The sources are asked several times per control tick; work happens once per
  time stamp (``robot.time()``): the wheel-odometry increment moves the pose filter of
  a :class:`~pgswarm.perception.pipeline.PerceptionPipeline` every tick, and every ``period``
  [s] a frame is processed (AprilTag fixes, brick boxes of the shipped detector
  + aligned depth -> world positions). The detector runs once per frame even when the grasp
  estimator looks at the same frame.
- **Start.** Without ``initial_pose`` the filter starts at the field centre with a wide prior
  (std ``initial_std``) and the camera sweeps its pan until the tags fix the pose (a real robot
  put down anywhere does the same; the first fix came within 0.25-1 s in the runs measured);
  with it, the filter starts there. The robot's behaviour is not held meanwhile: it may drive
  a second on a wrong pose.
- **Pan/tilt while driving**: :mod:`pgswarm.perception.gaze` (driving tilt, tag glances, row
  looks, sweeps; with its measured figures).
- **Lost.** Wheels that spin against a wall or a brick carry the odometry off (measured: a
  base pressed against the south wall while turning in place logged 118 deg of heading error
  in 3 s). So: the pose is kept inside the walls (``footprint``); with no tag fix for
  ``lost_after`` [s] the filter's std is widened to ``lost_std`` (the next fix is taken, not
  gated out) and, away from the rows, the pan sweeps until a fix comes.
- **Bricks** are tracked in the world frame once the tags have fixed the pose:
  :mod:`pgswarm.perception.brick_tracker` (stable handles, smoothing, colour votes, misses).
- **Grasp sessions**: ``begin_grasp(handle)`` .. ``end_grasp()`` hold the camera on one brick
  (:mod:`pgswarm.perception.grasp_session`); ``estimate(handle)`` inside the session is the
  camera estimator's fix, outside it (or for another handle) the track's pose, with no camera
  move.

Measured on this 2-core CPU (shared, so wall times carry its load; 2026-12-12):

- Cost: one processed frame is a 320x240 RGB-D render (~25 ms), the detector (~9 ms) and tag
  detection (~1.4 ms); 5 frames per simulated second while driving, 10 during a grasp
  session. ``benchmarks/bench_camera_collect.py`` (one robot, collect 4 red bricks, seeds
  0-4): 0.25-0.38 wall s per simulated second (0.32 overall), against 0.02 for the same run
  with oracle perception.
- Collect with these sources (same benchmark): 18 of 20 bricks delivered, 4 of 5 runs
  complete within 400 s; pose error median 0.6 cm, p90 2.2 cm, max 5.7 cm; heading median
  0.5 deg, p90 2.0 deg, max 5.0 deg. (Measured when a session ended on the first tick in
  which the skills asked for bricks without an estimate; the sessions now end explicitly.)
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from pgswarm.core.bricks import BrickEstimate, BrickObservation, PerceptionLevel
from pgswarm.perception.brick_tracker import BrickTrack, BrickTracker
from pgswarm.perception.camera_config import CameraPerceptionConfig
from pgswarm.perception.detector.boxes import Detection
from pgswarm.perception.detector.protocol import BoxDetector
from pgswarm.perception.gaze import Gaze
from pgswarm.perception.grasp_session import GraspSession
from pgswarm.perception.pipeline import TWIN_LOCALIZATION, PerceptionPipeline, PerceptionTick
from pgswarm.perception.tag_map import TagMap
from pgswarm.robot import CameraFrame, Robot
from pgswarm.scenario import Layout

__all__ = [
    "CameraBricks",
    "CameraPerception",
    "CameraPerceptionConfig",
    "CameraPose",
    "camera_sources",
]


class _SharedDetector:
    """The detector with a one-frame memory: the pipeline and the grasp estimator look at the
    same rendered frame (the same ``rgb`` array), which is then detected once."""

    def __init__(self, detector: BoxDetector):
        self.detector = detector
        self.calls = 0
        self._rgb: np.ndarray | None = None
        self._out: list[Detection] = []

    def detect(self, images: np.ndarray) -> list[list[Detection]]:
        """detect((H, W, 3) or (1, H, W, 3) uint8) -> [detections] (one image)."""
        rgb = images[0] if images.ndim == 4 else images
        if self._rgb is None or not (rgb is self._rgb or rgb.base is self._rgb):
            self.calls += 1
            self._out = list(self.detector.detect(rgb[None])[0])
            self._rgb = rgb
        return [list(self._out)]


class CameraPerception:
    """One robot's camera perception: pose filter, brick tracks, gaze and grasp sessions.

    Args:
        robot: the robot (any backend; only the robot interface is used).
        layout: the map (tags, arena, field, areas).
        detector: brick box detector
            (:class:`~pgswarm.perception.detector.protocol.BoxDetector`).
        config: the numbers (:class:`CameraPerceptionConfig`).
    """

    def __init__(
        self,
        robot: Robot,
        layout: Layout,
        detector: BoxDetector,
        config: CameraPerceptionConfig | None = None,
    ):
        self.robot = robot
        self.layout = layout
        self.config = cfg = config or CameraPerceptionConfig()
        self.detector = _SharedDetector(detector)
        self.tag_map = TagMap.from_layout(layout)
        if cfg.initial_pose is not None:
            start = np.asarray(cfg.initial_pose, float)
            std = np.asarray(cfg.initial_std or (0.005, 0.005, 0.01), float)
        else:
            start = np.array([*layout.field.center, 0.0], float)
            half = np.asarray(layout.arena, float) / 2
            std = np.asarray(cfg.initial_std or (half[0], half[1], math.pi), float)
        self.pipeline = PerceptionPipeline(
            self.tag_map,
            start,
            initial_std=std,
            brick_detector=self.detector,
            config=cfg.pipeline,
            localization=cfg.localization or TWIN_LOCALIZATION,
        )
        self.tracker = BrickTracker(cfg)
        self.gaze = Gaze(layout, cfg, robot.time())
        self.session: GraspSession | None = None
        self.last_tick: PerceptionTick | None = None
        self.frames = 0  # frames processed by the pipeline
        self.fixes = 0  # tag fixes accepted
        self.sessions = 0  # grasp sessions started
        self.clamped = 0  # ticks whose pose estimate was moved back inside the walls
        self._stamp: float | None = None
        self._frame_time = -math.inf
        self._last_fix = robot.time()

    # ------------------------------------------------------------------ public

    @property
    def tracks(self) -> dict[int, BrickTrack]:
        """handle -> :class:`~pgswarm.perception.brick_tracker.BrickTrack` (all, reported or
        not)."""
        return self.tracker.tracks

    @property
    def in_session(self) -> bool:
        """Whether a grasp session holds the camera."""
        return self.session is not None

    def pose(self) -> tuple[float, float, float]:
        """Filtered pose (x [m], y [m], yaw [rad]) in the arena frame."""
        self.update()
        x, y, yaw = (float(v) for v in self.pipeline.pose)
        return (x, y, yaw)

    def observe(self) -> list[BrickObservation]:
        """Tracked floor bricks (seen ``min_sightings`` times, within ``keep`` s), with their
        robot-frame pose from the current pose estimate."""
        self.update()
        return self.tracker.observations(self.pipeline.pose, self._pinned())

    def begin_grasp(self, handle: int) -> None:
        """Open a grasp session on brick ``handle`` (ending one on another brick); no session
        when no such track exists (``estimate(handle)`` is then None)."""
        self.update()
        if self.session is not None:
            if self.session.handle == handle:
                self.session.last_asked = self.robot.time()
                return
            self.end_grasp()
        track = self.tracker.tracks.get(handle)
        if track is None:
            return
        self.session = GraspSession(
            self.robot, self.detector, track, self.pipeline.pose, self.config
        )
        self.sessions += 1

    def end_grasp(self) -> None:
        """Close the grasp session, if any: a brick now held between the fingers loses its
        track; the camera goes back to the driving pose."""
        session = self.session
        if session is None:
            return
        if session.holding():
            self.tracker.tracks.pop(session.handle, None)  # it is in the gripper now
        self.session = None
        self.gaze.glance_until = -math.inf
        self.robot.set_pan_tilt(0.0, self.config.drive_tilt)

    def estimate(self, handle: int) -> BrickEstimate | None:
        """Robot-frame pose of brick ``handle``: in a grasp session on it, the camera
        estimator's (once it has a fix); otherwise the track's. None when no such track
        exists."""
        self.update()
        now = self.robot.time()
        session = self.session
        if session is not None and session.handle == handle:
            session.last_asked = now
            self._session_update(now)
            est = session.estimate()
            if est is not None:
                return est
        track = self.tracker.tracks.get(handle)
        return None if track is None else track.local(self.pipeline.pose)

    def describe(self) -> dict[str, Any]:
        """What a result file records about this perception option (numbers, counters)."""
        cfg = self.config
        return {
            "perception": "camera",
            "frames": self.frames,
            "fixes": self.fixes,
            "sessions": self.sessions,
            "clamped": self.clamped,
            "detector_calls": self.detector.calls,
            "config": {
                "period": cfg.period,
                "drive_tilt": cfg.drive_tilt,
                "glance_every": cfg.glance_every,
                "glance_time": cfg.glance_time,
            },
        }

    # ------------------------------------------------------------------- ticks

    def update(self) -> None:
        """Run this time stamp's perception once (odometry every tick, a frame every
        ``period``); called by every public method."""
        now = self.robot.time()
        if self._stamp is not None and now == self._stamp:
            return
        self._stamp = now
        if self.session is not None and self.session.idle(now):
            self.end_grasp()  # safety timeout: nobody ended it
        cfg = self.config
        odom = self.robot.odometry()
        frame: CameraFrame | None = None
        boxes: Sequence[Detection] | None = None
        if now - self._frame_time >= cfg.period - 1e-9:
            frame = self.robot.camera()
            if frame is not None:
                self._frame_time = now
                boxes = self.detector.detect(frame.rgb)[0]
        # The gyro and the bumper let the filter take its heading from the gyro and notice
        # wheel slip (pgswarm.perception.slip).
        tick = self.pipeline.tick(
            odom, frame, boxes, imu=self.robot.imu(), bumper=self.robot.bumper()
        )
        self._keep_inside()
        if now - self._last_fix > cfg.lost_after:
            self._doubt()
        self.last_tick = tick
        if tick.fix_accepted:
            self._last_fix = now
        if tick.new_frame and frame is not None:
            self.frames += 1
            self.fixes += int(tick.fix_accepted)
            if max(tick.std[0], tick.std[1]) <= cfg.localise_std:
                # not before the tags have fixed the pose
                self.tracker.update(frame, tick.bricks, self.pipeline.pose, self._pinned())
        if self.session is not None:
            self._session_update(now)
        else:
            pan_tilt = self.gaze.drive(
                now, self.pipeline.pose, self.pipeline.filter.std, self._last_fix
            )
            self.robot.set_pan_tilt(*pan_tilt)
        self.tracker.prune(now, self._pinned())

    def _pinned(self) -> int:
        """Handle of the grasp session's track, or -1."""
        return -1 if self.session is None else self.session.handle

    def _session_update(self, now: float) -> None:
        """Let the session aim and look; move its track to the estimator's new fix."""
        session = self.session
        assert session is not None
        pose = self.pipeline.pose
        session.update(now, pose, self._last_fix, self.gaze)
        fix = session.new_fix(pose)
        if fix is not None:
            self.tracker.place(session.handle, fix[0], fix[1], self.robot.time())

    def _doubt(self) -> None:
        """No tag fix for ``lost_after`` s: widen the filter's covariance to at least
        ``lost_std`` so that the next fix is taken even if slipping wheels (a base pushing
        against a wall or a brick) carried the estimate far off."""
        f = self.pipeline.filter
        floor = np.asarray(self.config.lost_std, float) ** 2
        diag = np.diag(f.cov)
        if np.any(diag < floor):
            f.cov = f.cov + np.diag(np.maximum(floor - diag, 0.0))

    def _keep_inside(self) -> None:
        """The map's walls bound the pose: a filter mean whose footprint (``footprint`` [m]
        radius) would cross a wall is moved back inside (wheels that spin against a wall
        otherwise carry the estimate through it)."""
        mean = self.pipeline.filter.mean
        half = np.asarray(self.layout.arena, float) / 2 - self.config.footprint
        clipped = np.clip(mean[:2], -half, half)
        if np.any(clipped != mean[:2]):
            self.pipeline.filter.mean[:2] = clipped
            self.clamped += 1


class CameraPose:
    """Camera pose source: the pose filter of a :class:`CameraPerception` (wheel odometry +
    AprilTag fixes)."""

    perception: PerceptionLevel = "camera"

    def __init__(self, perception: CameraPerception):
        self.camera = perception

    def pose(self) -> tuple[float, float, float]:
        """Pose estimate (x [m], y [m], yaw [rad]) in the arena frame."""
        return self.camera.pose()


class CameraBricks:
    """Camera brick source: the brick tracks and grasp sessions of a :class:`CameraPerception`."""

    perception: PerceptionLevel = "camera"

    def __init__(self, perception: CameraPerception):
        self.camera = perception

    def observe(self) -> list[BrickObservation]:
        """Tracked floor bricks (RobotSkills applies range and field of view)."""
        return self.camera.observe()

    def estimate(self, handle: int) -> BrickEstimate | None:
        """Robot-frame pose of brick ``handle`` (the camera estimator's in a grasp session on
        it, else the track's), or None."""
        return self.camera.estimate(handle)

    def begin_grasp(self, handle: int) -> None:
        """Start a grasp session on brick ``handle``: the camera holds on it."""
        self.camera.begin_grasp(handle)

    def end_grasp(self) -> None:
        """End the grasp session: the camera goes back to driving."""
        self.camera.end_grasp()


def camera_sources(
    robot: Robot,
    layout: Layout,
    detector: BoxDetector | None = None,
    config: CameraPerceptionConfig | None = None,
) -> tuple[CameraPose, CameraBricks]:
    """The camera pose and brick sources of one robot, sharing one :class:`CameraPerception`.

    detector: the brick detector (None: the shipped weights,
    :func:`~pgswarm.perception.detector.shipped.load_detector`; share one loaded detector
    between robots of a thread).
    """
    if detector is None:
        from pgswarm.perception.detector.shipped import load_detector

        detector = load_detector()
    shared = CameraPerception(robot, layout, detector, config)
    return CameraPose(shared), CameraBricks(shared)
