"""Randomised pick-and-place trials in the twin: the grasp-success benchmark's engine.

This module is a runner: it wires the twin (:mod:`pgswarm.sim`) to the arm skills
(:mod:`pgswarm.grasp.skills`), which themselves know only :class:`pgswarm.robot.Robot`.

One trial (seeded by ``(seed, index)``): one robot at rest in the field; a target brick of a random
colour at a random position (within the arm's reach, in front of the robot) and yaw; 0-2
neighbouring bricks near it; randomised lighting; a random place point within reach. The robot
runs :class:`~pgswarm.grasp.skills.Pick` (approach, pre-grasp, grasp, lift, carry pose), holds
the brick for ``hold`` seconds, :class:`~pgswarm.grasp.skills.Place` and
:class:`~pgswarm.grasp.skills.Retreat`.

Perception: ``truth`` gives the skills the true brick pose (plus optional ``oracle_noise``);
``oracle`` the true pose plus the noise model fitted from the camera pipeline (the horizontal
error of the band at the brick's camera range, redrawn every camera frame, as
:meth:`pgswarm.sim.oracle_sources.OracleBricks.estimate`; the model has no brick-yaw term),
plus optional ``oracle_noise``; ``camera``
gives them :class:`~pgswarm.perception.grasp_estimate.CameraBrickEstimator` (detector + depth +
odometry, the robot interface only): the arm first moves to the carry pose on the side away from
the brick, the camera looks until two fixes (at most 3 s), and the estimator is updated every
control tick of the skills; the trial tells it the target's colour and a rough position (truth
plus ``hint_noise``) to choose among same-coloured bricks, and the approach avoids the other
bricks where the camera saw them. Criteria and failure modes are the same for both.

Success criteria (all must hold; :data:`CRITERIA` states them for reports):
1. the pick succeeds (the fingers close on the brick, within ``attempts`` tries);
2. the brick is held through lift and hold: at the end of the hold its centre is at least
   ``held_height`` above the floor and the fingers still report it;
3. after release the brick rests on the floor (centre height within 5 mm of 9.6 mm, tilt
   below 10 deg) with its centre within ``place_tolerance`` of the place point;
4. no neighbouring brick moved more than ``disturb_tolerance``.
Failure modes, first that applies: ``ik_failed``, ``missed``, ``slipped``, ``collided``,
``placed_out_of_tolerance``, ``timeout``.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass, field, replace

import mujoco
import numpy as np

from pgswarm.core.bricks import PerceptionLevel
from pgswarm.core.geometry import half_wrap, to_world
from pgswarm.core.status import Status
from pgswarm.errors import ConfigError, choices
from pgswarm.facts import BASE_RADIUS, BRICK_REST_Z
from pgswarm.grasp.kinematics import ARM_BASE, ArmKinematics
from pgswarm.grasp.skills import (
    Approach,
    ArmSkill,
    BrickEstimate,
    GraspConfig,
    Pick,
    Place,
    Retreat,
)
from pgswarm.perception.detector.protocol import BoxDetector
from pgswarm.perception.grasp_estimate import CameraBrickEstimator
from pgswarm.perception.oracle import NoiseModel
from pgswarm.scenario import BRICK_COLORS, load_scenario
from pgswarm.sim.oracle_sources import BrickFrameNoise, camera_position, load_noise_model
from pgswarm.sim.scene import Scene, SceneOptions, build_scene
from pgswarm.sim.twin_robot import TwinRobot, step_robots

__all__ = [
    "CRITERIA",
    "FAILURE_MODES",
    "PERCEPTION_LEVELS",
    "BatchResult",
    "TrialOptions",
    "TrialOutcome",
    "TrialRunner",
    "format_summary",
    "run_batch",
    "wilson_interval",
]

PERCEPTION_LEVELS: tuple[str, ...] = ("oracle", "camera", "truth")
FAILURE_MODES: tuple[str, ...] = (
    "ik_failed",
    "missed",
    "slipped",
    "collided",
    "placed_out_of_tolerance",
    "timeout",
)
CRITERIA: tuple[str, ...] = (
    "pick succeeds (fingers close on the brick) within the allowed attempts",
    "brick held through lift and a 2 s hold (centre >= 5 cm up, fingers still on it)",
    "brick released resting flat on the floor (tilt < 10 deg) within 15 mm of the place point",
    "no neighbouring brick moved more than 10 mm",
)

_PARK = (-0.9, 0.45)  # where unused bricks wait, far from the robot (world) [m]


@dataclass(frozen=True)
class TrialOptions:
    """What a batch of trials randomises and checks.

    reach: (min, max) brick distance from the waist axis [m]; bearing: largest angle of the brick
    off the robot's heading seen from the waist axis [rad]; neighbours: (min, max) extra bricks
    near the target; neighbour_distance: (min, max) centre distance of a neighbour [m];
    min_place_distance: place point at least this far from the pick point [m]; hold: hold
    time [s]; held_height: least brick height at the end of the hold [m]; place_tolerance: [m];
    disturb_tolerance: [m]; oracle_noise: (position [m], yaw [rad]) standard deviations of the
    oracle estimate; hint_noise: standard deviation per axis of the rough target position the
    camera estimator is given to choose among same-coloured bricks [m]; dt: control period [s]; time_limit: simulated seconds per trial [s].
    """

    reach: tuple[float, float] = (0.12, 0.19)
    bearing: float = math.radians(50)
    neighbours: tuple[int, int] = (0, 2)
    neighbour_distance: tuple[float, float] = (0.085, 0.13)
    min_place_distance: float = 0.08
    hold: float = 2.0
    held_height: float = 0.05
    place_tolerance: float = 0.015
    disturb_tolerance: float = 0.01
    oracle_noise: tuple[float, float] = (0.0, 0.0)
    hint_noise: float = 0.02
    dt: float = 0.02
    time_limit: float = 40.0


@dataclass
class TrialOutcome:
    """One trial's result. Distances [m], times [s]; failure is None on success; place is None
    when the trial ended before placing."""

    index: int
    success: bool
    failure: str | None
    detail: str
    color: str
    brick: tuple[float, float, float]  # x, y [m], yaw [rad] in the robot frame
    place: tuple[float, float] | None  # place point, robot frame after the pick [m]
    neighbours: int
    attempts: int
    regrasps: int
    drops: int
    approached: bool
    grasp_width: float | None
    place_error: float | None
    sim_time: float
    wall_time: float
    conditions: dict[str, bool] = field(default_factory=dict)

    def as_dict(self) -> dict[str, object]:
        return asdict(self)


def wilson_interval(successes: int, n: int, z: float = 1.959964) -> tuple[float, float]:
    """95% (default z) Wilson score interval of a binomial proportion."""
    if n <= 0:
        return (0.0, 1.0)
    p = successes / n
    denom = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / denom
    low = 0.0 if successes == 0 else max(0.0, centre - half)
    high = 1.0 if successes == n else min(1.0, centre + half)  # exact at the ends (no rounding)
    return (low, high)


def _in_reach(rng: np.random.Generator, opts: TrialOptions) -> tuple[float, float]:
    while True:
        r = rng.uniform(*opts.reach)
        a = rng.uniform(-opts.bearing, opts.bearing)
        x, y = ARM_BASE[0] + r * math.cos(a), ARM_BASE[1] + r * math.sin(a)
        if math.hypot(x, y) >= BASE_RADIUS + 0.045:
            return x, y


class TrialRunner:
    """Runs seeded trials in one reusable one-robot scene.

    Args:
        seed: batch seed (trial i uses numpy's Generator seeded with (seed, i)).
        perception: ``truth`` (true brick pose in the robot frame, plus ``oracle_noise``),
            ``oracle`` (the same plus the fitted noise model's brick error, module doc) or
            ``camera`` (:class:`~pgswarm.perception.grasp_estimate.CameraBrickEstimator`: the
            committed brick detector on the robot's RGB-D frames plus odometry; the trial tells
            it the target's colour and a rough position, the true one plus ``hint_noise``, only
            to choose among bricks of that colour; neighbours are obstacles as the camera sees
            them).
        options, config: trial and skill numbers.
    """

    def __init__(
        self,
        seed: int = 0,
        perception: PerceptionLevel = "oracle",
        options: TrialOptions | None = None,
        config: GraspConfig | None = None,
    ):
        if perception not in PERCEPTION_LEVELS:
            raise ConfigError(
                f"unknown perception level {perception!r}; levels: {choices(PERCEPTION_LEVELS)}",
                None,
                "perception",
            )
        self.seed = seed
        self.perception = perception
        self.options = options or TrialOptions()
        self.config = config or GraspConfig()
        layout = load_scenario("brick_layering").layout()
        self.scene: Scene = build_scene(
            layout,
            robots=1,
            bricks=dict.fromkeys(BRICK_COLORS, 3),
            seed=0,
            options=SceneOptions(sleep=False),
        )
        self.robot = TwinRobot(self.scene, "r0")
        self.kin = ArmKinematics()
        model = self.scene.model
        self._lights = model.light_diffuse.copy()
        self._robot_xy = np.array(layout.field.center)
        self.detector: BoxDetector | None = None
        self.noise_model: NoiseModel | None = None
        self.noise_label: str | None = None
        if perception == "oracle":
            self.noise_model, self.noise_label = load_noise_model()
        if perception == "camera":
            from pgswarm.perception.detector import BrickDetector
            from pgswarm.perception.detector import model as detector_model

            weights = detector_model.SHIPPED_WEIGHTS  # looked up now, so tests can redirect it
            if not weights.is_file():
                raise ConfigError(
                    f"perception 'camera' needs the trained brick-detector weights "
                    f"{weights}, which are missing; use --perception oracle or truth",
                    None,
                    "perception",
                )
            self.detector = BrickDetector.load(weights)

    # Scene set-up ------------------------------------------------------------------
    def _set_brick(self, name: str, x: float, y: float, yaw: float) -> None:
        self.scene.brick(name)  # raises naming the bricks when unknown
        self.scene.set_free_pose(name, x, y, yaw, z=BRICK_REST_Z + 1e-4)

    def _setup(self, rng: np.random.Generator) -> tuple[str, list[str], BrickEstimate]:
        scene, opts = self.scene, self.options
        scene.reset()
        rx, ry = self._robot_xy
        ryaw = rng.uniform(-math.pi, math.pi)
        scene.set_free_pose("r0", rx, ry, ryaw)

        def world(x: float, y: float) -> tuple[float, float]:
            return to_world((rx, ry, ryaw), (x, y))

        names = list(scene.bricks)
        for i, name in enumerate(names):
            self._set_brick(name, _PARK[0] + 0.08 * (i % 6), _PARK[1] + 0.08 * (i // 6), 0.0)
        color = str(rng.choice(BRICK_COLORS))
        target = f"{color}_0"
        bx, by = _in_reach(rng, opts)
        byaw = rng.uniform(-math.pi / 2, math.pi / 2)
        self._set_brick(target, *world(bx, by), ryaw + byaw)
        count = int(rng.integers(opts.neighbours[0], opts.neighbours[1] + 1))
        others = [n for n in names if n != target]
        order = rng.permutation(len(others))
        placed: list[tuple[float, float]] = [(bx, by)]
        neighbours: list[str] = []
        for k in range(count):
            for _ in range(50):
                d = rng.uniform(*opts.neighbour_distance)
                a = rng.uniform(-math.pi, math.pi)
                nx, ny = bx + d * math.cos(a), by + d * math.sin(a)
                ok = math.hypot(nx, ny) >= BASE_RADIUS + 0.045
                ok &= all(math.hypot(nx - ox, ny - oy) >= 0.075 for ox, oy in placed)
                if ok:
                    name = others[int(order[k])]
                    self._set_brick(name, *world(nx, ny), rng.uniform(-math.pi, math.pi))
                    placed.append((nx, ny))
                    neighbours.append(name)
                    break
        scale = rng.uniform(0.6, 1.3)
        self.scene.model.light_diffuse[:] = self._lights * scale
        mujoco.mj_forward(scene.model, scene.data)
        self.robot.reset()
        truth = self.robot.oracle_brick(target)
        return target, neighbours, BrickEstimate.from_array(truth)

    def _place_point(
        self, rng: np.random.Generator, target: str, neighbours: list[str]
    ) -> tuple[float, float]:
        """A place point within reach of the robot where it stands now (robot frame), at least
        ``min_place_distance`` from where the brick was picked and clear of the neighbours."""
        opts = self.options
        picked = self.robot.oracle_brick(target)  # held brick, above its pick point
        others = [self.robot.oracle_brick(n)[:2] for n in neighbours]
        best: tuple[float, float] = (0.0, 0.0)
        for _ in range(200):
            px, py = _in_reach(rng, opts)
            best = (px, py)
            if math.hypot(px - picked[0], py - picked[1]) < opts.min_place_distance:
                continue
            if all(math.hypot(px - o[0], py - o[1]) >= opts.neighbour_distance[0] for o in others):
                break
        return best

    # Camera perception -------------------------------------------------------------
    def _look_config(self, hint: tuple[float, float]) -> GraspConfig:
        """Skill numbers whose carry pose holds the arm on the side away from the brick (out of
        the camera's view of it) while looking."""
        cx, cy, cz = self.config.carry
        side = -1.0 if hint[1] > 0 else 1.0
        return replace(self.config, carry=(cx, side * abs(cy), cz))

    def _look(self, camera: CameraBrickEstimator, seconds: float = 3.0, fixes: int = 2) -> None:
        """Aim and observe until ``fixes`` accepted fixes or ``seconds`` [s] simulated."""
        dt = self.options.dt
        for _ in range(round(seconds / dt)):
            camera.update()
            if camera.fixes >= fixes:
                return
            step_robots(self.scene, [self.robot], dt)

    def estimator_errors(self, index: int) -> tuple[float, float] | None:
        """Set up trial ``index``, move the arm out of view, look with the camera estimator and
        return its (position [m], long-axis yaw [rad]) error against the oracle, or None when
        it found no brick. Needs ``perception='camera'``."""
        if self.detector is None:
            raise ConfigError("estimator_errors needs perception 'camera'", None, "perception")
        opts, robot = self.options, self.robot
        rng = np.random.default_rng([self.seed, index])
        target, _, truth = self._setup(rng)
        hint_rng = np.random.default_rng([self.seed, index, 2])
        hint = (
            truth.x + float(hint_rng.normal(0, opts.hint_noise)),
            truth.y + float(hint_rng.normal(0, opts.hint_noise)),
        )
        skill = Retreat(robot, self.kin, self._look_config(hint), opts.dt)
        while skill.tick() is Status.RUNNING:
            step_robots(self.scene, [robot], opts.dt)
        camera = CameraBrickEstimator(robot, self.detector, target.rsplit("_", 1)[0], hint)
        self._look(camera)
        est = camera.estimate()
        if est is None:
            return None
        now = robot.oracle_brick(target)
        yaw = abs(half_wrap(est.yaw - now[3]))
        return (math.hypot(est.x - now[0], est.y - now[1]), yaw)

    # One trial ---------------------------------------------------------------------
    def run(self, index: int) -> TrialOutcome:
        """Run trial ``index`` of this batch (deterministic in (seed, index))."""
        wall0 = time.perf_counter()
        rng = np.random.default_rng([self.seed, index])
        target, neighbours, truth = self._setup(rng)
        place: tuple[float, float] | None = None
        opts, robot, scene = self.options, self.robot, self.scene
        noise_rng = np.random.default_rng([self.seed, index, 1])
        start_neighbours = {n: scene.brick_pose(n)[:2].copy() for n in neighbours}
        frame_noise = (
            BrickFrameNoise(self.noise_model, [self.seed, index, 3], 1)
            if self.noise_model is not None
            else None
        )

        def oracle_estimate() -> BrickEstimate | None:
            est = robot.oracle_brick(target)
            if frame_noise is not None:
                frame_noise.new_frame(robot.time())
                range_m = float(np.linalg.norm(est[:3] - camera_position(robot)))
                _, err = frame_noise.draw(0, range_m, nearest=True)
                est = est + np.array([err[0], err[1], 0.0, 0.0])
            sp, sy = opts.oracle_noise
            if sp > 0 or sy > 0:
                est = est + np.array([*noise_rng.normal(0, sp, 2), 0.0, noise_rng.normal(0, sy)])
            return BrickEstimate.from_array(est)

        camera: CameraBrickEstimator | None = None
        estimate: Callable[[], BrickEstimate | None] = oracle_estimate
        if self.perception == "camera":
            hint_rng = np.random.default_rng([self.seed, index, 2])
            hint = (
                truth.x + float(hint_rng.normal(0, opts.hint_noise)),
                truth.y + float(hint_rng.normal(0, opts.hint_noise)),
            )
            assert self.detector is not None
            camera = CameraBrickEstimator(robot, self.detector, target.rsplit("_", 1)[0], hint)
            estimate = camera.estimate

        dt = opts.dt
        conditions = {"picked": False, "held": False, "placed": False, "undisturbed": False}
        failure: str | None = None
        detail = ""
        place_error: float | None = None
        t_end = scene.time + opts.time_limit

        def run_skill(skill: ArmSkill) -> bool:
            while skill.tick() is Status.RUNNING:
                if scene.time > t_end:
                    skill.stop()
                    break
                step_robots(scene, [robot], dt)
                if camera is not None:
                    camera.update()
            return skill.status is Status.SUCCESS

        if camera is not None:
            run_skill(Retreat(robot, self.kin, self._look_config(hint), dt))
            self._look(camera)

        def obstacles() -> list[tuple[float, float]]:
            if camera is not None:
                return camera.obstacles()
            out = []
            for n in neighbours:
                x, y = robot.oracle_brick(n)[:2]
                out.append((float(x), float(y)))
            return out

        approach = Approach(robot, self.kin, estimate, self.config, dt, obstacles=obstacles)
        pick = Pick(robot, self.kin, estimate, self.config, dt, approach=approach)
        if run_skill(pick):
            conditions["picked"] = True
            slipped = False
            for _ in range(round(opts.hold / dt)):
                step_robots(scene, [robot], dt)
                slipped |= not pick.holding()
            held = scene.brick_pose(target)[2] >= opts.held_height and not slipped
            conditions["held"] = held
            if not held:
                failure, detail = "slipped", "brick not held at the end of the hold"
            else:
                place = self._place_point(rng, target, neighbours)
                placer = Place(robot, self.kin, place, pick, self.config, dt)
                if run_skill(placer):
                    run_skill(Retreat(robot, self.kin, self.config, dt))
                    for _ in range(round(0.3 / dt)):
                        step_robots(scene, [robot], dt)
                    final = robot.oracle_brick(target)
                    pose = scene.brick_pose(target)
                    tilt = _tilt(pose[3:7])
                    place_error = float(math.hypot(final[0] - place[0], final[1] - place[1]))
                    conditions["placed"] = (
                        place_error <= opts.place_tolerance
                        and abs(pose[2] - BRICK_REST_Z) <= 0.005
                        and tilt < math.radians(10)
                    )
                    if not conditions["placed"]:
                        failure = "placed_out_of_tolerance"
                        detail = (
                            f"brick {place_error * 1e3:.1f} mm from the place point, "
                            f"z {pose[2] * 1e3:.1f} mm, tilt {math.degrees(tilt):.1f} deg"
                        )
                else:
                    failure, detail = placer.failure, placer.detail
        else:
            failure, detail = pick.failure, pick.detail
        moved = max(
            (
                float(np.linalg.norm(scene.brick_pose(n)[:2] - p))
                for n, p in start_neighbours.items()
            ),
            default=0.0,
        )
        conditions["undisturbed"] = moved <= opts.disturb_tolerance
        if (
            failure in (None, "slipped", "placed_out_of_tolerance")
            and not conditions["undisturbed"]
        ):
            # Knocking a neighbour is the likelier cause of a slip or a misplacement.
            failure = "collided"
            detail = "; ".join(
                d for d in (f"a neighbouring brick moved {moved * 1e3:.1f} mm", detail) if d
            )
        success = failure is None and all(conditions.values())
        return TrialOutcome(
            index=index,
            success=success,
            failure=None if success else (failure or "timeout"),
            detail=detail,
            color=target.rsplit("_", 1)[0],
            brick=(round(truth.x, 5), round(truth.y, 5), round(truth.yaw, 5)),
            place=None if place is None else (round(place[0], 5), round(place[1], 5)),
            neighbours=len(neighbours),
            attempts=pick.attempts_used,
            regrasps=pick.regrasps,
            drops=pick.slips,
            approached=approach.moved,
            grasp_width=pick.width,
            place_error=place_error,
            sim_time=round(scene.time, 4),
            wall_time=time.perf_counter() - wall0,
            conditions={k: bool(v) for k, v in conditions.items()},
        )


def _tilt(quat: np.ndarray) -> float:
    """Angle between the brick's z axis and the world's [rad]."""
    w, x, y, z = quat
    cz = 1 - 2 * (x * x + y * y)
    return math.acos(max(-1.0, min(1.0, cz / (w * w + x * x + y * y + z * z))))


@dataclass
class BatchResult:
    """A batch of trials, summarised.

    rate: successes / trials; wilson95: its 95% Wilson interval (lower, upper); failures: mode ->
    count (every mode of FAILURE_MODES listed); oracle_noise: (position [m], yaw [rad]) standard
    deviations of the oracle estimates; median_sim_time, median_wall_time: per trial [s];
    approached: trials whose base moved to square the grasp; retried: trials that needed more
    than one grasp attempt; regrasped: trials that let go of a skewed brick and grasped again;
    noise_model: the oracle's noise model file and sha256 (perception ``oracle`` only).
    """

    trials: int
    seed: int
    perception: PerceptionLevel
    oracle_noise: tuple[float, float]
    grasp: str
    criteria: list[str]
    successes: int
    rate: float
    wilson95: tuple[float, float]
    failures: dict[str, int]
    median_sim_time: float
    median_wall_time: float
    approached: int
    retried: int
    regrasped: int
    outcomes: list[TrialOutcome]
    noise_model: str | None = None

    def as_dict(self, outcomes: bool = True) -> dict[str, object]:
        """JSON-ready dict (``benchmark: grasp`` first); without the per-trial records if
        ``outcomes`` is False."""
        data: dict[str, object] = {"benchmark": "grasp"}
        data.update(asdict(self))
        data["wilson95"] = list(self.wilson95)
        data["oracle_noise"] = list(self.oracle_noise)
        if not outcomes:
            data.pop("outcomes")
        return data


def run_batch(
    trials: int,
    seed: int = 0,
    perception: PerceptionLevel = "oracle",
    options: TrialOptions | None = None,
    config: GraspConfig | None = None,
    progress: bool = False,
) -> BatchResult:
    """Run trials 0..trials-1 of batch ``seed`` (a tqdm bar on stderr if ``progress``)."""
    if isinstance(trials, bool) or not isinstance(trials, int) or trials < 1:
        raise ConfigError(f"trials must be a positive integer, got {trials!r}", None, "trials")
    runner = TrialRunner(seed, perception, options, config)
    indices: Iterable[int] = range(trials)
    if progress:
        from tqdm import tqdm

        indices = tqdm(indices, desc="grasp trials", unit="trial")
    outcomes = [runner.run(i) for i in indices]
    successes = sum(o.success for o in outcomes)
    failures = dict.fromkeys(FAILURE_MODES, 0)
    for o in outcomes:
        if o.failure is not None:
            failures[o.failure] = failures.get(o.failure, 0) + 1
    return BatchResult(
        trials=trials,
        seed=seed,
        perception=perception,
        oracle_noise=runner.options.oracle_noise,
        grasp="physics",
        criteria=list(CRITERIA),
        successes=successes,
        rate=successes / trials,
        wilson95=wilson_interval(successes, trials),
        failures=failures,
        median_sim_time=float(np.median([o.sim_time for o in outcomes])),
        median_wall_time=float(np.median([o.wall_time for o in outcomes])),
        approached=sum(o.approached for o in outcomes),
        retried=sum(o.attempts > 1 for o in outcomes),
        regrasped=sum(o.regrasps > 0 for o in outcomes),
        outcomes=outcomes,
        noise_model=runner.noise_label,
    )


def format_summary(result: BatchResult) -> str:
    """The human-readable report of a batch: criteria, rate, times, failure table."""
    low, high = result.wilson95
    lines = [
        f"grasp benchmark: {result.trials} trials, seed {result.seed}, "
        f"perception {result.perception}"
        + (
            f" (noise {result.oracle_noise[0] * 1e3:.1f} mm, "
            f"{math.degrees(result.oracle_noise[1]):.1f} deg)"
            if result.perception in ("oracle", "truth") and any(result.oracle_noise)
            else ""
        )
        + (f" ({result.noise_model})" if result.noise_model else "")
        + f", grasp {result.grasp}",
        "success criteria (all must hold):",
        *(f"  {i}. {c}" for i, c in enumerate(result.criteria, 1)),
        f"success rate   {result.rate:.1%}  ({result.successes}/{result.trials}; "
        f"95% Wilson interval {low:.1%} .. {high:.1%})",
        f"median time    {result.median_sim_time:.2f} s simulated, "
        f"{result.median_wall_time:.2f} s wall per trial",
        f"base approach  {result.approached} trials; retried grasps {result.retried} "
        f"(of which re-grasps of a skewed brick {result.regrasped})",
        "failure mode              count",
    ]
    lines += [f"  {mode:<24}{count:>5}" for mode, count in result.failures.items()]
    return "\n".join(lines)
