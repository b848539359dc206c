"""The twin's ground-truth perception levels: ``truth`` is exact, ``oracle`` adds the fitted noise.

The oracle's statistics are checked against the shipped noise model's parameters
(pgswarm/perception/noise_model.yaml) within sampling tolerance; seeds make it deterministic.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from pgswarm.errors import ConfigError
from pgswarm.perception.oracle import BrickBand, LocalizationNoise, NoiseModel
from pgswarm.scenario import load_scenario
from pgswarm.sim.oracle_sources import (
    BrickFrameNoise,
    OracleBricks,
    OraclePose,
    TruthBricks,
    TruthPose,
    noise_label,
    oracle_sources,
)
from pgswarm.sim.twin_robot import TwinRobot
from pgswarm.sim.twin_world import TwinWorld
from pgswarm.skills import NeighbourTable, RobotSkills


@pytest.fixture(scope="module")
def layout():
    return load_scenario("brick_layering").layout("physical")


@pytest.fixture(scope="module")
def world(layout) -> TwinWorld:
    return TwinWorld(layout, robots=1, seed=0, perception="truth")


class _Clock:
    """Stands in for a TwinRobot: a settable time, a fixed true pose, bricks in the robot frame
    at given camera ranges (only the oracle_* accessors and joint states are read)."""

    def __init__(self, robot: TwinRobot, local: dict[str, np.ndarray]):
        self.scene = robot.scene
        self.t = 0.0
        self.true_pose = np.array([0.1, -0.2, 0.3])
        self.local = local
        self._robot = robot

    def time(self) -> float:
        return self.t

    def oracle_pose(self) -> np.ndarray:
        return self.true_pose.copy()

    def oracle_brick(self, name: str) -> np.ndarray:
        return self.local[name].copy()

    def joint_states(self):
        return self._robot.joint_states()


def test_truth_is_exact(world: TwinWorld) -> None:
    robot = world.robots["r0"]
    skills = world.robot("r0")
    assert (
        skills.perception == "truth" and world.fidelity == "twin (perception truth, grasp physics)"
    )
    assert np.array_equal(np.array(skills.pose()), robot.oracle_pose())
    for ob in skills.bricks.observe():
        name = world._brick_names[ob.handle]
        assert np.allclose(ob[2:5], world.scene.brick_pose(name)[:3], atol=1e-12)
        assert np.allclose(
            [ob.local.x, ob.local.y, ob.local.z, ob.local.yaw], robot.oracle_brick(name), atol=1e-12
        )
        est = skills.bricks.estimate(ob.handle)
        assert est is not None and est == ob.local
    assert skills.bricks.estimate(-1) is None


def test_oracle_pose_error_is_the_models_gauss_markov_process(world: TwinWorld) -> None:
    """Stationary std per axis within 15 % of the model's, lag correlation exp(-dt / tau)."""
    model = NoiseModel.load()
    loc = model.localization
    robot = world.robots["r0"]
    dt = 0.5
    errors = []
    for k in range(40):  # independent robots (seeds): the process is slow, so many short runs
        clock = _Clock(robot, {})
        pose = OraclePose(clock, model, seed=(5, k, 1))  # type: ignore[arg-type]
        for i in range(100):
            clock.t = i * dt
            errors.append(pose.error())
    e = np.array(errors).reshape(40, 100, 3)
    std = np.sqrt(np.mean(e**2, axis=(0, 1)))
    assert std[0] == pytest.approx(loc.position_std, rel=0.15)
    assert std[1] == pytest.approx(loc.position_std, rel=0.15)
    assert std[2] == pytest.approx(loc.yaw_std, rel=0.15)
    a, b = e[:, :-1, :].reshape(-1, 3), e[:, 1:, :].reshape(-1, 3)
    rho = np.mean(a * b, axis=0) / np.mean(a * a, axis=0)
    assert rho == pytest.approx([math.exp(-dt / loc.correlation_time)] * 3, abs=0.05)
    # Asked twice in one tick: the same estimate (the error advances with time only).
    clock = _Clock(robot, {})
    pose = OraclePose(clock, model, seed=1)  # type: ignore[arg-type]
    assert pose.pose() == pose.pose()


