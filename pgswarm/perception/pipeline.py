"""The perception tick shared by the twin and real robots.

Every tick: the wheel-odometry increment since the previous tick moves the pose filter
(:class:`~pgswarm.perception.localization.PoseFilter`). When a *new* camera frame has arrived:
AprilTags are detected, the camera pose is estimated from the tags the map knows
(:func:`~pgswarm.perception.tag_pose.estimate_camera_pose`), turned into a robot pose fix through
the camera chain at the frame's pan/tilt (:func:`~pgswarm.perception.extrinsics.
robot_pose_from_camera`) and fused; brick boxes (from a detector, or given) are turned into world
positions with the aligned depth (:func:`~pgswarm.perception.brick_localization.brick_position`)
using the camera pose that the filtered robot pose and the extrinsics give.

With a gyro reading (:class:`~pgswarm.robot.Imu`) the heading increment comes from the gyro, and
a :class:`~pgswarm.perception.slip.SlipDetector` (odometry vs gyro, bumper, tag fixes) decides
whether the odometry's translation is trusted; the tick reports the slip flag.

It knows :class:`~pgswarm.robot.CameraFrame`, :class:`~pgswarm.robot.Odometry` and
:class:`~pgswarm.robot.Imu` only, never the backend that produced them.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from pgswarm.core.geometry import wrap
from pgswarm.errors import PgswarmError
from pgswarm.perception.apriltag import TagDetector
from pgswarm.perception.brick_localization import BrickFix, brick_position
from pgswarm.perception.camera import CameraIntrinsics
from pgswarm.perception.detector.boxes import Detection
from pgswarm.perception.detector.protocol import BoxDetector
from pgswarm.perception.extrinsics import camera_in_robot, robot_pose_from_camera
from pgswarm.perception.localization import LocalizationConfig, PoseFilter, relative_motion
from pgswarm.perception.slip import SlipConfig, SlipDetector
from pgswarm.perception.tag_map import TagMap
from pgswarm.perception.tag_pose import estimate_camera_pose
from pgswarm.robot import CameraFrame, Imu, Odometry, check_imu
from pgswarm.scenario import BRICK_COLORS

__all__ = [
    "TWIN_LOCALIZATION",
    "FrameBrick",
    "PerceptionPipeline",
    "PerceptionTick",
    "PipelineConfig",
    "camera_pose_in_world",
    "intrinsics_of",
]


TWIN_LOCALIZATION = LocalizationConfig(
    trans_per_m=0.05,
    yaw_per_m=0.2,
    yaw_per_rad=0.1,
    fix_position_std=0.01,
    fix_yaw_std=float(np.radians(0.75)),
)
"""Filter noise for the twin's camera and wheels: tag fixes measured at ~1 cm / ~0.5 deg RMS at
0.5-2 m (320x240, 12 cm tags), odometry drift ~2 cm/m and ~0.05 rad/m + 0.02 rad/rad (the
std per metre / radian is set above these so that the filter does not over-trust the wheels)."""


@dataclass(frozen=True)
class PipelineConfig:
    """Tuning of the perception tick.

    max_reprojection_px: largest RMS tag-corner reprojection error of a fix [px];
    reject_ambiguous: drop single-tag fixes whose planar flip reprojects nearly as well;
    max_tag_range: ignore fixes whose camera is farther than this from the nearest tag used [m];
    fix_std_per_m: fix standard deviations grow with the range to the tags: (position [m/m],
    yaw [rad/m]) added to the filter's configured fix noise per metre of range;
    min_score: smallest detector score of a brick; depth_tolerance: see
    :func:`~pgswarm.perception.brick_localization.brick_position` [m]; edge_margin_px: boxes
    closer than this to the image border are dropped [px] (a brick cut by the border has a box
    whose centre is not its centre's projection: 1.5-4 cm errors in the twin).
    """

    max_reprojection_px: float = 2.0
    reject_ambiguous: bool = True
    max_tag_range: float = 3.0
    fix_std_per_m: tuple[float, float] = (0.005, float(np.radians(0.25)))
    min_score: float = 0.5
    depth_tolerance: float = 0.05
    edge_margin_px: float = 1.0


@dataclass(frozen=True)
class FrameBrick:
    """A brick detected in one frame and placed in the world: colour (a BRICK_COLORS name),
    detector score, box (x0, y0, x1, y1) [px], position (3,) world [m], range_m [m] from the
    camera, source ('floor'/'depth'). (What a brick source reports to the skills, with a stable
    handle, is :class:`pgswarm.core.bricks.BrickObservation`.)"""

    color: str
    score: float
    box: tuple[float, float, float, float]
    position: np.ndarray
    range_m: float
    source: str


@dataclass(frozen=True)
class PerceptionTick:
    """What one tick produced.

    stamp: time [s]; pose: (3,) filtered x, y [m], yaw [rad]; std: (3,) its standard deviations;
    new_frame: a camera frame was processed; tags: ids detected and known to the map;
    fix: (3,) the robot pose fix of this frame, or None; fix_accepted: the filter took it;
    bricks: the bricks detected in this frame (empty without a new frame);
    slip: the wheels were judged slipping this tick (their translation distrusted; dropped while
    the base is stuck, :attr:`PerceptionPipeline.stuck`).
    """

    stamp: float
    pose: np.ndarray
    std: np.ndarray
    new_frame: bool = False
    tags: tuple[int, ...] = ()
    fix: np.ndarray | None = None
    fix_accepted: bool = False
    bricks: tuple[FrameBrick, ...] = field(default_factory=tuple)
    slip: bool = False


def intrinsics_of(frame: CameraFrame) -> CameraIntrinsics:
    """The frame's (3, 3) camera matrix as :class:`CameraIntrinsics` (image size from rgb)."""
    k = np.asarray(frame.intrinsics, dtype=float)
    if k.shape != (3, 3):
        raise PgswarmError(f"camera frame intrinsics must be a (3, 3) matrix, got {k.shape}")
    h, w = frame.rgb.shape[:2]
    return CameraIntrinsics(float(k[0, 0]), float(k[1, 1]), float(k[0, 2]), float(k[1, 2]), w, h)


def camera_pose_in_world(
    pose: np.ndarray, pan: float, tilt: float
) -> tuple[np.ndarray, np.ndarray]:
    """Optical camera pose from a planar robot pose (x [m], y [m], yaw [rad]) and the tower
    angles [rad]: (R (3, 3) world <- optical camera, position (3,) [m])."""
    r_rc, p_rc = camera_in_robot(pan, tilt)
    c, s = np.cos(pose[2]), np.sin(pose[2])
    r_wr = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return r_wr @ r_rc, np.array([pose[0], pose[1], 0.0]) + r_wr @ p_rc


class PerceptionPipeline:
    """One robot's perception: localisation and brick positions from frames and odometry.

    tag_map: the arena's tags; initial_pose: (3,) x, y [m], yaw [rad] where the robot starts
    (its odometry's origin is wherever the backend started it); initial_std: (3,) [m, m, rad];
    tag_detector: a :class:`TagDetector` (one is made when None); brick_detector: a
    :class:`~pgswarm.perception.detector.protocol.BoxDetector` that finds brick boxes in each new
    frame (None: bricks only from boxes passed to :meth:`tick`);
    config / localization: tuning (localization None: :data:`TWIN_LOCALIZATION`);
    slip: thresholds of the wheel-slip detector (used when ticks bring a gyro or bumper).
    """

    name = "camera"

    def __init__(
        self,
        tag_map: TagMap,
        initial_pose: np.ndarray,
        initial_std: np.ndarray | None = None,
        tag_detector: TagDetector | None = None,
        brick_detector: BoxDetector | None = None,
        config: PipelineConfig | None = None,
        localization: LocalizationConfig | None = None,
        slip: SlipConfig | None = None,
    ):
        self.tag_map = tag_map
        self.config = config or PipelineConfig()
        self.filter = PoseFilter(
            np.asarray(initial_pose, float), initial_std, localization or TWIN_LOCALIZATION
        )
        self.tag_detector = tag_detector or TagDetector()
        self.brick_detector = brick_detector
        self._odom: np.ndarray | None = None
        self._odom_stamp: float | None = None
        self._frame_stamp: float | None = None
        self.slip_detector = SlipDetector(slip)
        self._imu: Imu | None = None
        self._gyro_total = 0.0  # gyro yaw integrated since the first reading [rad]
        self._gyro_used = 0.0  # ... of which the filter has used [rad]

    def describe(self) -> dict[str, object]:
        """What a result file records about this perception option."""
        return {
            "perception": self.name,
            "brick_detector": None
            if self.brick_detector is None
            else type(self.brick_detector).__name__,
            "config": {
                "max_reprojection_px": self.config.max_reprojection_px,
                "reject_ambiguous": self.config.reject_ambiguous,
            },
        }

    @property
    def pose(self) -> np.ndarray:
        """(3,) current estimate x, y [m], yaw [rad]."""
        return self.filter.mean.copy()

    @property
    def slipping(self) -> bool:
        """The wheels were judged slipping at the last tick."""
        return self.slip_detector.slipping

    @property
    def stuck(self) -> bool:
        """The base was judged stuck (pushing against something) at the last tick."""
        return self.slip_detector.stuck

    @property
    def slip_count(self) -> int:
        """Slip episodes detected so far (rising edges of :attr:`slipping`)."""
        return self.slip_detector.count

    @property
    def last_odometry(self) -> np.ndarray | None:
        """(3,) the odometry pose of the last tick [m, m, rad] (a copy), None before the first."""
        return None if self._odom is None else self._odom.copy()

    @property
    def frame_stamp(self) -> float | None:
        """Stamp of the last frame processed [s], None before the first."""
        return self._frame_stamp

    def restore_state(self, last_odometry: np.ndarray | None, frame_stamp: float | None) -> None:
        """Put the pipeline's tick state back as recorded: the odometry pose (3,) of its last
        tick [m, m, rad] (None: none yet) and the stamp of its last frame [s] (None: none)
        (the filter's own state: :meth:`PoseFilter.restore`)."""
        self._odom = None if last_odometry is None else np.array(last_odometry, dtype=float)
        self._frame_stamp = None if frame_stamp is None else float(frame_stamp)

    def _gyro_increment(self, imu: Imu | None) -> float | None:
        """Gyro yaw since the previous tick [rad] (None without a gyro): the on-board yaw's
        change when the readings carry one, else the trapezoid of the rates; a tick without a
        new sample gets 0 and the next one catches up."""
        if imu is None:
            return None
        check_imu(imu)
        last = self._imu
        if last is not None and imu.stamp > last.stamp:
            if imu.yaw is not None and last.yaw is not None:
                self._gyro_total += wrap(imu.yaw - last.yaw)
            else:
                self._gyro_total += 0.5 * (imu.yaw_rate + last.yaw_rate) * (imu.stamp - last.stamp)
        if last is None or imu.stamp > last.stamp:
            self._imu = imu
        if last is None:
            return None
        out = self._gyro_total - self._gyro_used
        self._gyro_used = self._gyro_total
        return out

    def tick(
        self,
        odometry: Odometry,
        frame: CameraFrame | None,
        boxes: Sequence[Detection] | None = None,
        imu: Imu | None = None,
        bumper: Sequence[bool] | None = None,
    ) -> PerceptionTick:
        """Predict with the odometry increment (heading from the gyro when ``imu`` is given;
        translation distrusted while the wheels slip, dropped while the base is stuck); process ``frame`` if it is new (its stamp
        differs from the last one processed). boxes: brick boxes for this frame (overrides the
        detector; for ground-truth boxes in measurements); imu: the newest gyro reading;
        bumper: the bumper switches (left, centre, right) pressed now."""
        odom = np.asarray(odometry.pose, dtype=float)
        gyro_yaw = self._gyro_increment(imu)
        slipping = False
        if self._odom is not None:
            motion = relative_motion(self._odom, odom)
            last = odometry.stamp if self._odom_stamp is None else self._odom_stamp
            dt = max(0.0, odometry.stamp - last)
            if imu is not None or bumper is not None:
                slipping = self.slip_detector.update(
                    (float(motion[0]), float(motion[1]), float(motion[2])),
                    gyro_yaw,
                    dt,
                    bool(bumper is not None and any(bumper)),
                )
            self.filter.predict(
                motion,
                gyro_yaw=gyro_yaw,
                dt=dt,
                slip=slipping,
                stuck=self.slip_detector.stuck,
            )
        self._odom = odom
        self._odom_stamp = float(odometry.stamp)
        if frame is None or frame.stamp == self._frame_stamp:
            return PerceptionTick(odometry.stamp, self.pose, self.filter.std, slip=slipping)
        self._frame_stamp = frame.stamp
        k = intrinsics_of(frame)
        fix, tags = self.pose_fix(frame, k)
        accepted = False
        if fix is not None:
            if imu is not None or bumper is not None:
                claim = self.slip_detector.fix((float(fix[0][0]), float(fix[0][1])))
                if claim is not None:
                    # The wheels' claim since the last fix was slip: the estimate may be off by
                    # that much, so the fix is not gated away.
                    self.filter.inflate(claim)
                slipping = self.slip_detector.slipping
            accepted = self.filter.update(fix[0], fix[1])
        bricks = self.bricks(frame, k, boxes)
        return PerceptionTick(
            stamp=frame.stamp,
            pose=self.pose,
            std=self.filter.std,
            new_frame=True,
            tags=tags,
            fix=None if fix is None else fix[0],
            fix_accepted=accepted,
            bricks=bricks,
            slip=slipping,
        )

    def pose_fix(
        self, frame: CameraFrame, intrinsics: CameraIntrinsics | None = None
    ) -> tuple[tuple[np.ndarray, np.ndarray] | None, tuple[int, ...]]:
        """The robot pose fix of one frame: ((3,) pose, (3,) std) or None, and the tag ids seen.

        None when no known tag is seen, the reprojection error is too large, the single-tag
        solution is ambiguous (with ``reject_ambiguous``) or the tags are too far.
        """
        k = intrinsics or intrinsics_of(frame)
        detections = self.tag_detector.detect(frame.rgb)
        estimate = estimate_camera_pose(detections, self.tag_map, k)
        if estimate is None:
            return None, ()
        cfg = self.config
        if estimate.reprojection_px > cfg.max_reprojection_px or (
            cfg.reject_ambiguous and estimate.ambiguous
        ):
            return None, estimate.tags
        centres = np.array([self.tag_map.corners[t].mean(axis=0) for t in estimate.tags])
        tag_range = float(np.min(np.linalg.norm(centres - estimate.position, axis=1)))
        if tag_range > cfg.max_tag_range:
            return None, estimate.tags
        pose = robot_pose_from_camera(estimate.rotation, estimate.position, frame.pan, frame.tilt)
        lc = self.filter.config
        std = np.array(
            [
                lc.fix_position_std + cfg.fix_std_per_m[0] * tag_range,
                lc.fix_position_std + cfg.fix_std_per_m[0] * tag_range,
                lc.fix_yaw_std + cfg.fix_std_per_m[1] * tag_range,
            ]
        )
        return (pose, std), estimate.tags

    def bricks(
        self,
        frame: CameraFrame,
        intrinsics: CameraIntrinsics | None = None,
        boxes: Sequence[Detection] | None = None,
        camera_pose: tuple[np.ndarray, np.ndarray] | None = None,
    ) -> tuple[FrameBrick, ...]:
        """World positions of the bricks in one frame.

        boxes: given boxes (None: the brick detector's, or none without one); camera_pose:
        (R world <- optical camera, position [m]) to use instead of the filtered pose's.
        """
        k = intrinsics or intrinsics_of(frame)
        if boxes is None:
            if self.brick_detector is None:
                return ()
            boxes = self.brick_detector.detect(frame.rgb[None])[0]
        if camera_pose is None:
            camera_pose = camera_pose_in_world(self.filter.mean, frame.pan, frame.tilt)
        r_wc, p_wc = camera_pose
        margin = self.config.edge_margin_px
        out = []
        for det in boxes:
            if det.score < self.config.min_score:
                continue
            x0, y0, x1, y1 = det.box
            if x0 < margin or y0 < margin or x1 > k.width - margin or y1 > k.height - margin:
                continue
            fix: BrickFix | None = brick_position(
                det.box, frame.depth, k, r_wc, p_wc, tolerance=self.config.depth_tolerance
            )
            if fix is None:
                continue
            color = BRICK_COLORS[det.label] if 0 <= det.label < len(BRICK_COLORS) else "unknown"
            out.append(
                FrameBrick(
                    color=color,
                    score=float(det.score),
                    box=tuple(float(v) for v in det.box),  # type: ignore[arg-type]
                    position=fix.position,
                    range_m=fix.range_m,
                    source=fix.source,
                )
            )
        return tuple(out)
