"""The twin's ground-truth perception levels: ``truth`` (exact) and ``oracle`` (fitted noise).

Both read ground truth only through the TwinRobot's explicitly named accessors
(``oracle_pose``, ``oracle_brick``) and implement the :class:`~pgswarm.core.bricks.PoseSource`
and :class:`~pgswarm.core.bricks.BrickSource` protocols that :class:`pgswarm.skills.RobotSkills`
takes.

- ``truth`` (:class:`TruthPose`, :class:`TruthBricks`): the true pose and every brick's true
  pose, no noise. For debugging and for tests that mean ground truth.
- ``oracle`` (:class:`OraclePose`, :class:`OracleBricks`): ground truth plus the noise model
  fitted from the camera pipeline (:class:`~pgswarm.perception.oracle.NoiseModel`, by default
  ``pgswarm/perception/noise_model.yaml``), applied as it was fitted:

  * pose: a first-order Gauss-Markov error per axis (x, y, yaw) with the model's standard
    deviations and correlation time (fitted: 5.4 s), i.e. a slowly varying error, not white
    noise per tick; drawn from its stationary distribution at the first call and advanced by
    the simulated time between calls (:meth:`OraclePerception.pose
    <pgswarm.perception.oracle.OraclePerception.pose>`);
  * bricks, per camera frame (:data:`FRAME_PERIOD`, the 5 Hz the model was measured at):
    each brick's camera range (camera centre to brick centre) picks its band; in a band it is
    missed with the band's miss rate, else its horizontal position gets the band's Gaussian
    error per axis, seen relative to the robot and placed in the world through the robot's
    noisy pose estimate, as the camera pipeline does. Fresh noise every frame (the model's
    brick error is per view: no correlation time was fitted). Frames pass whether or not the
    source is asked: asked after k frames, a brick is missed only if missed in all k
    (miss_rate ** k, at its current range). A missed brick, or one beyond
    the farthest band (2 m fitted), is not refreshed: its last report stands for :data:`KEEP`
    seconds, as the camera pipeline's tracks do, then it is dropped; one never reported is
    unknown. Nearer than the first band (0.4 m: only a brick lifted or held, the camera sits
    ~0.47 m up) the model has no data: such a brick is reported every frame with the first
    band's error and never missed (the camera keeps it through its grasp session);
  * what the model does not describe is exact: brick height and yaw, colours (never
    confused), no false positives, no field-of-view cut (RobotSkills applies ``sense_range``
    and ``fov`` at every level), and no separate grasp-estimate term: :meth:`OracleBricks.
    estimate` is the true robot-frame pose plus the same frame's horizontal error (the band
    at its range, the nearest band when outside them; never missed: the camera's grasp
    session keeps looking at the brick).

Every robot draws its own noise from ``(world seed, robot index)``: the same seed gives the
same noise, bit for bit. :func:`noise_label` names the model file and its sha256 for result
files.
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from pgswarm.core.bricks import BrickEstimate, BrickObservation, PerceptionLevel
from pgswarm.core.geometry import wrap
from pgswarm.perception.extrinsics import camera_in_robot
from pgswarm.perception.oracle import NOISE_MODEL_PATH, NoiseModel, OraclePerception

if TYPE_CHECKING:  # annotations only: the hardware world's oracle level runs these
    # sources on its DDS robots' ground-truth accessors, without MuJoCo
    from pgswarm.sim.twin_robot import TwinRobot

__all__ = [
    "FRAME_PERIOD",
    "KEEP",
    "BrickFrameNoise",
    "OracleBricks",
    "OraclePose",
    "TruthBricks",
    "TruthPose",
    "camera_position",
    "load_noise_model",
    "noise_label",
    "oracle_sources",
]

FRAME_PERIOD = 0.2
"""Camera frame period [s] the brick noise is drawn at (the fit's camera ran at 5 Hz)."""

KEEP = 30.0
"""A report not refreshed (missed, or beyond the farthest band) is kept this long [s], then
dropped: the camera pipeline's track memory (CameraPerceptionConfig.keep)."""

_POSE_STREAM = 2_000_003  # SeedSequence words that keep the oracle's streams apart
_BRICK_STREAM = 2_000_004


def noise_label(path: str | Path | None = None) -> str:
    """'noise model <file name> sha256:<first 12 hex>' of a noise model file (None: shipped)."""
    path = NOISE_MODEL_PATH if path is None else Path(path)
    digest = hashlib.sha256(path.read_bytes()).hexdigest()[:12]
    return f"noise model {path.name} sha256:{digest}"


def load_noise_model(path: str | Path | None = None) -> tuple[NoiseModel, str]:
    """(model, :func:`noise_label`) of a noise model file (None: the shipped one). Raises
    ConfigError naming the file and key when it is invalid."""
    model = NoiseModel.load(path)
    return model, noise_label(path)


class BrickFrameNoise:
    """The model's per-frame brick noise for one robot.

    :meth:`draw` gives, for the frame that contains ``stamp`` [s], a miss flag and an (x, y)
    error [m] per brick index from its camera range [m]; the draws of a frame are made once
    (the first call in it) for ``count`` bricks, so they depend neither on how often nor on
    which bricks are asked for.
    """

    def __init__(
        self,
        model: NoiseModel,
        seed: int | tuple[int, ...] | list[int],
        count: int,
        frame_period: float = FRAME_PERIOD,
    ):
        self.model = model
        self.count = count
        self.frame_period = frame_period
        self._rng = np.random.default_rng(seed)
        self._frame: int | None = None
        self.elapsed = 1  # camera frames since the previous frame drawn (1: the next one)
        self._uniform = np.zeros(count)
        self._normal = np.zeros((count, 2))

    def frame(self, stamp: float) -> int:
        """The frame index of ``stamp`` [s]."""
        return math.floor(stamp / self.frame_period + 1e-9)

    def new_frame(self, stamp: float) -> bool:
        """Advance to the frame of ``stamp`` [s] (its draws made now); True when it was not the
        current one."""
        k = self.frame(stamp)
        if k == self._frame:
            return False
        self.elapsed = 1 if self._frame is None else max(1, min(k - self._frame, 1000))
        self._frame = k
        self._uniform = self._rng.random(self.count)
        self._normal = self._rng.standard_normal((self.count, 2))
        return True

    def draw(self, index: int, range_m: float, nearest: bool = False) -> tuple[bool, np.ndarray]:
        """(missed, (2,) horizontal error [m]) of brick ``index`` at camera range ``range_m``
        [m] in the current frame (call :meth:`new_frame` first). Missed means missed in every
        frame :attr:`elapsed` since the last one drawn (miss_rate ** elapsed: the camera runs
        whether or not anyone asks; those frames are taken at the current range). Outside every
        band: missed, no error, unless ``nearest``: then the nearest band's error and never
        missed."""
        band = self.model.band(range_m)
        if band is None:
            if not nearest:
                return True, np.zeros(2)
            bands = self.model.bricks
            band = bands[0] if range_m < bands[0].low else bands[-1]
            return False, band.position_std * self._normal[index]
        missed = bool(self._uniform[index] < band.miss_rate**self.elapsed)
        return missed, band.position_std * self._normal[index]


def camera_position(robot: TwinRobot) -> np.ndarray:
    """(3,) the camera centre in the robot frame [m], at the tower's present pan and tilt."""
    joints = robot.joint_states().position
    return camera_in_robot(joints["pan"], joints["tilt"])[1]


def _range(camera: np.ndarray, local: np.ndarray) -> float:
    """Camera centre (3,) to a robot-frame point (3+,) [m]."""
    return float(np.linalg.norm(np.asarray(local[:3], float) - camera))


# ------------------------------------------------------------------------------- truth


class TruthPose:
    """TRUTH pose source: the robot's true planar pose (TwinRobot.oracle_pose), no noise."""

    perception: PerceptionLevel = "truth"

    def __init__(self, robot: TwinRobot):
        self.robot = robot

    def pose(self) -> tuple[float, float, float]:
        """True (x [m], y [m], yaw [rad])."""
        x, y, yaw = self.robot.oracle_pose()
        return (float(x), float(y), float(yaw))


class TruthBricks:
    """TRUTH brick source: every brick's true pose (TwinRobot.oracle_brick), cached per tick.

    handles are indices into ``names`` (the scene's brick names).
    """

    perception: PerceptionLevel = "truth"

    def __init__(self, robot: TwinRobot, names: list[str]):
        self.robot = robot
        self.names = names
        self.colours = [robot.scene.bricks[n].color for n in names]
        self._stamp = -1.0
        self._cache: list[BrickObservation] = []

    def observe(self) -> list[BrickObservation]:
        """All bricks, true poses (RobotSkills applies range and field of view)."""
        now = self.robot.time()
        if now != self._stamp:
            x, y, yaw = (float(v) for v in self.robot.oracle_pose())
            c, s = math.cos(yaw), math.sin(yaw)
            out = []
            for i, name in enumerate(self.names):
                local = self.robot.oracle_brick(name)
                wx = x + c * float(local[0]) - s * float(local[1])
                wy = y + s * float(local[0]) + c * float(local[1])
                out.append(
                    BrickObservation(
                        i, self.colours[i], wx, wy, float(local[2]), BrickEstimate.from_array(local)
                    )
                )
            self._cache, self._stamp = out, now
        return self._cache

    def estimate(self, handle: int) -> BrickEstimate | None:
        """True robot-frame pose of brick ``handle`` now (None for an unknown handle)."""
        if not 0 <= handle < len(self.names):
            return None
        return BrickEstimate.from_array(self.robot.oracle_brick(self.names[handle]))

    def begin_grasp(self, handle: int) -> None:
        """No-op: the truth needs no camera held on the brick."""

    def end_grasp(self) -> None:
        """No-op (see :meth:`begin_grasp`)."""


# ------------------------------------------------------------------------------ oracle


class OraclePose:
    """ORACLE pose source: the true pose plus the model's Gauss-Markov error (module doc).

    model: the noise model (None: the shipped one); seed: this robot's noise seed.
    """

    perception: PerceptionLevel = "oracle"

    def __init__(
        self,
        robot: TwinRobot,
        model: NoiseModel | None = None,
        seed: int | tuple[int, ...] = 0,
    ):
        self.robot = robot
        self.noise = OraclePerception(model, seed=seed)
        self._stamp: float | None = None
        self._pose = np.zeros(3)

    @property
    def model(self) -> NoiseModel:
        """The noise model in use."""
        return self.noise.noise

    def error(self) -> np.ndarray:
        """(3,) the error now: estimate minus truth, x, y [m], yaw [rad] (wrapped)."""
        est = np.array(self.pose())
        true = np.asarray(self.robot.oracle_pose(), float)
        out = est - true
        out[2] = wrap(float(out[2]))
        return out

    def pose(self) -> tuple[float, float, float]:
        """Estimate (x [m], y [m], yaw [rad]): truth plus the error advanced to now."""
        now = self.robot.time()
        if now != self._stamp:
            self._pose = self.noise.pose(np.asarray(self.robot.oracle_pose(), float), now)
            self._stamp = now
        x, y, yaw = self._pose
        return (float(x), float(y), float(yaw))


class OracleBricks:
    """ORACLE brick source: true bricks with the model's per-frame misses and position error,
    placed in the world through ``pose``'s estimate (module doc). handles are indices into
    ``names`` (the scene's brick names); cached per tick.
    """

    perception: PerceptionLevel = "oracle"

    def __init__(
        self,
        robot: TwinRobot,
        names: list[str],
        pose: OraclePose,
        seed: int | tuple[int, ...] = 0,
        frame_period: float = FRAME_PERIOD,
        keep: float = KEEP,
    ):
        self.robot = robot
        self.names = names
        self.pose_source = pose
        self.colours = [robot.scene.bricks[n].color for n in names]
        self.noise = BrickFrameNoise(pose.model, seed, len(names), frame_period)
        # per brick: world (x, y, z [m], yaw [rad]) as last reported, or None (never / out of range)
        self._reports: list[np.ndarray | None] = [None] * len(names)
        self._refreshed = np.full(len(names), -math.inf)  # time of each brick's last report [s]
        self.keep = keep
        self._stamp = -1.0
        self._cache: list[BrickObservation] = []

    def _refresh(self, now: float) -> None:
        """A new frame at ``now`` [s]: re-report every brick seen in it (module doc)."""
        ex, ey, eyaw = self.pose_source.pose()
        c, s = math.cos(eyaw), math.sin(eyaw)
        camera = camera_position(self.robot)
        near = self.noise.model.bricks[0].low
        for i, name in enumerate(self.names):
            local = self.robot.oracle_brick(name)
            range_m = _range(camera, local)
            missed, err = self.noise.draw(i, range_m, nearest=range_m < near)
            if missed:  # missed, or beyond the farthest band: the last report stands a while
                if now - self._refreshed[i] > self.keep:
                    self._reports[i] = None
                continue
            self._refreshed[i] = now
            lx, ly = float(local[0]) + float(err[0]), float(local[1]) + float(err[1])
            self._reports[i] = np.array(
                [
                    ex + c * lx - s * ly,
                    ey + s * lx + c * ly,
                    float(local[2]),
                    eyaw + float(local[3]),
                ]
            )

    def observe(self) -> list[BrickObservation]:
        """The bricks reported (last report of each), robot-frame poses from the current pose
        estimate (RobotSkills applies range and field of view)."""
        now = self.robot.time()
        if now != self._stamp:
            if self.noise.new_frame(now):
                self._refresh(now)
            ex, ey, eyaw = self.pose_source.pose()
            c, s = math.cos(eyaw), math.sin(eyaw)
            out = []
            for i, rep in enumerate(self._reports):
                if rep is None:
                    continue
                dx, dy = float(rep[0]) - ex, float(rep[1]) - ey
                local = BrickEstimate(
                    c * dx + s * dy, -s * dx + c * dy, float(rep[2]), wrap(float(rep[3]) - eyaw)
                )
                out.append(
                    BrickObservation(
                        i, self.colours[i], float(rep[0]), float(rep[1]), float(rep[2]), local
                    )
                )
            self._cache, self._stamp = out, now
        return self._cache

    def estimate(self, handle: int) -> BrickEstimate | None:
        """Robot-frame pose of brick ``handle`` now: truth plus this frame's horizontal error
        (module doc), or None for an unknown handle."""
        if not 0 <= handle < len(self.names):
            return None
        now = self.robot.time()
        if self.noise.new_frame(now):
            self._refresh(now)
        local = self.robot.oracle_brick(self.names[handle])
        range_m = _range(camera_position(self.robot), local)
        _, err = self.noise.draw(handle, range_m, nearest=True)
        return BrickEstimate(
            float(local[0]) + float(err[0]),
            float(local[1]) + float(err[1]),
            float(local[2]),
            float(local[3]),
        )

    def begin_grasp(self, handle: int) -> None:
        """No-op: the oracle's estimates need no camera held on the brick."""

    def end_grasp(self) -> None:
        """No-op (see :meth:`begin_grasp`)."""

    def describe(self) -> dict[str, Any]:
        """What a result file may record about this source."""
        return {"perception": self.perception, "frame_period_s": self.noise.frame_period}


def oracle_sources(
    robot: TwinRobot,
    names: list[str],
    seed: int,
    index: int,
    model: NoiseModel | None = None,
) -> tuple[OraclePose, OracleBricks]:
    """The oracle pose and brick sources of robot ``index`` of a world seeded ``seed``: its
    own noise streams, derived from (seed, index)."""
    pose = OraclePose(robot, model, seed=(seed, index, _POSE_STREAM))
    return pose, OracleBricks(robot, names, pose, seed=(seed, index, _BRICK_STREAM))
