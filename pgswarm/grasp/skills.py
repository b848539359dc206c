"""Arm skills of the PX100: top-down pick (pre-grasp, grasp, lift, carry), place and retreat.

The skills talk to the robot only through :class:`pgswarm.robot.Robot` (arm, gripper and joint
states) plus a brick pose estimate in the robot frame (:class:`BrickEstimate`, from perception or
from an oracle), so the same code drives the twin and a real robot. Each skill is a state machine
ticked once per control period: ``tick()`` returns :class:`~pgswarm.behaviors.base.Status`
RUNNING until it ends in SUCCESS or FAILURE; ``failure`` then names why (one of
:data:`FAILURES`). The caller advances the world between ticks.

Grasp geometry. The 4-DOF arm's gripper yaw is the waist angle, so the fingers always open across
the line from the waist axis to the brick. A brick whose long axis lies within 45 deg of that
line is taken across its 31.8 mm side (the 30 mm closed gripper squeezes it by ~1.8 mm); otherwise
across its 63.6 mm side (which fits the 74 mm opening). Both hold by friction. Measured in the
twin (brick 14 cm ahead of the waist, no base motion): grasps skewed up to ~30 deg off square
still lift, hold and place; at 35-40 deg closing turns the brick in the fingers (slips, or held
off-centre and placed 2-3 cm off). So :class:`Approach` first drives the base until the brick
lies within ``max_skew`` (12 deg) of square and within easy reach.

Failure detection, from joint states only: after closing, a finger gap below
``GraspConfig.empty_gap`` means the fingers closed on nothing (``missed``; the pick opens, backs
off, asks for a fresh estimate and retries up to ``attempts`` times); a gap more than
``width_tolerance`` away from the expected brick width means closing turned the brick in the
fingers (held skewed or off-centre, so it would be placed off target): the pick lets go and
grasps it again where it now lies (the last attempt keeps whatever it holds); a gap that falls
below ``empty_gap`` while lifting means a drop (grasped again while attempts remain), while
carrying or placing the brick ``slipped`` (the skill fails).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np

from pgswarm.core.bricks import BRICK_SIZE, LYING_Z_MAX, BrickEstimate
from pgswarm.core.geometry import compose, half_wrap, wrap
from pgswarm.core.status import Status
from pgswarm.facts import ARM_JOINTS, BASE_RADIUS, BRICK_HALF_DIAGONAL, GRIPPER_OPENING
from pgswarm.grasp.kinematics import ARM_BASE, ArmKinematics, IKError
from pgswarm.robot import Robot

__all__ = [
    "BRICK_SIZE",
    "FAILURES",
    "Approach",
    "ArmSkill",
    "BrickEstimate",
    "Carry",
    "GraspConfig",
    "Pick",
    "Place",
    "Ready",
    "Retreat",
    "TipOver",
    "grasp_skew",
    "grasp_width",
    "on_its_end",
    "on_its_side",
]

FAILURES: tuple[str, ...] = ("missed", "slipped", "ik_failed", "timeout")
"""Failure names a skill reports in ``failure``."""


@dataclass(frozen=True)
class GraspConfig:
    """Tunable numbers of the skills.

    grasp_height: tool point (``ee_gripper``) above the brick centre when closing [m] (the pad
    tips reach 8.4 mm below it); approach_height: pre-grasp / pre-place tool height above the
    grasp height [m]; lift_height: tool height above the floor after lifting [m]; place_clearance:
    extra height of the brick's bottom above the floor at release [m]; carry: tool point of the
    carry pose in the robot frame [m] (the default holds the brick to the left of the base, out
    of the camera's view at pan 0 for tilts 0..0.8 rad (tested), and outside the base's
    footprint so that moves to and from it do not knock the brick on the base);
    cartesian_speed: tool speed on straight segments [m/s]; joint_speed: joint speed on free
    moves [rad/s] (<= pi); settle_tolerance: joint error that ends a move [rad]; settle_timeout:
    longest wait for it [s]; close_time, open_time: gripper settling times [s]; empty_gap:
    finger gap below which the fingers hold nothing [m]; width_tolerance: largest difference
    between the finger gap and the expected brick width for a good grasp [m] (more: the brick
    turned in the fingers, so it is released and grasped again); attempts: grasp attempts
    before giving up.
    """

    grasp_height: float = 0.002
    approach_height: float = 0.06
    lift_height: float = 0.09
    place_clearance: float = 0.003
    carry: tuple[float, float, float] = (0.15, 0.15, 0.16)
    cartesian_speed: float = 0.12
    joint_speed: float = 1.5
    settle_tolerance: float = 0.03
    settle_timeout: float = 1.5
    close_time: float = 0.6
    open_time: float = 0.4
    empty_gap: float = 0.0309
    width_tolerance: float = 0.008
    attempts: int = 3


def on_its_side(estimate: BrickEstimate) -> bool:
    """Whether the brick lies on its side (the 31.8 mm side up: centre 15.9 mm above the floor
    instead of 9.6 mm). Such a brick is only 19.2 mm across its short way, less than the closed
    gripper (30 mm): it can be taken across its long side only (end face to end face)."""
    return estimate.z > BRICK_SIZE[2] / 2 + 0.003


def on_its_end(estimate: BrickEstimate) -> bool:
    """Whether the brick stands on its end (centre half its 63.6 mm length up, within 2 mm):
    no top-down grasp holds it; it is tipped over first (:class:`TipOver`). A flat brick
    resting on another (28.8 mm) or one on its side on another (35.1 mm) is not."""
    return abs(estimate.z - BRICK_SIZE[1] / 2) <= 0.002


def grasp_width(estimate: BrickEstimate) -> float:
    """Width of the brick across the fingers [m] for the grasp the pick will use (31.8 mm when
    its long axis is within 45 deg of the waist-to-brick line, else 63.6 mm)."""
    radial = math.atan2(estimate.y - ARM_BASE[1], estimate.x - ARM_BASE[0])
    rel = half_wrap(estimate.yaw - radial)
    return BRICK_SIZE[0] if abs(rel) <= math.pi / 4 else BRICK_SIZE[1]


def grasp_skew(estimate: BrickEstimate) -> float:
    """Angle between the brick's nearest side and the fingers' closing direction [rad], 0..pi/4.

    0 means a square grasp (the pads meet two faces flat); pi/4 the worst diagonal.
    """
    radial = math.atan2(estimate.y - ARM_BASE[1], estimate.x - ARM_BASE[0])
    rel = (estimate.yaw - radial) % (math.pi / 2)
    return min(rel, math.pi / 2 - rel)


class _SkillError(Exception):
    def __init__(self, failure: str, detail: str):
        super().__init__(detail)
        self.failure = failure


class ArmSkill:
    """Base of the arm skills: a generator ticked once per control period.

    Args:
        robot: the robot (any backend). kinematics: the arm's IK (shared; not thread-safe).
        config: the skill numbers. dt: control period [s] (the time between ticks).
    """

    def __init__(
        self,
        robot: Robot,
        kinematics: ArmKinematics,
        config: GraspConfig | None = None,
        dt: float = 0.02,
    ):
        self.robot = robot
        self.kin = kinematics
        self.config = config or GraspConfig()
        self.dt = dt
        self.failure: str | None = None
        self.detail: str = ""
        self.status = Status.RUNNING
        self._program: Iterator[None] | None = None

    def _run(self) -> Iterator[None]:  # pragma: no cover - abstract
        raise NotImplementedError
        yield

    def tick(self) -> Status:
        """Advance one control period; SUCCESS or FAILURE once done (then it stays there)."""
        if self.status is not Status.RUNNING:
            return self.status
        if self._program is None:
            self._program = self._run()
        try:
            next(self._program)
        except StopIteration:
            self.status = Status.SUCCESS
        except _SkillError as abort:
            self.failure, self.detail = abort.failure, str(abort)
            self.status = Status.FAILURE
        except IKError as exc:
            self.failure, self.detail = "ik_failed", str(exc)
            self.status = Status.FAILURE
        return self.status

    def stop(self) -> None:
        """Abandon the skill (the arm keeps its last target)."""
        if self.status is Status.RUNNING:
            self.status = Status.FAILURE
            self.failure = self.failure or "timeout"
            self.detail = self.detail or "stopped"

    # Helpers -----------------------------------------------------------------------
    def _q(self) -> np.ndarray:
        pos = self.robot.joint_states().position
        return np.array([pos[j] for j in ARM_JOINTS])

    def _gap(self) -> float:
        pos = self.robot.joint_states().position
        return float(pos["left_finger"] - pos["right_finger"])

    def _wait(self, seconds: float) -> Iterator[None]:
        for _ in range(max(1, round(seconds / self.dt))):
            yield

    def _settle(self, goal: np.ndarray, check: Callable[[], None] | None = None) -> Iterator[None]:
        t = 0.0
        while np.max(np.abs(self._q() - goal)) > self.config.settle_tolerance:
            if t > self.config.settle_timeout:
                err = np.degrees(np.abs(self._q() - goal)).round(1).tolist()
                raise _SkillError("timeout", f"arm did not reach its target (errors {err} deg)")
            if check is not None:
                check()
            yield
            t += self.dt

    def _stream(
        self, path: list[np.ndarray], durations: list[float], check: Callable[[], None] | None
    ) -> Iterator[None]:
        """Send targets interpolated along a joint path, then settle at its end."""
        start = path[0]
        for goal, duration in zip(path[1:], durations, strict=True):
            steps = max(1, math.ceil(duration / self.dt))
            for k in range(1, steps + 1):
                self.robot.set_arm(start + (goal - start) * (k / steps))
                if check is not None:
                    check()
                yield
            start = goal
        yield from self._settle(path[-1], check)

    def _move_joints(
        self, goal: np.ndarray, check: Callable[[], None] | None = None
    ) -> Iterator[None]:
        """A free move in joint space at ``joint_speed``."""
        start = self._q()
        duration = float(np.max(np.abs(goal - start))) / self.config.joint_speed
        yield from self._stream([start, goal], [duration], check)

    def _move_line(
        self,
        start_xyz: np.ndarray,
        goal_xyz: np.ndarray,
        q_start: np.ndarray,
        check: Callable[[], None] | None = None,
    ) -> Iterator[None]:
        """A straight tool-point line, top-down, at ``cartesian_speed`` (IK every 5 mm)."""
        length = float(np.linalg.norm(goal_xyz - start_xyz))
        n = max(1, math.ceil(length / 0.005))
        path = [q_start]
        q = q_start
        for k in range(1, n + 1):
            q = self.kin.require_top_down(start_xyz + (goal_xyz - start_xyz) * (k / n), q)
            path.append(q)
        yield from self._stream(path, [length / n / self.config.cartesian_speed] * n, check)

    def _carry_q(self) -> np.ndarray:
        return self.kin.require_top_down(self.config.carry)


class Pick(ArmSkill):
    """Pick a brick top-down: open, pre-grasp, descend, close, check, lift, carry pose.

    Args:
        estimate: returns the current brick pose estimate in the robot frame, or None when the
            brick is not seen (then the pick fails as ``missed``); called before each attempt.
        approach: an :class:`Approach` run before each attempt (drives the base when the brick
            is skewed or out of reach), or None to grasp from where the robot stands.
        carry: end in the carry pose (True) or lifted above where the brick lay (False: next to
            a wall the base backs off first, then :class:`Carry` swings the arm round).
        keep_clear: maps the grasp point (3,) in the robot frame [m] to where to grasp instead
            (the caller's walls: the gripper link is 15 mm deep either side of the tool point),
            or None to grasp at the brick's centre.
        (others: as :class:`ArmSkill`.)

    After SUCCESS the brick is held in the carry pose; ``width`` is the grasped width [m] (the
    expected face-to-face width, or the measured gap of a skewed last attempt),
    ``attempts_used`` the attempts it took, ``regrasps`` how many of them let go of a skewed
    brick and ``slips`` how many dropped it while lifting (then it is grasped again). Call :meth:`check_hold` while carrying to detect slip.
    """

    def __init__(
        self,
        robot: Robot,
        kinematics: ArmKinematics,
        estimate: Callable[[], BrickEstimate | None],
        config: GraspConfig | None = None,
        dt: float = 0.02,
        approach: Approach | None = None,
        carry: bool = True,
        keep_clear: Callable[[np.ndarray], np.ndarray] | None = None,
    ):
        super().__init__(robot, kinematics, config, dt)
        self.estimate = estimate
        self.approach = approach
        self.carry = carry
        self.keep_clear = keep_clear
        self.width: float | None = None
        self.held_gap: float | None = None
        self.held_z: float = BRICK_SIZE[2] / 2
        """Height of the brick's centre above its surface when it was grasped [m] (9.6 mm lying
        flat, 15.9 mm on its side): a place puts it down the same way up."""
        self.attempts_used = 0
        self.regrasps = 0
        self.slips = 0

    def holding(self) -> bool:
        """Whether the finger gap still says a brick is between the fingers."""
        if self.held_gap is None:
            return False
        return self._gap() >= self.config.empty_gap

    def check_hold(self) -> None:
        """Raise the slip failure inside a skill if the brick is no longer held."""
        if not self.holding():
            raise _SkillError(
                "slipped", f"finger gap {self._gap() * 1e3:.1f} mm: the brick slipped"
            )

    def _run(self) -> Iterator[None]:
        cfg = self.config
        last_miss = ""
        for attempt in range(1, cfg.attempts + 1):
            self.attempts_used = attempt
            if self.approach is not None:
                yield from self.approach._run()
            est = self.estimate()
            if est is None:
                raise _SkillError("missed", "no brick estimate")
            grasp = np.array([est.x, est.y, est.z + cfg.grasp_height])
            if self.keep_clear is not None:
                grasp = self.keep_clear(grasp)
            above = grasp + np.array([0.0, 0.0, cfg.approach_height])
            q_above = self.kin.require_top_down(above, self._q())
            self.robot.open_gripper()
            yield from self._move_joints(q_above)
            yield from self._wait(cfg.open_time)
            yield from self._move_line(above, grasp, q_above)
            self.robot.close_gripper()
            yield from self._wait(cfg.close_time)
            gap = self._gap()
            expected = grasp_width(est)
            square = abs(gap - expected) <= cfg.width_tolerance
            if gap >= cfg.empty_gap and (square or attempt == cfg.attempts):
                self.width = expected if square else gap
                self.held_gap = gap
                # The brick's centre above its own bottom face: as seen, for one lying on the
                # floor (flat, or on its side); a brick seen higher rests on another one, and
                # lies flat on it as a rule, so it is set down as a flat one.
                self.held_z = est.z if est.z <= LYING_Z_MAX else BRICK_SIZE[2] / 2
                lift = np.array([grasp[0], grasp[1], cfg.lift_height])
                try:
                    yield from self._move_line(grasp, lift, self._q(), self.check_hold)
                    break
                except _SkillError as slip:
                    if attempt == cfg.attempts:
                        raise
                    # Dropped while lifting: it lies near where it was; grasp it again.
                    self.slips += 1
                    self.held_gap = self.width = None
                    last_miss = f"attempt {attempt}: {slip}"
                    self.robot.open_gripper()
                    yield from self._wait(cfg.open_time)
                    continue
            if gap < cfg.empty_gap:
                last_miss = f"attempt {attempt}: fingers closed to {gap * 1e3:.1f} mm, no brick"
            else:
                # Closing turned or pushed the brick: it sits skewed or off-centre in the
                # fingers. Let go and grasp it again where it lies now.
                self.regrasps += 1
                last_miss = (
                    f"attempt {attempt}: finger gap {gap * 1e3:.1f} mm, expected "
                    f"{expected * 1e3:.1f} mm: brick skewed in the fingers"
                )
            self.robot.open_gripper()
            yield from self._wait(cfg.open_time)
            yield from self._move_line(grasp, above, self._q())
        else:
            raise _SkillError("missed", last_miss)
        if self.carry:
            yield from self._move_joints(self._carry_q(), self.check_hold)


class Place(ArmSkill):
    """Place the held brick with its centre at (x, y) in the robot frame, release, back off.

    Args:
        target: (x, y) [m] of the brick centre on the floor (or on a surface ``floor_z`` up).
        pick: the :class:`Pick` that holds the brick (for slip checks while moving), or None.
        floor_z: height of the surface the brick goes onto [m].
    """

    def __init__(
        self,
        robot: Robot,
        kinematics: ArmKinematics,
        target: tuple[float, float],
        pick: Pick | None = None,
        config: GraspConfig | None = None,
        dt: float = 0.02,
        floor_z: float = 0.0,
    ):
        super().__init__(robot, kinematics, config, dt)
        self.target = (float(target[0]), float(target[1]))
        self.pick = pick
        self.floor_z = floor_z

    def _run(self) -> Iterator[None]:
        cfg = self.config
        check = self.pick.check_hold if self.pick is not None else None
        held_z = self.pick.held_z if self.pick is not None else BRICK_SIZE[2] / 2
        release = np.array(
            [
                self.target[0],
                self.target[1],
                self.floor_z + held_z + cfg.place_clearance + cfg.grasp_height,
            ]
        )
        above = release + np.array([0.0, 0.0, cfg.approach_height])
        q_above = self.kin.require_top_down(above, self._q())
        yield from self._move_joints(q_above, check)
        yield from self._move_line(above, release, q_above, check)
        self.robot.open_gripper()
        yield from self._wait(cfg.open_time)
        yield from self._move_line(release, above, self._q())


class Approach(ArmSkill):
    """Drive the base so that the brick lies square to the fingers and within easy reach.

    A 4-DOF arm cannot turn its gripper about the approach axis, so the base does: the skill
    picks, of the four headings that make the fingers close square on the brick's faces, the one
    nearest the current gripper yaw, and drives (turn, straight, turn, on wheel odometry) to the
    pose where the brick lies dead ahead of the waist at ``reach`` [m]. It does nothing when the
    brick is already within ``max_skew`` [rad] of square and within ``reach_range`` [m]. When
    every square pose's straight path passes too near an obstacle, it drives straight toward
    the brick into reach instead (a skewed grasp), or, already in reach, stays. Succeeds when
    the base is there; the pick then re-estimates the brick. Fails as ``ik_failed`` when no
    clear pose brings the brick into reach, or when ``rounds`` rounds end with the brick more
    than 1 cm outside ``reach_range``.

    Args:
        estimate: brick pose estimate in the robot frame (None: fails as ``missed``).
        obstacles: (x, y) [m] of the other bricks seen, in the robot frame (None: none).
        footprint: base radius [m] (:data:`~pgswarm.facts.BASE_RADIUS`) plus a brick's half
        diagonal (:data:`~pgswarm.facts.BRICK_HALF_DIAGONAL`);
        clearance: least gap kept between the footprint and an obstacle [m]; rounds: most
        drive-and-re-estimate rounds (odometry drifts, so a second round corrects the first).
        reach: brick distance from the waist axis to drive to [m]; max_skew: largest grasp skew
            left alone [rad]; linear, angular: driving speeds [m/s, rad/s]; position_tolerance
            [m], heading_tolerance [rad]: when the base is there.
    """

    def __init__(
        self,
        robot: Robot,
        kinematics: ArmKinematics,
        estimate: Callable[[], BrickEstimate | None],
        config: GraspConfig | None = None,
        dt: float = 0.02,
        reach: float = 0.15,
        max_skew: float = math.radians(12),
        reach_range: tuple[float, float] = (0.125, 0.185),
        linear: float = 0.15,
        angular: float = 0.8,
        position_tolerance: float = 0.004,
        heading_tolerance: float = math.radians(1.0),
        obstacles: Callable[[], Sequence[tuple[float, float]]] | None = None,
        footprint: float = BASE_RADIUS + BRICK_HALF_DIAGONAL,
        clearance: float = 0.012,
        rounds: int = 2,
    ):
        super().__init__(robot, kinematics, config, dt)
        self.estimate = estimate
        self.obstacles: Callable[[], Sequence[tuple[float, float]]] = obstacles or (lambda: ())
        self.footprint = footprint
        self.clearance = clearance
        self.rounds = rounds
        self.reach = reach
        self.max_skew = max_skew
        self.reach_range = reach_range
        self.linear = linear
        self.angular = angular
        self.position_tolerance = position_tolerance
        self.heading_tolerance = heading_tolerance
        self.moved = False

    def goal(
        self, est: BrickEstimate, obstacles: Sequence[tuple[float, float]] = ()
    ) -> tuple[float, float, float] | None:
        """Base goal pose (x, y [m], heading [rad]) in the current robot frame, or None when the
        brick is already square and in reach (or no clear pose exists and it is in reach).

        obstacles: (x, y) [m] of other bricks in the robot frame; the base's footprint must
        keep ``clearance`` [m] from each along the straight path and at the goal.
        """
        r = math.hypot(est.x - ARM_BASE[0], est.y - ARM_BASE[1])
        bearing = math.atan2(est.y - ARM_BASE[1], est.x - ARM_BASE[0])
        in_reach = self.reach_range[0] <= r <= self.reach_range[1] and abs(bearing) <= math.radians(
            60
        )
        if grasp_skew(est) <= self.max_skew and in_reach:
            return None
        # Square headings first; failing those, any heading toward the brick that brings it
        # into reach (a skewed grasp beats none).
        square = [wrap(est.yaw + k * math.pi / 2) for k in range(4)]
        for headings, penalty in ((square, 0.0), ([math.atan2(est.y, est.x)], 1.0)):
            best: tuple[float, tuple[float, float, float]] | None = None
            for heading in headings:
                for reach in (self.reach, self.reach - 0.02, self.reach + 0.02):
                    back = reach + ARM_BASE[0]
                    gx, gy = est.x - back * math.cos(heading), est.y - back * math.sin(heading)
                    gap = _segment_distance((est.x, est.y), (0.0, 0.0), (gx, gy)) - self.footprint
                    # An obstacle already nearer than the clearance must not get nearer.
                    if gap < 0.0 or any(
                        _segment_distance(p, (0.0, 0.0), (gx, gy)) - self.footprint
                        < min(self.clearance, math.hypot(*p) - self.footprint - 0.002)
                        for p in obstacles
                    ):
                        continue
                    cost = abs(wrap(heading - bearing)) + 3.0 * math.hypot(gx, gy) + penalty
                    if best is None or cost < best[0]:
                        best = (cost, (gx, gy, heading))
            if best is not None:
                return best[1]
        if in_reach:
            return None
        raise _SkillError("ik_failed", "no clear base pose within reach of the brick")

    def _run(self) -> Iterator[None]:
        for _ in range(self.rounds):
            est = self.estimate()
            if est is None:
                raise _SkillError("missed", "no brick estimate")
            goal = self.goal(est, self.obstacles())
            if goal is None:
                return
            self.moved = True
            yield from self._drive(goal)
        est = self.estimate()
        if est is None:
            raise _SkillError("missed", "no brick estimate")
        r = math.hypot(est.x - ARM_BASE[0], est.y - ARM_BASE[1])
        if not self.reach_range[0] - 0.01 <= r <= self.reach_range[1] + 0.01:
            raise _SkillError(
                "ik_failed",
                f"after {self.rounds} approach rounds the brick is {r * 1e3:.0f} mm from the "
                f"waist, outside {self.reach_range[0] * 1e3:.0f}-{self.reach_range[1] * 1e3:.0f}"
                " mm (other bricks block every clear approach)",
            )

    def _drive(self, goal: tuple[float, float, float]) -> Iterator[None]:
        """Turn toward the goal point (or away from it, to reverse), drive, turn to its heading,
        on wheel odometry. goal: (x, y [m], heading [rad]) in the current robot frame."""
        yield from self._move_joints(self._carry_q())
        odom = self.robot.odometry().pose
        gx, gy, gh = compose(odom, goal)
        t = 0.0
        limit = 20.0
        # 1. Turn toward the goal point (or away from it, to reverse), 2. drive, 3. turn.
        for phase in (1, 2, 3):
            while True:
                x, y, h = self.robot.odometry().pose
                dx, dy = gx - x, gy - y
                dist = math.hypot(dx, dy)
                forward = dx * math.cos(h) + dy * math.sin(h)
                sign = 1.0 if forward >= 0 else -1.0
                if phase == 3 or dist < self.position_tolerance:
                    if phase == 2:
                        break
                    err = wrap(gh - h) if phase == 3 or dist < 0.02 else 0.0
                else:
                    err = wrap(math.atan2(sign * dy, sign * dx) - h)
                if phase in (1, 3):
                    if phase == 1 and dist < 0.02:
                        break
                    if abs(err) < self.heading_tolerance:
                        break
                    w = max(-self.angular, min(self.angular, 3.0 * err))
                    self.robot.set_base_twist(0.0, w)
                else:
                    if forward * sign < self.position_tolerance:
                        break
                    v = sign * min(self.linear, 1.5 * dist + 0.02)
                    w = max(-self.angular, min(self.angular, 3.0 * err))
                    self.robot.set_base_twist(v, w)
                yield
                t += self.dt
                if t > limit:
                    self.robot.set_base_twist(0.0, 0.0)
                    raise _SkillError("timeout", "the base did not reach the approach pose")
            self.robot.set_base_twist(0.0, 0.0)
            yield from self._wait(0.3)


def _segment_distance(
    p: tuple[float, float], a: tuple[float, float], b: tuple[float, float]
) -> float:
    """Distance of point p from the segment a-b [m]."""
    ax, ay = a
    dx, dy = b[0] - ax, b[1] - ay
    length2 = dx * dx + dy * dy
    t = 0.0 if length2 == 0 else max(0.0, min(1.0, ((p[0] - ax) * dx + (p[1] - ay) * dy) / length2))
    return math.hypot(p[0] - ax - t * dx, p[1] - ay - t * dy)


class Ready(ArmSkill):
    """The arm out at waist angle ``bearing`` [rad] (0: straight ahead), tool ``reach`` [m]
    from the waist at ``height`` [m], gripper open: the pose to dock in before picking a brick
    that lies against a wall, so that the pick's own move to the pre-grasp is short and never
    sweeps the arm sideways into the wall.
    """

    def __init__(
        self,
        robot: Robot,
        kinematics: ArmKinematics,
        config: GraspConfig | None = None,
        dt: float = 0.02,
        reach: float = 0.15,
        height: float = 0.12,
        bearing: float = 0.0,
    ):
        super().__init__(robot, kinematics, config, dt)
        self.target = (
            ARM_BASE[0] + reach * math.cos(bearing),
            ARM_BASE[1] + reach * math.sin(bearing),
            height,
        )

    def _run(self) -> Iterator[None]:
        self.robot.set_gripper(GRIPPER_OPENING[1])
        yield from self._move_joints(self.kin.require_top_down(self.target, self._q()))


class TipOver(ArmSkill):
    """Tip a brick lying on its side onto its flat face (or, ``standing``, one on its end
    over): the closed fingers come down beside its upper half and sweep across it, square to
    the waist-to-brick line.

    For a brick on its side whose long axis points at a wall (its end within a few cm of it):
    the only grasp of such a brick is across its length, end face to end face, and one finger
    cannot get between its end and the wall. Lying flat it is taken across its 31.8 mm side
    from a base docked facing the wall, the fingers clear of the wall.

    Args:
        estimate: the brick's pose in the robot frame (None: the skill fails as ``missed``).
        obstacles: other bricks' (x, y) in the robot frame [m]; the sweep starts on the side
            whose nearest one is farther.
        height: tool point above the floor during the sweep [m] (the pads reach 8.4 mm below
            it: they push the brick above its centre, 15.9 mm up, so it tips rather than slides).
        start, end: lateral tool offsets from the brick's centre at the start (clear of the
            brick: its half width 9.6 mm plus the closed pad's outer face 20 mm) and the end of
            the sweep, on the far side [m].
        standing: the brick stands on its end (centre 31.8 mm up): ``height``, ``start`` and
            ``end`` become 50 mm (pads from 41.6 mm, above the centre), 47 mm (its footprint's
            half diagonal 18.6 mm plus the pad's 20 mm and a margin) and 20 mm.
    (others: as :class:`ArmSkill`.) ``direction`` is the unit (2,) sweep direction used.
    """

    def __init__(
        self,
        robot: Robot,
        kinematics: ArmKinematics,
        estimate: Callable[[], BrickEstimate | None],
        config: GraspConfig | None = None,
        dt: float = 0.02,
        obstacles: Callable[[], list[tuple[float, float]]] | None = None,
        height: float = 0.03,
        start: float = 0.04,
        end: float = 0.025,
        standing: bool = False,
    ):
        super().__init__(robot, kinematics, config, dt)
        self.estimate = estimate
        self.obstacles = obstacles or (lambda: [])
        self.height, self.start, self.end = (
            (0.05, 0.047, 0.02) if standing else (height, start, end)
        )
        self.direction: np.ndarray | None = None

    def _run(self) -> Iterator[None]:
        est = self.estimate()
        if est is None:
            raise _SkillError("missed", "no brick estimate")
        centre = np.array([est.x, est.y])
        radial = centre - np.asarray(ARM_BASE[:2])
        radial /= max(float(np.hypot(*radial)), 1e-9)
        lateral = np.array([-radial[1], radial[0]])

        def room(side: float) -> float:
            gaps = [
                float(np.hypot(*(np.asarray(o) - (centre + side * self.start * lateral))))
                for o in self.obstacles()
            ]
            return min(gaps, default=math.inf)

        side = 1.0 if room(1.0) >= room(-1.0) else -1.0
        self.direction = -side * lateral
        begin = np.array([*(centre + side * self.start * lateral), self.height])
        finish = np.array([*(centre - side * self.end * lateral), self.height])
        lift = self.config.lift_height
        above = begin + np.array([0.0, 0.0, lift - self.height])
        self.robot.close_gripper()
        q_above = self.kin.require_top_down(above, self._q())
        yield from self._move_joints(q_above)
        yield from self._wait(self.config.close_time)
        yield from self._move_line(above, begin, q_above)
        yield from self._move_line(begin, finish, self._q())
        yield from self._move_line(
            finish, finish + np.array([0.0, 0.0, lift - self.height]), self._q()
        )


class Carry(ArmSkill):
    """The held brick to the carry pose (after a :class:`Pick` with ``carry=False``); fails as
    ``slipped`` if the fingers lose it on the way."""

    def __init__(
        self,
        robot: Robot,
        kinematics: ArmKinematics,
        pick: Pick,
        config: GraspConfig | None = None,
        dt: float = 0.02,
    ):
        super().__init__(robot, kinematics, config, dt)
        self.pick = pick

    def _run(self) -> Iterator[None]:
        yield from self._move_joints(self._carry_q(), self.pick.check_hold)


class Retreat(ArmSkill):
    """Back to the carry pose with the gripper open (arm clear of the floor and the camera)."""

    def _run(self) -> Iterator[None]:
        self.robot.set_gripper(GRIPPER_OPENING[1])
        yield from self._move_joints(self._carry_q())
