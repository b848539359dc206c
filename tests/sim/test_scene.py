"""Composed scenes: every scene steps under noisy control without warnings; names, placement,
determinism by seed, island sleeping that changes nothing, and clear errors."""

from __future__ import annotations

import hashlib
import math
import os
import subprocess
import sys

import mujoco
import numpy as np
import pytest

from pgswarm.errors import ConfigError, PgswarmError
from pgswarm.models import BRICK_HALF_SIZE
from pgswarm.scenario import load_scenario
from pgswarm.sim.babble import babble
from pgswarm.sim.scene import ROBOT_ACTUATORS, Scene, SceneOptions, build_scene

BRICK_LAYERING = load_scenario("brick_layering")
TWO_WALLS = load_scenario("two_walls")
PHYSICAL = BRICK_LAYERING.layout("physical")

SCENES = [
    pytest.param(BRICK_LAYERING.layout("physical"), None, id="brick_layering-physical"),
    pytest.param(TWO_WALLS.layout("physical"), None, id="two_walls-physical"),
    pytest.param(BRICK_LAYERING.layout("large"), 3, id="brick_layering-large-3"),
    pytest.param(TWO_WALLS.layout("large"), 2, id="two_walls-large-2"),
    pytest.param(
        BRICK_LAYERING.layout("large"), 64, id="brick_layering-large-64", marks=pytest.mark.slow
    ),
]


def _run_noisy(scene: Scene, seconds: float, seed: int, period: float = 0.05) -> None:
    rng = np.random.default_rng(seed)
    steps = round(period / scene.dt)
    for _ in range(round(seconds / period)):
        babble(scene, rng, wheel_speed=15.0, arms=True)
        scene.step(steps)


@pytest.mark.parametrize(("layout", "robots"), SCENES)
def test_every_scene_steps_one_second_of_noisy_control_without_warnings(layout, robots) -> None:
    scene = build_scene(layout, robots=robots, seed=11)
    n_robots = layout.robots if robots is None else robots
    assert list(scene.robots) == [f"r{i}" for i in range(n_robots)]
    assert len(scene.bricks) == sum(layout.bricks.values())
    start = np.array([scene.robot_pose(r) for r in scene.robots])
    _run_noisy(scene, 1.0, seed=3)
    assert scene.time == pytest.approx(1.0)
    assert scene.warnings() == {}
    assert np.all(np.isfinite(scene.data.qpos)) and np.all(np.isfinite(scene.data.qvel))
    poses = np.array([scene.robot_pose(r) for r in scene.robots])
    assert np.abs(poses - start)[:, :2].max() > 0.01, "robots did not drive"
    half = np.array(layout.arena) / 2
    assert np.all(np.abs(poses[:, :2]) < half), "a robot left the arena"
    for name in scene.bricks:
        pos = scene.brick_pose(name)[:3]
        assert np.all(np.abs(pos[:2]) < half) and pos[2] > 0.005, name
    # Robots stay upright on the floor: base height within 5 mm.
    base_z = [scene.data.qpos[r.free_qpos + 2] for r in scene.robots.values()]
    assert np.max(np.abs(base_z)) < 0.005


def test_names_follow_the_model_contract() -> None:
    scene = build_scene(PHYSICAL, robots=2, bricks={"red": 2, "white": 1}, seed=0)
    model = scene.model
    assert list(scene.bricks) == ["red_0", "red_1", "white_0"]
    for name, robot in scene.robots.items():
        assert set(ROBOT_ACTUATORS) <= set(robot.actuators)
        for actuator, index in robot.actuators.items():
            assert model.actuator(index).name == f"{name}/{actuator}"
        assert model.camera(robot.camera).name == f"{name}/camera"
        assert model.body(robot.body).name == f"{name}/base"
        assert model.sensor(f"{name}/gyro").id >= 0
    for name, brick in scene.bricks.items():
        assert model.body(brick.body).name == f"{name}/brick"
        geom = model.geom(f"{name}/brick_collision")
        mat = model.mat_rgba[int(geom.matid[0])]
        assert (mat[0] > 0.5 > mat[2]) if brick.color == "red" else mat.min() > 0.8


