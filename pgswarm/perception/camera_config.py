"""The numbers of one robot's camera perception (:class:`CameraPerceptionConfig`), validated on
construction; shared by the camera sources and their parts (gaze, brick tracks, grasp session).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from pgswarm.errors import ConfigError
from pgswarm.perception.grasp_estimate import CameraEstimateConfig
from pgswarm.perception.localization import LocalizationConfig
from pgswarm.perception.pipeline import PipelineConfig

__all__ = ["CameraPerceptionConfig"]


@dataclass(frozen=True)
class CameraPerceptionConfig:
    """Numbers of one robot's camera perception (what they do: the docs of
    :mod:`~pgswarm.perception.camera_sources`, :mod:`~pgswarm.perception.gaze`,
    :mod:`~pgswarm.perception.brick_tracker` and :mod:`~pgswarm.perception.grasp_session`).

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
    not floor bricks [m]; session_idle: a safety timeout: a grasp session that ``end_grasp()``
    never ended ends this long after its ``begin_grasp()`` or last ``estimate()`` [s];
    session_glance_after: during a grasp session, a tag glance when no tag fix
    was accepted for this long [s]; footprint: the pose estimate keeps the base's centre this
    far inside the arena walls [m] (Kobuki radius 0.178, less a margin); lost_after: with no
    tag fix accepted for this long [s] the filter's std is widened to at least ``lost_std``
    (x [m], y [m], yaw [rad]) and, away from the rows, the pan sweeps as at the start;
    empty_gap, open_gap: finger gaps [m] between which a brick is held;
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