def _model() -> NoiseModel:
    return NoiseModel(
        LocalizationNoise(0.0, 0.0, 0.0),
        (BrickBand(0.4, 1.0, 0.004, 0.2), BrickBand(1.0, 2.0, 0.01, 0.0)),
        {},
    )


def test_oracle_bricks_follow_the_bands(world: TwinWorld) -> None:
    """Per frame: miss rate and per-axis position std of the band at the brick's camera range;
    out of every band: never reported; height and yaw exact; fresh noise each frame only."""
    robot = world.robots["r0"]
    names = ["red_0", "red_1", "red_2"]
    local = {
        "red_0": np.array([0.35, 0.0, 0.0096, 0.2]),  # camera range ~0.6 m: first band
        "red_1": np.array([1.3, 0.2, 0.0096, -0.4]),  # ~1.4 m: second band
        "red_2": np.array([2.5, 0.0, 0.0096, 0.0]),  # > 2 m: outside every band
    }
    clock = _Clock(robot, local)
    model = _model()
    pose = OraclePose(clock, model, seed=0)  # type: ignore[arg-type]
    bricks = OracleBricks(clock, names, pose, seed=3)  # type: ignore[arg-type]
    frames = 3000
    errs: dict[int, list[np.ndarray]] = {0: [], 1: []}
    for f in range(frames):
        clock.t = f * 0.2
        seen = {ob.handle: ob for ob in bricks.observe()}
        assert 2 not in seen
        for h in (0, 1):
            if h in seen:
                ob = seen[h]
                errs[h].append(np.array([ob.local.x, ob.local.y]) - local[names[h]][:2])
                assert ob.local.z == local[names[h]][2]
                assert ob.local.yaw == pytest.approx(local[names[h]][3], abs=1e-12)
        clock.t += 0.05  # a later tick of the same frame: the same report
        again = {ob.handle: ob for ob in bricks.observe()}
        assert {h: o.local for h, o in again.items()} == {h: o.local for h, o in seen.items()}
    e0, e1 = np.array(errs[0]), np.array(errs[1])
    # A miss keeps the last report: count the frames where the report changed.
    changed0 = np.count_nonzero(np.any(np.diff(e0, axis=0) != 0, axis=1)) + 1
    assert 1 - changed0 / frames == pytest.approx(0.2, abs=0.03)
    assert np.std(np.unique(e0, axis=0), axis=0) == pytest.approx([0.004, 0.004], rel=0.15)
    assert len(np.unique(e1, axis=0)) == frames  # miss rate 0: a new report every frame
    assert np.std(e1, axis=0) == pytest.approx([0.01, 0.01], rel=0.15)
    # The grasp estimate: truth plus this frame's error, never missed, even out of band.
    est = bricks.estimate(2)
    assert est is not None and est.z == local["red_2"][2] and est.yaw == local["red_2"][3]
    assert abs(est.x - 2.5) < 0.06


def test_oracle_bricks_are_placed_through_the_pose_estimate(world: TwinWorld) -> None:
    robot = world.robots["r0"]
    local = {"red_0": np.array([0.4, 0.1, 0.0096, 0.0])}
    clock = _Clock(robot, local)
    model = NoiseModel(LocalizationNoise(0.05, 0.1, 1.0), (BrickBand(0.4, 2.0, 0.0, 0.0),), {})
    pose = OraclePose(clock, model, seed=2)  # type: ignore[arg-type]
    bricks = OracleBricks(clock, ["red_0"], pose, seed=2)  # type: ignore[arg-type]
    (ob,) = bricks.observe()
    ex, ey, eyaw = pose.pose()
    c, s = math.cos(eyaw), math.sin(eyaw)
    assert (ob.x, ob.y) == pytest.approx((ex + c * 0.4 - s * 0.1, ey + s * 0.4 + c * 0.1))
    assert (ob.local.x, ob.local.y) == pytest.approx((0.4, 0.1))  # relative to the robot: exact