def test_initial_placement_rests_in_the_field_without_overlap() -> None:
    scene = build_scene(PHYSICAL, seed=4)
    mujoco.mj_forward(scene.model, scene.data)
    robots = np.array([scene.robot_pose(r) for r in scene.robots])
    assert np.allclose(robots, scene.placement.robots)
    assert np.all(PHYSICAL.field.contains(robots[:, :2]))
    for name, brick in scene.bricks.items():
        pose = scene.brick_pose(name)
        assert np.allclose(pose[:2], scene.placement.bricks[name][:2])
        assert pose[2] == pytest.approx(BRICK_HALF_SIZE[2], abs=1e-9), (
            "brick must rest on the floor"
        )
        yaw = 2 * math.atan2(pose[6], pose[3])
        assert math.isclose(
            math.remainder(yaw - scene.placement.bricks[name][2], 2 * math.tau), 0, abs_tol=1e-9
        )
        del brick
    base_z = [scene.data.qpos[r.free_qpos + 2] for r in scene.robots.values()]
    assert np.allclose(base_z, 0.0, atol=1e-9), "wheels must start on the floor"
    # Nothing touches anything but the floor at the start.
    floor = scene.model.geom("floor").id
    for c in scene.data.contact[: scene.data.ncon]:
        assert floor in (c.geom1, c.geom2), (
            scene.model.geom(c.geom1).name,
            scene.model.geom(c.geom2).name,
        )
    # Arms start in the model's sleep keyframe, actuators holding it.
    shoulder = scene.robots["r0"]
    assert scene.data.qpos[shoulder.joints["shoulder"]] == pytest.approx(-1.1)
    assert scene.data.ctrl[shoulder.actuators["shoulder"]] == pytest.approx(-1.1)
    scene.step(250)
    assert np.abs(np.array([scene.robot_pose(r) for r in scene.robots]) - robots).max() < 1e-3


def test_build_is_deterministic_by_seed() -> None:
    a = build_scene(PHYSICAL, seed=21)
    b = build_scene(PHYSICAL, seed=21)
    c = build_scene(PHYSICAL, seed=22)
    assert np.array_equal(a.data.qpos, b.data.qpos)
    assert not np.allclose(a.data.qpos, c.data.qpos)
    _run_noisy(a, 0.4, seed=9)
    _run_noisy(b, 0.4, seed=9)
    assert np.array_equal(a.data.qpos, b.data.qpos) and np.array_equal(a.data.qvel, b.data.qvel)
    state = a.state()
    a.reset()
    assert a.time == 0.0 and np.array_equal(a.data.qpos, build_scene(PHYSICAL, seed=21).data.qpos)
    a.set_state(state)
    assert np.array_equal(a.data.qpos, b.data.qpos)


