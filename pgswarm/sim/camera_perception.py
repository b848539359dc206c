"""The ``camera`` perception level of the twin's robot skills: pose and bricks from RGB-D frames.

:class:`CameraPose` and :class:`CameraBricks` are the :class:`~pgswarm.skills.PoseSource` and
:class:`~pgswarm.skills.BrickSource` that :class:`~pgswarm.skills.RobotSkills` takes, built over
one :class:`CameraPerception` per robot (:func:`camera_sources`). They use only the robot
interface of the :class:`~pgswarm.sim.twin_robot.TwinRobot` (rendered camera frames, wheel
odometry, joint states, pan/tilt commands) and the map (tag positions, arena), never its
``oracle_*`` accessors or the scene's ground truth; the same code would run over a real robot.

What one robot's perception does:

- **Ticks.** The sources are asked several times per control tick; work happens once per
  simulated time stamp (``robot.time()``): the wheel-odometry increment moves the pose filter of
  a :class:`~pgswarm.perception.pipeline.PerceptionPipeline` every tick, and every ``period``
  [s] a frame is rendered and processed (AprilTag fixes, brick boxes of the shipped detector
  + aligned depth -> world positions). The detector runs once per frame even when the grasp
  estimator looks at the same frame.
- **Start.** Without ``initial_pose`` the filter starts at the field centre with a wide prior
  (std ``initial_std``) and the camera sweeps its pan until the tags fix the pose (a real robot
  put down anywhere does the same; the first fix came within 0.25-1 s in the runs measured);
  with it, the filter starts there. The robot's behaviour is not held meanwhile: it may drive
  a second on a wrong pose.
- **Pan/tilt while driving** (measured: see the report that added this module, and
  ``tests/sim/test_camera_perception.py``): tilt ``drive_tilt`` (0.4 rad: the 42 deg vertical
  field of view then spans 2-44 deg below the horizon, so a 15 cm-high wall tag is in view
  from 0.5 m to beyond 3 m and the floor from 0.5 m out), pan 0 (bricks ahead, where the skills
  look for them), and every ``glance_every`` [s] a glance of ``glance_time`` [s] at the
  nearest tag within ``glance_range`` seen from the *estimated* pose (pan toward it, tilt onto
  its centre): the arena has one tag per wall, which a straight-ahead view rarely sees. Near
  the target rows (a slot within ``row_range`` ahead) the tilt follows the nearest slot
  instead (up to ``row_max_tilt``): a place is judged by seeing the new brick in the row
  after backing off, 0.3-0.45 m ahead, which the driving tilt does not show.
- **Lost.** Wheels that spin against a wall or a brick carry the odometry off (measured: a
  base pressed against the south wall while turning in place logged 118 deg of heading error
  in 3 s). So: the pose is kept inside the walls (``footprint``); with no tag fix for
  ``lost_after`` [s] the filter's std is widened to ``lost_std`` (the next fix is taken, not
  gated out) and, away from the rows, the pan sweeps until a fix comes.
- **Bricks** are tracked in the world frame: a detection (floor bricks only: centre below
  ``floor_z_max``; a held brick is not a brick on the floor) joins the nearest track within
  ``match_radius`` (a different colour counts ``colour_penalty`` [m] farther), else starts a
  new track with a new ``handle``. Positions are smoothed (weight at least ``smoothing``);
  the colour is the most voted class of the detector (:data:`~pgswarm.scenario.BRICK_COLORS`).
  A track is reported once seen ``min_sightings`` times, and kept ``keep`` [s] after it was last
  seen (so a brick that left the view while the robot drove up to it can still be picked); it
  is dropped sooner when it should be in view (its centre projects well inside the image at
  ``miss_range`` from the camera and depth there is not nearer, i.e. not hidden) but
  ``max_misses`` frames in a row do not show it (picked up or moved by another robot).
- **estimate(handle)** starts a grasp session on that brick: a
  :class:`~pgswarm.grasp.camera_estimate.CameraBrickEstimator` (colour of the track, hint =
  the track's position) takes over the pan/tilt, aims at the brick and fits its top face every
  ``estimator.period`` [s] (0.1 s; measured in the test: first fix 0.25 s after the first
  call, 1.1 mm and 0.7-1.2 deg off); the estimate returned is the estimator's once it has a
  fix, else the track's (yaw from an earlier fit, or 0 when never fitted). The session's fixes
  also move the track (so the brick being picked keeps its handle and is not mistaken for an
  obstacle). During a session, if no tag fix was accepted for ``session_glance_after`` [s],
  the camera glances at a tag for ``glance_time`` while the estimator's fix is fresh (it
  follows the odometry meanwhile). The session ends, and the camera goes back to the driving
  pose, when ``observe()`` was called in a tick without any ``estimate()`` call (the skills
  have moved on; this relies on RobotSkills asking for the estimate with or before the
  obstacles in the pick's ticks), or ``session_idle`` [s] after the last ``estimate()``; a
  brick then seen held between the fingers (gap between ``empty_gap`` and ``open_gap``)
  loses its track.

Measured on this 2-core CPU (shared, so wall times carry its load; 2026-12-12):

- Cost: one processed frame is a 320x240 RGB-D render (~25 ms), the detector (~9 ms) and tag
  detection (~1.4 ms); 5 frames per simulated second while driving, 10 during a grasp
  session. ``benchmarks/bench_camera_collect.py`` (one robot, collect 4 red bricks, seeds
  0-4): 0.25-0.38 wall s per simulated second (0.32 overall), against 0.02 for the same run
  with oracle perception.
- Driving pan/tilt (scripted 30 s drives through the field, seeds 0-1, 302 frames): tilt 0.3
  / 0.4 / 0.55 rad without glances: fixes on 50 / 51 / 39 % of frames, position RMSE 1.05 /
  1.12 / 1.00 cm, true bricks tracked 23 / 26 / 29 of 32; tilt 0.4 with a 1.2 s glance every
  4 s (the default): fixes 60 %, 1.05 cm, 27 / 32; every 2.5 s: 67 %, 0.83 cm, 25 / 32.
- Collect with these sources (same benchmark): 18 of 20 bricks delivered, 4 of 5 runs
  complete within 400 s; pose error median 0.6 cm, p90 2.2 cm, max 5.7 cm; heading median
  0.5 deg, p90 2.0 deg, max 5.0 deg.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from pgswarm.errors import ConfigError, choices
from pgswarm.grasp import BrickEstimate, CameraBrickEstimator, CameraEstimateConfig
from pgswarm.perception.brick_localization import BRICK_HALF_HEIGHT
from pgswarm.perception.extrinsics import camera_in_robot
from pgswarm.perception.pipeline import (
    TWIN_LOCALIZATION,
    PerceptionPipeline,
    PerceptionTick,
    PipelineConfig,
    camera_pose_in_world,
    intrinsics_of,
)
from pgswarm.perception.tag_map import TagMap
from pgswarm.robot import CameraFrame
from pgswarm.scenario import BRICK_COLORS, Layout
from pgswarm.skills import BrickObservation

if TYPE_CHECKING:
    from pgswarm.perception.detector.boxes import Detection
    from pgswarm.perception.localization import LocalizationConfig
    from pgswarm.perception.pipeline import BoxDetector
    from pgswarm.sim.twin_robot import TwinRobot

__all__ = [
    "CameraBricks",
    "CameraPerception",
    "CameraPerceptionConfig",
    "CameraPose",
    "camera_sources",
    "load_detector",
]


@dataclass(frozen=True)
class CameraPerceptionConfig:
    """Numbers of one robot's camera perception (see the module doc for what they do).

    period: time between processed frames while driving [s]; drive_tilt: tilt while driving
    [rad] (positive looks down); glance_every, glance_time: a look at the nearest tag every
    this often, for this long [s] (glance_every 0: never); glance_range: farthest tag glanced
    at [m]; localise_std: while the filter's position std exceeds this [m] the pan sweeps
    (``sweep_pan`` [rad] amplitude, ``sweep_period`` [s]; every other sweep at
    ``sweep_near_tilt`` [rad], for tags nearer than ~0.4 m) to find a tag; row_range (near,
    far) [m], row_bearing [rad]: a slot of an area this near and this far off the heading
    makes the camera tilt down onto it (at most ``row_max_tilt`` [rad]);
    initial_pose: (x [m], y [m], yaw [rad]) where the robot starts, or None (unknown: found
    from the tags); initial_std: (3,) std of the start pose [m, m, rad] (None: 5 mm / 0.01 rad
    with an initial pose, else half the arena and pi);
    match_radius: largest distance of a detection from a track to join it [m];
    colour_penalty: extra distance of a track of another colour [m]; smoothing: least weight
    of a new detection in a track's position; min_sightings: detections before a track is
    reported; keep: a track unseen for this long is dropped [s]; max_misses: frames in a row
    that should show a track but do not before it is dropped; miss_range: (near, far) camera
    range [m] within which a missing detection counts; miss_margin: the track's centre must
    project this far inside the image [px]; floor_z_max: detections with a higher centre are
    not floor bricks [m]; session_idle: a grasp session ends this long after the last
    estimate() [s]; session_glance_after: during a grasp session, a tag glance when no tag fix
    was accepted for this long [s]; footprint: the pose estimate keeps the base's centre this
    far inside the arena walls [m] (Kobuki radius 0.178, less a margin); lost_after: with no
    tag fix accepted for this long [s] the filter's std is widened to at least ``lost_std``
    (x [m], y [m], yaw [rad]) and, away from the rows, the pan sweeps as at the start; empty_gap, open_gap: finger gaps [m] between which a brick is held;
    estimator: numbers of the grasp-time estimator; pipeline, localization: of the perception
    pipeline (localization None: TWIN_LOCALIZATION).
    """

    period: float = 0.2
    drive_tilt: float = 0.4
    glance_every: float = 4.0
    glance_time: float = 1.2
    glance_range: float = 2.5
    localise_std: float = 0.15
    sweep_pan: float = 1.3
    sweep_period: float = 4.0
    sweep_near_tilt: float = 0.85
    row_range: tuple[float, float] = (0.2, 0.75)
    row_bearing: float = 0.6
    row_max_tilt: float = 1.2
    initial_pose: tuple[float, float, float] | None = None
    initial_std: tuple[float, float, float] | None = None
    match_radius: float = 0.05
    colour_penalty: float = 0.02
    smoothing: float = 0.3
    min_sightings: int = 2
    keep: float = 30.0
    max_misses: int = 3
    miss_range: tuple[float, float] = (0.35, 1.3)
    miss_margin: float = 12.0
    floor_z_max: float = 0.04
    session_idle: float = 30.0
    session_glance_after: float = 6.0
    footprint: float = 0.17
    lost_after: float = 12.0
    lost_std: tuple[float, float, float] = (0.1, 0.1, 0.6)
    empty_gap: float = 0.0309
    open_gap: float = 0.07
    estimator: CameraEstimateConfig = field(
        default_factory=lambda: CameraEstimateConfig(period=0.1)
    )
    pipeline: PipelineConfig = field(default_factory=PipelineConfig)
    localization: LocalizationConfig | None = None

    def __post_init__(self) -> None:
        positive: tuple[str, ...] = ("period", "glance_range", "localise_std", "sweep_period")
        positive = (*positive, "match_radius", "keep", "session_idle", "session_glance_after")
        positive = (*positive, "footprint", "lost_after")
        for key in positive:
            value = getattr(self, key)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ConfigError(f"{key} must be a positive number, got {value!r}", key=key)
        for key in ("glance_every", "glance_time", "colour_penalty", "miss_margin"):
            value = getattr(self, key)
            if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
                raise ConfigError(f"{key} must be a number >= 0, got {value!r}", key=key)
        if not 0 < self.smoothing <= 1:
            raise ConfigError(
                f"smoothing must be in (0, 1], got {self.smoothing!r}", key="smoothing"
            )
        for key in ("min_sightings", "max_misses"):
            value = getattr(self, key)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ConfigError(f"{key} must be a positive integer, got {value!r}", key=key)
        if not 0 <= self.miss_range[0] < self.miss_range[1]:
            raise ConfigError(
                f"miss_range must be (near, far) with 0 <= near < far [m], got {self.miss_range!r}",
                key="miss_range",
            )
        for key in ("initial_pose", "initial_std"):
            value = getattr(self, key)
            if value is not None and (
                len(value) != 3 or not all(math.isfinite(float(v)) for v in value)
            ):
                raise ConfigError(f"{key} must be 3 finite numbers or None, got {value!r}", key=key)


@dataclass
class _Track:
    """One brick tracked in the world: handle, centre (3,) [m], colour votes (4,), world yaw of
    the long axis [rad] or None, sightings, last seen [s], consecutive misses."""

    handle: int
    xyz: np.ndarray
    votes: np.ndarray
    yaw: float | None = None
    sightings: int = 1
    last: float = 0.0
    misses: int = 0

    @property
    def colour(self) -> str:
        return BRICK_COLORS[int(np.argmax(self.votes))]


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


def load_detector() -> BoxDetector:
    """The shipped brick detector (:data:`~pgswarm.perception.detector.SHIPPED_WEIGHTS`).

    Raises:
        ConfigError: the weights file is missing.
    """
    from pgswarm.perception.detector import BrickDetector
    from pgswarm.perception.detector import model as detector_model

    weights = detector_model.SHIPPED_WEIGHTS
    if not weights.is_file():
        raise ConfigError(
            f"perception 'camera' needs the brick-detector weights {weights}, which are missing; "
            f"levels: {choices(('oracle', 'camera'))}",
            key="perception",
        )
    return BrickDetector.load(weights)


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi


def _half_wrap(angle: float) -> float:
    """Angle modulo pi into (-pi/2, pi/2] [rad] (a long axis has no direction)."""
    a = (angle + math.pi / 2) % math.pi - math.pi / 2
    return math.pi / 2 if a == -math.pi / 2 else a


class CameraPerception:
    """One robot's camera perception: pose filter, brick tracks and grasp sessions.

    Args:
        robot: the twin robot (only its robot interface is used).
        layout: the map (tags, arena, field).
        detector: brick box detector (``detect((B, H, W, 3) uint8) -> detections per image``).
        config: the numbers (:class:`CameraPerceptionConfig`).
    """

    def __init__(
        self,
        robot: TwinRobot,
        layout: Layout,
        detector: BoxDetector,
        config: CameraPerceptionConfig | None = None,
    ):
        self.robot = robot
        self.layout = layout
        self.config = cfg = config or CameraPerceptionConfig()
        self.detector = _SharedDetector(detector)
        self.tag_map = TagMap.from_layout(layout)
        self._tags = np.array([t.position for t in layout.tags], dtype=float).reshape(-1, 3)
        slots = [layout.areas[name].slots() for name in layout.area_order]
        self._slots = np.concatenate(slots) if slots else np.zeros((0, 2))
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
        self.tracks: dict[int, _Track] = {}
        self.last_tick: PerceptionTick | None = None
        self.frames = 0  # frames processed by the pipeline
        self.fixes = 0  # tag fixes accepted
        self.sessions = 0  # grasp sessions started
        self.clamped = 0  # ticks whose pose estimate was moved back inside the walls
        self._next_handle = 0
        self._stamp: float | None = None
        self._frame_time = -math.inf
        self._start_time = robot.time()
        self._glance_until = -math.inf
        self._next_glance = robot.time() + cfg.glance_every
        self._session: CameraBrickEstimator | None = None
        self._session_handle = -1
        self._session_fixes = 0
        self._last_fix = robot.time()
        self._last_glance = -math.inf
        self._last_estimate = -math.inf
        self._asked_observe = False
        self._asked_estimate = False

    # ------------------------------------------------------------------ public

    def pose(self) -> tuple[float, float, float]:
        """Filtered pose (x [m], y [m], yaw [rad]) in the arena frame."""
        self.update()
        x, y, yaw = (float(v) for v in self.pipeline.pose)
        return (x, y, yaw)

    def observe(self) -> list[BrickObservation]:
        """Tracked floor bricks (seen ``min_sightings`` times, within ``keep`` s), with their
        robot-frame pose from the current pose estimate."""
        self.update()
        self._asked_observe = True
        cfg = self.config
        x, y, yaw = self.pipeline.pose
        c, s = math.cos(yaw), math.sin(yaw)
        out = []
        for tr in self.tracks.values():
            if tr.sightings < cfg.min_sightings and tr.handle != self._session_handle:
                continue
            dx, dy = tr.xyz[0] - x, tr.xyz[1] - y
            local_yaw = 0.0 if tr.yaw is None else _half_wrap(tr.yaw - yaw)
            local = BrickEstimate(
                float(c * dx + s * dy), float(-s * dx + c * dy), float(tr.xyz[2]), local_yaw
            )
            out.append(
                BrickObservation(
                    tr.handle,
                    tr.colour,
                    float(tr.xyz[0]),
                    float(tr.xyz[1]),
                    float(tr.xyz[2]),
                    local,
                )
            )
        out.sort(key=lambda ob: ob.handle)
        return out

    def estimate(self, handle: int) -> BrickEstimate | None:
        """Robot-frame pose of brick ``handle`` for grasping (starts or continues a grasp
        session on it), or None when no such track exists."""
        self.update()
        self._asked_estimate = True
        now = self.robot.time()
        track = self.tracks.get(handle)
        if self._session is None or self._session_handle != handle:
            if track is None:
                return None
            self._start_session(track)
        assert self._session is not None
        self._last_estimate = now
        self._session_update(now)
        est = self._session.estimate()
        if est is not None:
            return est
        track = self.tracks.get(handle)
        if track is None:
            return None
        x, y, yaw = self.pipeline.pose
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy = track.xyz[0] - x, track.xyz[1] - y
        local_yaw = 0.0 if track.yaw is None else _half_wrap(track.yaw - yaw)
        return BrickEstimate(
            float(c * dx + s * dy), float(-s * dx + c * dy), float(track.xyz[2]), local_yaw
        )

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

    @property
    def in_session(self) -> bool:
        """Whether a grasp session holds the camera."""
        return self._session is not None

    # ------------------------------------------------------------------- ticks

    def update(self) -> None:
        """Run this time stamp's perception once (odometry every tick, a frame every
        ``period``); called by every public method."""
        now = self.robot.time()
        if self._stamp is not None and now == self._stamp:
            return
        first = self._stamp is None
        self._stamp = now
        if not first:
            self._maybe_end_session(now)
        self._asked_observe = self._asked_estimate = False
        cfg = self.config
        odom = self.robot.odometry()
        frame: CameraFrame | None = None
        boxes: list[Detection] | None = None
        if now - self._frame_time >= cfg.period - 1e-9:
            frame = self.robot.camera()
            if frame is not None:
                self._frame_time = now
                boxes = self.detector.detect(frame.rgb)[0]
        tick = self.pipeline.tick(odom, frame, boxes)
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
                self._track(frame, tick)  # not before the tags have fixed the pose
        if self._session is not None:
            self._session_update(now)
        else:
            self.robot.set_pan_tilt(*self.drive_pan_tilt(now))
        self._prune(now)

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

    def drive_pan_tilt(self, now: float) -> tuple[float, float]:
        """Pan/tilt [rad] while no grasp session holds the camera (see the module doc)."""
        cfg = self.config
        pose = self.pipeline.pose
        std = self.pipeline.filter.std
        phase = 2 * math.pi * (now - self._start_time) / cfg.sweep_period
        # Sweeps alternate between the driving tilt and a steeper one (a tag less than ~0.4 m
        # away, as when the base is stuck against its wall, is below the driving view).
        sweep_tilt = cfg.drive_tilt if math.sin(phase / 2) >= 0 else cfg.sweep_near_tilt
        if max(std[0], std[1]) > cfg.localise_std:
            return cfg.sweep_pan * math.sin(phase), sweep_tilt
        if cfg.glance_every > 0 and now >= self._next_glance:
            self._glance_until = now + cfg.glance_time
            self._next_glance = now + cfg.glance_every
        rows = self._row_look(pose)
        if rows is not None:
            return rows
        if now - self._last_fix > cfg.lost_after:
            return cfg.sweep_pan * math.sin(phase), sweep_tilt
        if now < self._glance_until:
            look = self._tag_look(pose)
            if look is not None:
                return look
        return 0.0, cfg.drive_tilt

    def _row_look(self, pose: np.ndarray) -> tuple[float, float] | None:
        """(0, tilt) onto the nearest slot of the areas ahead (within ``row_bearing`` [rad] and
        ``row_range`` [m] of the robot centre), or None: placing into a row and checking that
        the brick landed need the floor 0.25-0.45 m ahead, which the driving tilt does not
        show."""
        cfg = self.config
        d = self._slots[:, :2] - pose[:2]
        dist = np.hypot(d[:, 0], d[:, 1])
        bearing = np.abs((np.arctan2(d[:, 1], d[:, 0]) - pose[2] + np.pi) % (2 * np.pi) - np.pi)
        ahead = (dist >= cfg.row_range[0]) & (dist <= cfg.row_range[1])
        ahead &= bearing <= cfg.row_bearing
        if not np.any(ahead):
            return None
        k = int(np.argmin(np.where(ahead, dist, np.inf)))
        _, cam = camera_in_robot(0.0, cfg.drive_tilt)
        along = float(dist[k] * math.cos(float(bearing[k])))
        tilt = math.atan2(float(cam[2]) - BRICK_HALF_HEIGHT, max(along - float(cam[0]), 0.05))
        return 0.0, float(np.clip(tilt, cfg.drive_tilt, cfg.row_max_tilt))

    def _tag_look(self, pose: np.ndarray) -> tuple[float, float] | None:
        """(pan, tilt) onto the nearest tag within glance_range and the pan range, or None."""
        best: tuple[float, float, float] | None = None
        for tag in self._tags:
            dx, dy = tag[0] - pose[0], tag[1] - pose[1]
            dist = math.hypot(dx, dy)
            bearing = _wrap(math.atan2(dy, dx) - pose[2])
            near = dist <= self.config.glance_range and abs(bearing) < 1.45
            if near and (best is None or dist < best[0]):
                best = (dist, bearing, float(tag[2]))
        if best is None:
            return None
        dist, bearing, height = best
        _, cam = camera_in_robot(bearing, 0.0)
        tilt = math.atan2(float(cam[2]) - height, max(dist - math.hypot(cam[0], cam[1]), 0.1))
        return bearing, float(np.clip(tilt, 0.05, 0.6))

    # ---------------------------------------------------------------- tracking

    def _track(self, frame: CameraFrame, tick: PerceptionTick) -> None:
        cfg = self.config
        now = frame.stamp
        obs = [b for b in tick.bricks if b.position[2] <= cfg.floor_z_max]
        session_xy = self._session_world_xy()
        tracks = list(self.tracks.values())
        pairs: list[tuple[float, int, int]] = []
        for i, b in enumerate(obs):
            label = BRICK_COLORS.index(b.color) if b.color in BRICK_COLORS else -1
            for j, tr in enumerate(tracks):
                d = float(np.hypot(*(b.position[:2] - tr.xyz[:2])))
                if label >= 0 and int(np.argmax(tr.votes)) != label:
                    d += cfg.colour_penalty
                radius = cfg.match_radius
                if tr.handle == self._session_handle and session_xy is not None:
                    radius = max(radius, 0.06)
                if d <= radius:
                    pairs.append((d, i, j))
        pairs.sort()
        used_obs: set[int] = set()
        used_tracks: set[int] = set()
        for _, i, j in pairs:
            if i in used_obs or j in used_tracks:
                continue
            used_obs.add(i)
            used_tracks.add(j)
            tr, b = tracks[j], obs[i]
            w = max(cfg.smoothing, 1.0 / (tr.sightings + 1))
            if tr.handle != self._session_handle:  # a session's fixes place its track
                tr.xyz = (1 - w) * tr.xyz + w * np.asarray(b.position, float)
            if b.color in BRICK_COLORS:
                tr.votes[BRICK_COLORS.index(b.color)] += 1
            tr.sightings += 1
            tr.last = now
            tr.misses = 0
        for i, b in enumerate(obs):
            if i in used_obs or b.color not in BRICK_COLORS:
                continue
            votes = np.zeros(len(BRICK_COLORS))
            votes[BRICK_COLORS.index(b.color)] = 1
            handle = self._next_handle
            self._next_handle += 1
            self.tracks[handle] = _Track(
                handle, np.asarray(b.position, float).copy(), votes, last=now
            )
        self._count_misses(frame, {tracks[j].handle for j in used_tracks})

    def _count_misses(self, frame: CameraFrame, matched: set[int]) -> None:
        """Tracks that this frame should show but does not: one more miss each."""
        cfg = self.config
        k = intrinsics_of(frame)
        r_wc, p_wc = camera_pose_in_world(self.pipeline.pose, frame.pan, frame.tilt)
        for tr in self.tracks.values():
            if tr.handle in matched or tr.handle == self._session_handle:
                continue
            pc = r_wc.T @ (tr.xyz - p_wc)
            if pc[2] <= 1e-3:
                continue
            rng = float(np.linalg.norm(pc))
            if not cfg.miss_range[0] <= rng <= cfg.miss_range[1]:
                continue
            u = k.fx * pc[0] / pc[2] + k.cx
            v = k.fy * pc[1] / pc[2] + k.cy
            m = cfg.miss_margin
            if not (m <= u <= k.width - m and m <= v <= k.height - m):
                continue
            if frame.depth is not None:
                d = float(frame.depth[int(v), int(u)])
                if 0 < d < pc[2] - 0.05:
                    continue  # something nearer hides it (a robot, the arm)
            tr.misses += 1

    def _prune(self, now: float) -> None:
        cfg = self.config
        for handle in list(self.tracks):
            tr = self.tracks[handle]
            if handle == self._session_handle:
                continue
            if tr.misses >= cfg.max_misses or now - tr.last > cfg.keep:
                del self.tracks[handle]

    # ---------------------------------------------------------------- sessions

    def _start_session(self, track: _Track) -> None:
        x, y, yaw = self.pipeline.pose
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy = track.xyz[0] - x, track.xyz[1] - y
        hint = (float(c * dx + s * dy), float(-s * dx + c * dy))
        self._session = CameraBrickEstimator(
            self.robot, self.detector, track.colour, hint, self.config.estimator
        )
        self._session_handle = track.handle
        self._session_fixes = 0
        self.sessions += 1

    def _session_update(self, now: float) -> None:
        """Let the grasp estimator aim and look, except during a tag glance: one when no tag
        fix was accepted for ``session_glance_after`` [s] and the estimator's last fix is
        fresh (under 1 s old; it follows the odometry meanwhile)."""
        est = self._session
        assert est is not None
        cfg = self.config
        look: tuple[float, float] | None = None
        since = now - max(self._last_fix, self._last_glance)
        if now >= self._glance_until and since > cfg.session_glance_after:
            fresh = est.fix is not None and now - est.fix.stamp < 1.0
            if fresh and self._tag_look(self.pipeline.pose) is not None:
                self._glance_until = now + cfg.glance_time
                self._last_glance = now  # one glance per session_glance_after, fix or not
        if now < self._glance_until:
            look = self._tag_look(self.pipeline.pose)
        if look is None:
            est.update()
        else:
            est.update(aim=False)
            self.robot.set_pan_tilt(*look)
        self._absorb_session_fix()

    def _absorb_session_fix(self) -> None:
        """Move the session's track to the estimator's latest accepted fix."""
        est = self._session
        if est is None or est.fixes == self._session_fixes:
            return
        self._session_fixes = est.fixes
        local = est.estimate()
        track = self.tracks.get(self._session_handle)
        if local is None or track is None:
            return
        x, y, yaw = self.pipeline.pose
        c, s = math.cos(yaw), math.sin(yaw)
        track.xyz = np.array(
            [x + c * local.x - s * local.y, y + s * local.x + c * local.y, local.z]
        )
        track.yaw = _wrap(local.yaw + yaw)
        track.last = self.robot.time()
        track.misses = 0
        track.sightings = max(track.sightings, self.config.min_sightings)

    def _session_world_xy(self) -> np.ndarray | None:
        if self._session is None:
            return None
        track = self.tracks.get(self._session_handle)
        return None if track is None else track.xyz[:2]

    def _maybe_end_session(self, now: float) -> None:
        """End the grasp session if the skills moved on (module doc)."""
        if self._session is None:
            return
        moved_on = self._asked_observe and not self._asked_estimate
        if not moved_on and now - self._last_estimate <= self.config.session_idle:
            return
        cfg = self.config
        pos = self.robot.joint_states().position
        gap = float(pos["left_finger"] - pos["right_finger"])
        if cfg.empty_gap <= gap < cfg.open_gap:
            self.tracks.pop(self._session_handle, None)  # it is in the gripper now
        self._session = None
        self._session_handle = -1
        self._glance_until = -math.inf
        self.robot.set_pan_tilt(0.0, cfg.drive_tilt)


class CameraPose:
    """Camera pose source: the pose filter of a :class:`CameraPerception` (wheel odometry +
    AprilTag fixes)."""

    perception = "camera"

    def __init__(self, perception: CameraPerception):
        self.camera = perception

    def pose(self) -> tuple[float, float, float]:
        """Pose estimate (x [m], y [m], yaw [rad]) in the arena frame."""
        return self.camera.pose()


class CameraBricks:
    """Camera brick source: the brick tracks and grasp sessions of a :class:`CameraPerception`."""

    perception = "camera"

    def __init__(self, perception: CameraPerception):
        self.camera = perception

    def observe(self) -> list[BrickObservation]:
        """Tracked floor bricks (RobotSkills applies range and field of view)."""
        return self.camera.observe()

    def estimate(self, handle: int) -> BrickEstimate | None:
        """Fresh robot-frame pose of brick ``handle`` (grasp session), or None."""
        return self.camera.estimate(handle)


def camera_sources(
    robot: TwinRobot,
    layout: Layout,
    detector: BoxDetector | None = None,
    config: CameraPerceptionConfig | None = None,
) -> tuple[CameraPose, CameraBricks]:
    """The camera pose and brick sources of one robot, sharing one :class:`CameraPerception`.

    detector: the brick detector (None: the shipped weights, :func:`load_detector`; share one
    loaded detector between robots of a thread).
    """
    shared = CameraPerception(robot, layout, detector or load_detector(), config)
    return CameraPose(shared), CameraBricks(shared)