def test_oracle_noise_is_seeded_per_robot(layout) -> None:
    def run(seed: int) -> list[tuple]:
        world = TwinWorld(layout, robots=2, seed=seed, perception="oracle")
        out = []
        for _ in range(12):
            world.step()
            for name in world.robot_ids:
                s = world.robot(name)
                out.append((s.pose(), tuple(s.bricks.observe())))
        return out

    a, b, c = run(4), run(4), run(5)
    assert a == b
    assert a != c
    world = TwinWorld(layout, robots=2, seed=4, perception="oracle")
    r0, r1 = (world.robot(n).pose() for n in ("r0", "r1"))
    e0 = np.array(r0) - world.robots["r0"].oracle_pose()
    e1 = np.array(r1) - world.robots["r1"].oracle_pose()
    assert not np.allclose(e0, e1)  # each robot its own noise
    assert np.all(np.abs(e0) > 0)


def test_frame_noise_draws_do_not_depend_on_what_is_asked() -> None:
    model = _model()
    one, two = BrickFrameNoise(model, 9, 3), BrickFrameNoise(model, 9, 3)
    one.new_frame(0.0)
    two.new_frame(0.0)
    two.draw(0, 0.5)
    assert np.array_equal(one.draw(1, 1.5)[1], two.draw(1, 1.5)[1])
    assert one.draw(2, 5.0) == (True, pytest.approx(np.zeros(2)))  # outside every band
    assert not one.new_frame(0.1) and one.new_frame(0.2)


def test_fidelity_names_the_noise_model(layout) -> None:
    world = TwinWorld(layout, robots=1, bricks={}, seed=0)
    assert world.perception == "oracle"
    label = noise_label()
    assert (
        label.startswith("noise model noise_model.yaml sha256:") and len(label.split(":")[1]) == 12
    )
    assert world.fidelity == f"twin (perception oracle ({label}), grasp physics)"


def test_sources_and_levels_are_checked(layout, world: TwinWorld) -> None:
    with pytest.raises(ConfigError, match="levels: 'camera', 'oracle', 'truth'"):
        TwinWorld(layout, robots=1, bricks={}, perception="xray")
    robot = world.robots["r0"]
    names = list(world.scene.bricks)
    pose, bricks = oracle_sources(robot, names, 0, 0)
    assert pose.perception == bricks.perception == "oracle"
    truth_pose, truth_bricks = TruthPose(robot), TruthBricks(robot, names)
    assert truth_pose.perception == truth_bricks.perception == "truth"
    with pytest.raises(ConfigError, match="different perception levels"):
        RobotSkills(
            robot,
            layout,
            truth_pose,
            bricks,
            NeighbourTable(max_age=1.0),
            np.random.default_rng(0),
        )


def test_a_lifted_brick_stays_reported_and_an_unrefreshed_one_expires(world: TwinWorld) -> None:
    """Nearer than the first band (a held brick): every frame, the first band's error, never
    missed; beyond the last band: the last report stands KEEP seconds, then it is dropped."""
    robot = world.robots["r0"]
    local = {
        "red_0": np.array([0.2, 0.0, 0.3, 0.0]),  # in the gripper: ~0.2 m from the camera
        "red_1": np.array([1.3, 0.0, 0.0096, 0.0]),
    }
    clock = _Clock(robot, local)
    model = NoiseModel(LocalizationNoise(0.0, 0.0, 0.0), (BrickBand(0.4, 2.0, 0.002, 0.9),), {})
    pose = OraclePose(clock, model, seed=0)  # type: ignore[arg-type]
    bricks = OracleBricks(clock, ["red_0", "red_1"], pose, seed=1, keep=1.0)  # type: ignore[arg-type]
    reports = []
    for f in range(50):
        clock.t = f * 0.2
        seen = {ob.handle: ob for ob in bricks.observe()}
        assert 0 in seen  # never missed, though the band's miss rate is 0.9
        reports.append(seen[0].local.x)
    assert len(set(reports)) == 50 and np.std(reports) == pytest.approx(0.002, rel=0.5)
    local["red_1"][0] = 3.0  # now beyond the last band
    assert 1 in {ob.handle for ob in bricks.observe()}
    clock.t += 0.2
    assert 1 in {ob.handle for ob in bricks.observe()}  # the last report stands
    clock.t += 1.2
    assert 1 not in {ob.handle for ob in bricks.observe()}  # dropped after keep