def _push_brick(
    sleep: bool, nudge: float = 0.0, tolerance: float | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """r0 drives into red_0 (put 0.3 m ahead, nudged by ``nudge`` [m] along x, then left 0.5 s to
    settle and fall asleep); the others babble. ``tolerance``: the constraint solver's tolerance
    instead of the model's (a change of the solution within the solver's own convergence band).
    Returns robot poses (30, N, 3) every 50 ms and the distance the brick moved [m]."""
    scene = build_scene(PHYSICAL, seed=5, options=SceneOptions(sleep=sleep))
    if tolerance is not None:
        scene.model.opt.tolerance = tolerance
    assert bool(scene.model.opt.enableflags & mujoco.mjtEnableBit.mjENBL_SLEEP) == sleep
    x, y, yaw = scene.robot_pose("r0")
    adr = scene.brick("red_0").qpos
    scene.data.qpos[adr : adr + 2] = [x + 0.3 * math.cos(yaw) + nudge, y + 0.3 * math.sin(yaw)]
    mujoco.mj_forward(scene.model, scene.data)
    scene.step(250)
    tree = scene.model.body_treeid[scene.brick("red_0").body]
    assert (scene.data.tree_asleep[tree] >= 0) == sleep, "red_0 should sleep exactly when enabled"
    before = scene.brick_pose("red_0")
    rng = np.random.default_rng(2)
    path = []
    for _ in range(30):
        babble(scene, rng, arms=True)
        for wheel in ("left_wheel", "right_wheel"):
            scene.set_control("r0", wheel, 12.0)
        scene.step(25)
        path.append([scene.robot_pose(r) for r in scene.robots])
    assert scene.warnings() == {}
    return np.array(path), np.linalg.norm(scene.brick_pose("red_0")[:2] - before[:2])


def test_sleeping_changes_nothing_beyond_contact_chaos() -> None:
    """Island sleeping moves no robot by more than the chaos of this very run already does.

    Sleeping is not bit-neutral, and need not be: a brick that slept rests ~17 um lower, and
    MuJoCo 4.1 also perturbs robots that touch no sleeper at round-off level (4.0.1: exactly 0).
    So each robot's deviation asleep vs awake (the largest of |dx|, |dy| [m], |dyaw| [rad] in
    each 50 ms sample) is held to this run's own chaos: the larger deviation that either of two
    changes of no physical meaning makes, a 10 um nudge of the brick or the solver tolerance
    1e-8 -> 1e-10 (another solution within the solver's convergence band, as a new release's
    solver may give), as a running maximum over time, times 10, plus 1 um.

    Measured (seed 5; 4.0.1 / 4.1.0, one number where both agree):
    - r0 (pushes the brick): sleep moves it 2.0e-2 / 2.2e-2; chaos: nudge 1.8e-2 / 1.1e-2,
      tolerance 8.0e-2 / 1.0e-1 (its full-speed start slips: 1.2e-2 by the second sample);
      worst sample at 0.053 / 0.045 of its bound.
    - r1..r3 (touch nothing but the floor): sleep moves them 0 / 4.2e-8 (r2, last 3 samples);
      chaos: nudge 0; tolerance 2.2e-2 for r1 from t = 1.2 s on (its babbling tips it at a
      sensitive moment), 8.2e-7 (r2) and 1.6e-6 (r3); worst sample at 0 / 4.5e-3 of its bound.

    The old bounds: 1e-9 on r1..r3 (failed on 4.1.0 at 4.2e-8), exact equality of r0 before it
    reaches the brick (held, but is equality across settings) and r0 within 3x the nudge's
    chaos (0.37 / 0.64 of it). The new bound keeps its teeth: 93% of the quiet
    robots' samples have one under 0.1 mm (asserted: 80%), and adding 1 mm to r1, r2 or r3's
    sleeping path from sample 10 on exceeds it 85x to 150x.
    """
    asleep, moved = _push_brick(sleep=True)
    awake, _ = _push_brick(sleep=False)
    nudged, _ = _push_brick(sleep=False, nudge=1e-5)
    tighter, _ = _push_brick(sleep=False, tolerance=1e-10)
    assert moved > 0.05, "r0 did not push the brick"

    def deviation(path: np.ndarray) -> np.ndarray:
        """(30, N): the largest of |dx|, |dy| [m], |dyaw| [rad] from the awake run."""
        return np.abs(path - awake).max(axis=2)

    chaos = np.maximum.accumulate(np.maximum(deviation(nudged), deviation(tighter)), axis=0)
    bound = 10 * chaos + 1e-6
    ratio = deviation(asleep) / bound
    worst = np.unravel_index(int(ratio.argmax()), ratio.shape)
    assert ratio.max() <= 1.0, (
        f"sleeping moved r{worst[1]} by {deviation(asleep)[worst]:.2e} at sample {worst[0]}; "
        f"bound {bound[worst]:.2e} (chaos {chaos[worst]:.2e})"
    )
    assert np.mean(bound[:, 1:] < 1e-4) >= 0.8, "the chaos bound no longer catches a 0.1 mm bug"


def test_bad_requests_are_clear_errors() -> None:
    with pytest.raises(ConfigError, match=r"unknown brick colour 'blue'.*'green'"):
        build_scene(PHYSICAL, bricks={"blue": 1})
    with pytest.raises(ConfigError, match="non-negative integer"):
        build_scene(PHYSICAL, robots=-1)
    with pytest.raises(ConfigError, match=r"layouts\.physical\.field.*too crowded for 40 robots"):
        build_scene(PHYSICAL, robots=40)
    with pytest.raises(ConfigError, match=r"no keyframe 'nap'.*'home', 'sleep'"):
        build_scene(PHYSICAL, robots=1, options=SceneOptions(arm_keyframe="nap"))
    scene = build_scene(PHYSICAL, robots=2, bricks={}, seed=0)
    with pytest.raises(PgswarmError, match=r"robot 'r7' not in scene; robots: r0, r1"):
        scene.set_control("r7", "waist", 0.0)
    with pytest.raises(PgswarmError, match="no actuator 'wrist_rotate'"):
        scene.set_control("r0", "wrist_rotate", 0.0)
    with pytest.raises(PgswarmError, match="finite"):
        scene.set_control("r0", "waist", float("nan"))


def test_placement_does_not_depend_on_the_hash_seed() -> None:
    """The same seed gives the same initial state in a process with another PYTHONHASHSEED."""
    code = (
        "from pgswarm.scenario import load_scenario; from pgswarm.sim.scene import build_scene; "
        "import hashlib; s = build_scene(load_scenario('two_walls').layout(), seed=8); "
        "print(hashlib.sha256(s.data.qpos.tobytes()).hexdigest())"
    )
    digests = set()
    for hash_seed in ("1", "987"):
        env = {**os.environ, "PYTHONHASHSEED": hash_seed}
        out = subprocess.run(
            [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
        )
        digests.add(out.stdout.strip())
    local = build_scene(TWO_WALLS.layout(), seed=8).data.qpos.tobytes()
    assert digests == {hashlib.sha256(local).hexdigest()}
