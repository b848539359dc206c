"""Brick pose for grasping from the robot's own RGB-D camera (the ``camera`` perception level).

:class:`CameraBrickEstimator` turns camera frames, wheel odometry and the pan/tilt joint angles
into the :class:`~pgswarm.core.bricks.BrickEstimate` (robot frame) that the arm skills ask for.
It uses only the robot interface (:class:`pgswarm.robot.Robot`): never ground truth, so the same
code runs on the twin and on a real LoCoBot. A grasp session of the camera sources
(:mod:`pgswarm.perception.grasp_session`) runs one per pick; the grasp benchmark
(:mod:`pgswarm.sim.grasp_trials`) uses it directly.

One observation (a new camera frame):

1. the detector (any :class:`~pgswarm.perception.detector.protocol.BoxDetector`, e.g.
   :class:`~pgswarm.perception.detector.BrickDetector`) gives axis-aligned boxes; those of the
   wanted colour are candidates;
2. every pixel of a candidate's box (grown by ``margin`` px) is back-projected with the aligned
   depth into the robot frame (:func:`~pgswarm.perception.extrinsics.camera_in_robot` at the
   frame's pan/tilt); pixels whose height above the floor says "top of a brick" (``top_band``)
   and whose HSV colour matches the class are kept, and of those the largest 8-connected blob;
3. the blob's floor-plane points (x, y) give the pose: principal axis (weighted by the squared
   range, the footprint of a pixel) = the long axis (yaw, modulo pi), the centre = the middle of
   the points' extents along both axes (independent of the uneven pixel density);
4. the fix is accepted only if the extents fit a whole 2x4 brick top (63.6 x 31.8 mm within
   ``extent_tolerance``): a brick partly hidden by the gripper, held in the air, or seen too
   near the image border is rejected, and the last estimate is kept.

Between accepted fixes the estimate lives in the odometry frame (the pose at the frame's time),
so it follows the base as it drives; :meth:`CameraBrickEstimator.estimate` returns it in the
current robot frame. :meth:`CameraBrickEstimator.aim` points the camera at the estimate (the
D435 on the tower cannot see the floor nearer than ~0.3 m at moderate tilt, so near bricks need
tilts of 1.1-1.3 rad) or, with no estimate yet, at the next of the ``search`` poses.

Choosing among several bricks of the wanted colour: the one nearest ``hint`` (a rough robot-frame
position the task gives, e.g. from the map), else the one nearest the arm's waist axis; once an
estimate exists, the candidate nearest it (within ``gate``).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from pgswarm.core.bricks import BRICK_SIZE, BrickEstimate
from pgswarm.core.geometry import half_wrap, to_local, to_world
from pgswarm.errors import ConfigError, choices
from pgswarm.perception.brick_localization import brick_position
from pgswarm.perception.camera import CameraIntrinsics
from pgswarm.perception.detector.boxes import Detection
from pgswarm.perception.detector.protocol import BoxDetector
from pgswarm.perception.extrinsics import (
    BASE_LINK_Z,
    PAN_FROM_TOWER,
    TILT_FROM_PAN,
    TOWER_FROM_BASE_LINK,
    camera_in_robot,
)
from pgswarm.robot import ARM_BASE, PAN_TILT_LIMITS, CameraFrame, Robot

__all__ = [
    "CameraBrickEstimator",
    "CameraEstimateConfig",
    "CameraFix",
    "colour_mask",
    "fit_brick_top",
]

_CLASSES: tuple[str, ...] = ("red", "yellow", "green", "white")
_REST_Z = BRICK_SIZE[2] / 2


@dataclass(frozen=True)
class CameraEstimateConfig:
    """Numbers of the camera estimator.

    min_score: least detector score; margin: box growth before segmenting [px]; top_band:
    (low, high) height above the floor of pixels that count as a brick's top [m] (top 19.2 mm,
    visual studs ~1.7 mm above); extent_tolerance: largest difference between the measured and
    the true long/short extents of the top [m]; min_pixels: least blob size [px]; border: a blob
    touching this many pixels from the image edge is cut off, so rejected [px]; gate: largest
    jump of a new fix from the current estimate to be the same brick [m]; max_range: farthest
    brick from the waist axis considered [m]; period: least time
    between processed frames [s]; search: (pan, tilt) [rad] poses looked at, in turn, while no
    estimate exists; max_tilt: steepest tilt used [rad]; min_saturation, white_saturation,
    white_value: HSV thresholds (OpenCV scales, 0-255) of coloured and white pixels.
    """

    min_score: float = 0.4
    margin: int = 4
    top_band: tuple[float, float] = (0.012, 0.026)
    extent_tolerance: float = 0.005
    min_pixels: int = 60
    border: int = 2
    gate: float = 0.05
    max_range: float = 0.45
    period: float = 0.2
    search: tuple[tuple[float, float], ...] = ((0.0, 1.2), (0.55, 1.15), (-0.55, 1.15))
    max_tilt: float = math.radians(74)
    min_saturation: int = 90
    white_saturation: int = 70
    white_value: int = 120


@dataclass(frozen=True)
class CameraFix:
    """One accepted observation: the brick in the robot frame at the frame's time (x, y, z [m],
    yaw [rad]), the odometry pose then (x, y [m], yaw [rad]), the frame stamp [s], the blob size
    [px] and the measured top extents (long, short) [m]."""

    estimate: BrickEstimate
    odometry: tuple[float, float, float]
    stamp: float
    pixels: int
    extents: tuple[float, float]


def colour_mask(
    rgb: np.ndarray, colour: str, config: CameraEstimateConfig | None = None
) -> np.ndarray:
    """(H, W) bool: pixels of ``rgb`` ((H, W, 3) uint8) whose HSV colour matches ``colour``.

    Hues (OpenCV 0-180): red < 10 or > 165, yellow 15-38, green 40-95 with saturation >=
    ``min_saturation``; white: saturation <= ``white_saturation`` and value >= ``white_value``.
    """
    cfg = config or CameraEstimateConfig()
    hsv = cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2HSV)
    h, s, v = hsv[..., 0], hsv[..., 1], hsv[..., 2]
    coloured = (s >= cfg.min_saturation) & (v >= 40)
    if colour == "red":
        return coloured & ((h < 10) | (h > 165))
    if colour == "yellow":
        return coloured & (h >= 15) & (h <= 38)
    if colour == "green":
        return coloured & (h >= 40) & (h <= 95)
    if colour == "white":
        return (s <= cfg.white_saturation) & (v >= cfg.white_value)
    raise ConfigError(
        f"unknown brick colour {colour!r}; colours: {choices(_CLASSES)}", None, "colour"
    )


def fit_brick_top(
    xy: np.ndarray, weights: np.ndarray | None = None
) -> tuple[np.ndarray, float, tuple[float, float]]:
    """Pose of a brick from points of its top face on the floor plane.

    xy: (N, 2) [m]; weights: (N,) (None: equal). Returns (centre (2,) [m], long-axis yaw in
    (-pi/2, pi/2] [rad], (long, short) extents [m]). The centre is the middle of the extents
    along the principal axes (2nd and 98th percentiles, grown back to the full span).
    """
    pts = np.asarray(xy, dtype=float)
    w = np.ones(len(pts)) if weights is None else np.asarray(weights, dtype=float)
    mean = (w[:, None] * pts).sum(0) / w.sum()
    d = pts - mean
    cov = (w[:, None, None] * (d[:, :, None] * d[:, None, :])).sum(0) / w.sum()
    vals, vecs = np.linalg.eigh(cov)
    axis = vecs[:, int(np.argmax(vals))]
    yaw = math.atan2(axis[1], axis[0])
    if yaw <= -math.pi / 2:
        yaw += math.pi
    elif yaw > math.pi / 2:
        yaw -= math.pi
    u = np.array([math.cos(yaw), math.sin(yaw)])
    n = np.array([-u[1], u[0]])
    a, b = d @ u, d @ n
    # Percentiles drop stray pixels; the 2..98 span of a uniform spread is 96 % of the full one.
    lo_a, hi_a = np.percentile(a, [2, 98])
    lo_b, hi_b = np.percentile(b, [2, 98])
    centre = mean + u * (lo_a + hi_a) / 2 + n * (lo_b + hi_b) / 2
    return centre, yaw, (float(hi_a - lo_a) / 0.96, float(hi_b - lo_b) / 0.96)


class CameraBrickEstimator:
    """Track one brick of ``colour`` with the robot's camera, in the robot frame.

    Args:
        robot: the robot (any backend): camera frames, odometry, joint states, pan/tilt.
        detector: box detector (:class:`~pgswarm.perception.detector.protocol.BoxDetector`).
        colour: wanted brick colour (red, yellow, green, white).
        hint: rough (x, y) [m] of the wanted brick in the robot frame at construction (picks
            among several bricks of the colour), or None (nearest the waist axis).
        config: the estimator's numbers.

    Use: call :meth:`update` once per control tick (it aims the camera and processes a new
    frame at most every ``period`` s); pass :meth:`estimate` to the skills.
    """

    def __init__(
        self,
        robot: Robot,
        detector: BoxDetector,
        colour: str,
        hint: tuple[float, float] | None = None,
        config: CameraEstimateConfig | None = None,
    ):
        if colour not in _CLASSES:
            raise ConfigError(
                f"unknown brick colour {colour!r}; colours: {choices(_CLASSES)}", None, "colour"
            )
        self.robot = robot
        self.detector = detector
        self.colour = colour
        self.label = _CLASSES.index(colour)
        self.config = config or CameraEstimateConfig()
        self.fix: CameraFix | None = None
        self.fixes = 0
        self.rejected = 0
        self.frames = 0
        self._odom_hint: np.ndarray | None = None
        if hint is not None:
            self._odom_hint = _to_odom(self._odom(), (float(hint[0]), float(hint[1])))
        self._world: np.ndarray | None = None  # (x, y, z, yaw) in the odometry frame
        self._last_stamp = -math.inf
        self._search = 0
        self._search_since = -math.inf
        self._others: list[np.ndarray] = []  # other bricks seen, odometry frame (x, y)
        self._history: deque[tuple[float, tuple[float, float, float]]] = deque(maxlen=64)

    # Public ------------------------------------------------------------------------
    def estimate(self) -> BrickEstimate | None:
        """The brick in the current robot frame (moved by odometry since the last fix), or None
        when it has not been seen yet."""
        if self._world is None:
            return None
        x, y = _from_odom(self._odom(), (float(self._world[0]), float(self._world[1])))
        yaw = half_wrap(float(self._world[3]) - self._odom()[2])
        return BrickEstimate(x, y, float(self._world[2]), yaw)

    def obstacles(self) -> list[tuple[float, float]]:
        """(x, y) [m] in the current robot frame of the other bricks (any colour) seen in the
        last processed frame that showed any, within ``max_range`` of the waist axis."""
        odom = self._odom()
        return [_from_odom(odom, (float(p[0]), float(p[1]))) for p in self._others]

    def update(self, aim: bool = True) -> bool:
        """Aim the camera (if ``aim``) and process the current frame if it is new and at least
        ``period`` s after the last processed one. Returns whether a fix was accepted."""
        odom = self.robot.odometry()
        self._history.append((odom.stamp, odom.pose))
        if aim:
            self.aim()
        if self.robot.time() - self._last_stamp < self.config.period - 1e-9:
            return False  # not due yet: do not even ask for (render) a frame
        frame = self.robot.camera()
        if frame is None or frame.stamp - self._last_stamp < self.config.period - 1e-9:
            return False
        self._last_stamp = frame.stamp
        return self.observe(frame)

    def aim(self) -> None:
        """Point the camera at the estimate (or the hint), else cycle the search poses (each
        held 0.6 s)."""
        target = self.estimate()
        point: tuple[float, float] | None = None
        if target is not None:
            point = (target.x, target.y)
        elif self._odom_hint is not None:
            point = _from_odom(self._odom(), (float(self._odom_hint[0]), float(self._odom_hint[1])))
        if point is not None:
            self.robot.set_pan_tilt(*self.look_at(point))
            return
        now = self.robot.time()
        if now - self._search_since >= 0.6:
            self._search = (self._search + (0 if self._search_since == -math.inf else 1)) % len(
                self.config.search
            )
            self._search_since = now
        self.robot.set_pan_tilt(*self.config.search[self._search])

    def look_at(self, point: tuple[float, float], z: float = _REST_Z) -> tuple[float, float]:
        """(pan, tilt) [rad] that point the camera's optical axis near ``point`` (x, y [m],
        robot frame, height z [m]); tilt at most ``max_tilt``."""
        pivot = np.array([0.0, 0.0, BASE_LINK_Z]) + TOWER_FROM_BASE_LINK + PAN_FROM_TOWER
        pan = math.atan2(point[1] - pivot[1], point[0] - pivot[0])
        lo, hi = PAN_TILT_LIMITS["pan"]
        pan = min(max(pan, lo), hi)
        horizontal = math.hypot(point[0] - pivot[0], point[1] - pivot[1]) - TILT_FROM_PAN[0]
        drop = pivot[2] + TILT_FROM_PAN[2] - z
        tilt = math.atan2(drop, max(horizontal, 1e-3))
        return pan, min(tilt, self.config.max_tilt)

    def observe(self, frame: CameraFrame) -> bool:
        """Process one frame; True when it gave an accepted fix (then the estimate moves to it)."""
        self.frames += 1
        if frame.depth is None:
            return False
        cfg = self.config
        every = [d for d in self.detector.detect(frame.rgb)[0] if d.score >= cfg.min_score]
        dets = [d for d in every if d.label == self.label]
        odom = self._odom_at(frame.stamp)
        if not dets:
            self._see_others(frame, every, odom)
            return False
        predicted = None
        if self._world is not None:
            predicted = _from_odom(odom, (float(self._world[0]), float(self._world[1])))
        elif self._odom_hint is not None:
            predicted = _from_odom(odom, (float(self._odom_hint[0]), float(self._odom_hint[1])))
        best: tuple[float, CameraFix] | None = None
        for det in dets:
            fix = self._fit(frame, det.box, odom)
            if fix is None:
                self.rejected += 1
                continue
            e = fix.estimate
            if math.hypot(e.x - ARM_BASE[0], e.y - ARM_BASE[1]) > cfg.max_range:
                continue
            if predicted is not None:
                cost = math.hypot(e.x - predicted[0], e.y - predicted[1])
                if self._world is not None and cost > cfg.gate:
                    continue
            else:
                cost = math.hypot(e.x - ARM_BASE[0], e.y - ARM_BASE[1])
            if best is None or cost < best[0]:
                best = (cost, fix)
        if best is None:
            self._see_others(frame, every, odom)
            return False
        fix = best[1]
        self.fix = fix
        self.fixes += 1
        e = fix.estimate
        ox, oy = _to_odom(fix.odometry, (e.x, e.y))
        self._world = np.array([ox, oy, e.z, e.yaw + fix.odometry[2]])
        self._see_others(frame, every, odom)
        return True

    # Internals -----------------------------------------------------------------------
    def _see_others(
        self, frame: CameraFrame, dets: Sequence[Detection], odom: tuple[float, float, float]
    ) -> None:
        """Remember where the other bricks are (floor-plane fixes of their boxes)."""
        k = np.asarray(frame.intrinsics, dtype=float)
        h, w = frame.rgb.shape[:2]
        intr = CameraIntrinsics(k[0, 0], k[1, 1], k[0, 2], k[1, 2], w, h)
        rot, pos = camera_in_robot(frame.pan, frame.tilt)
        est = None
        if self._world is not None:
            est = _from_odom(odom, (float(self._world[0]), float(self._world[1])))
        seen: list[np.ndarray] = []
        for d in dets:
            fix = brick_position(d.box, frame.depth, intr, rot, pos)
            if fix is None:
                continue
            x, y = float(fix.position[0]), float(fix.position[1])
            if math.hypot(x - ARM_BASE[0], y - ARM_BASE[1]) > self.config.max_range:
                continue
            if est is not None and math.hypot(x - est[0], y - est[1]) < 0.04:
                continue  # the wanted brick itself
            seen.append(_to_odom(odom, (x, y)))
        if seen:
            self._others = seen

    def _odom(self) -> tuple[float, float, float]:
        return self.robot.odometry().pose

    def _odom_at(self, stamp: float) -> tuple[float, float, float]:
        """Odometry pose recorded nearest ``stamp`` (the current one if none recorded)."""
        if not self._history:
            return self._odom()
        return min(self._history, key=lambda item: abs(item[0] - stamp))[1]

    def _fit(
        self,
        frame: CameraFrame,
        box: tuple[float, float, float, float],
        odom: tuple[float, float, float],
    ) -> CameraFix | None:
        cfg = self.config
        assert frame.depth is not None
        depth = np.asarray(frame.depth, dtype=float)
        hgt, wid = depth.shape
        m = cfg.margin
        c0, r0 = max(0, int(box[0]) - m), max(0, int(box[1]) - m)
        c1, r1 = min(wid, math.ceil(box[2]) + m + 1), min(hgt, math.ceil(box[3]) + m + 1)
        if c1 - c0 < 3 or r1 - r0 < 3:
            return None
        k = np.asarray(frame.intrinsics, dtype=float)
        rot, pos = camera_in_robot(frame.pan, frame.tilt)
        d = depth[r0:r1, c0:c1]
        vv, uu = np.mgrid[r0:r1, c0:c1]
        xc = (uu - k[0, 2]) / k[0, 0] * d
        yc = (vv - k[1, 2]) / k[1, 1] * d
        pts = np.stack([xc, yc, d], axis=-1) @ rot.T + pos  # (h, w, 3) robot frame
        valid = (d > 0) & np.isfinite(d)
        top = valid & (pts[..., 2] >= cfg.top_band[0]) & (pts[..., 2] <= cfg.top_band[1])
        mask = top & colour_mask(frame.rgb[r0:r1, c0:c1], self.colour, cfg)
        count, labels, stats, _ = cv2.connectedComponentsWithStats(
            mask.astype(np.uint8), connectivity=8
        )
        if count < 2:
            return None
        blob = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
        if stats[blob, cv2.CC_STAT_AREA] < cfg.min_pixels:
            return None
        x, y, w, h = (int(stats[blob, i]) for i in range(4))
        b = cfg.border
        if c0 + x < b or r0 + y < b or c0 + x + w > wid - b or r0 + y + h > hgt - b:
            return None
        sel = labels == blob
        xy = pts[sel][:, :2]
        centre, yaw, extents = fit_brick_top(xy, d[sel] ** 2)
        tol = cfg.extent_tolerance
        if abs(extents[0] - BRICK_SIZE[1]) > tol or abs(extents[1] - BRICK_SIZE[0]) > tol:
            return None
        est = BrickEstimate(float(centre[0]), float(centre[1]), _REST_Z, yaw)
        return CameraFix(est, odom, frame.stamp, int(sel.sum()), extents)


def _to_odom(pose: tuple[float, float, float], p: tuple[float, float]) -> np.ndarray:
    """Robot-frame point p at odometry pose ``pose`` -> odometry frame (2,) [m]."""
    return np.array(to_world(pose, p))


def _from_odom(pose: tuple[float, float, float], p: tuple[float, float]) -> tuple[float, float]:
    """Odometry-frame point p -> robot frame at odometry pose ``pose`` [m]."""
    return to_local(pose, p)
