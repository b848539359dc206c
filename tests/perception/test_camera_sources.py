"""Camera perception sources of the robot skills (pgswarm.perception.camera_sources and its
parts: gaze, brick tracker, grasp session), on frames rendered by the twin.

Ground truth is read here only to score the estimates; while the sources run, every ground-truth
accessor (TwinRobot.oracle_*, Scene.robot_pose / brick_pose) raises if called from perception,
skills or grasp code.
"""

from __future__ import annotations

import math
import sys

import numpy as np
import pytest

from pgswarm.errors import ConfigError
from pgswarm.grasp import ArmKinematics
from pgswarm.perception.camera_config import CameraPerceptionConfig
from pgswarm.perception.camera_sources import CameraPerception, camera_sources
from pgswarm.perception.detector.shipped import load_detector
from pgswarm.scenario import load_scenario
from pgswarm.sim.scene import Scene
from pgswarm.sim.twin_robot import TwinRobot
from pgswarm.sim.twin_world import TwinWorld
from pgswarm.skills import RobotSkills

_GUARDED = (
    "pgswarm.perception",
    "pgswarm.grasp",
    "pgswarm.skills",
)
_PARK = [(-0.95, -0.8 + 0.1 * i) for i in range(10)] + [(-0.85, -0.8 + 0.1 * i) for i in range(6)]


@pytest.fixture(scope="module")
def layout():
    return load_scenario("brick_layering").layout("physical")


@pytest.fixture(scope="module")
def detector():
    return load_detector()


@pytest.fixture
def no_ground_truth(monkeypatch):
    """Make every ground-truth accessor raise when perception, skills or grasp code calls it
    (the test itself may still read the truth)."""

    def guard(original):
        def wrapped(*args, **kwargs):
            frame = sys._getframe(1)
            while frame is not None:
                name = frame.f_globals.get("__name__", "")
                if name.startswith(_GUARDED):
                    raise AssertionError(f"ground truth read from {name}")
                frame = frame.f_back
            return original(*args, **kwargs)

        return wrapped

    def oracle(*args, **kwargs):
        raise AssertionError("oracle accessor used by camera perception")

    def install():
        monkeypatch.setattr(TwinRobot, "oracle_pose", oracle)
        monkeypatch.setattr(TwinRobot, "oracle_brick", oracle)
        monkeypatch.setattr(Scene, "robot_pose", guard(Scene.robot_pose))
        monkeypatch.setattr(Scene, "brick_pose", guard(Scene.brick_pose))

    return install


def _camera_world(layout, detector, seed=0, pose=None, config=None):
    """A one-robot TwinWorld whose r0 skills run on the camera sources."""
    world = TwinWorld(layout, robots=1, seed=seed)
    if pose is not None:
        world.set_pose("r0", *pose)
    robot = world.robots["r0"]
    pose_source, brick_source = camera_sources(robot, layout, detector, config)
    world.skills["r0"] = RobotSkills(
        robot,
        layout,
        pose_source,
        brick_source,
        world._tables["r0"],
        np.random.default_rng([seed, 0]),
        dt=world.dt,
        kinematics=ArmKinematics(),
    )
    return world, pose_source, brick_source


def _run(world, seconds, twist=(0.0, 0.0), each=None):
    robot = world.robots["r0"]
    for _ in range(round(seconds / world.dt)):
        robot.set_base_twist(*twist)
        if each is not None:
            each()
        world.step()


def _pose_error(world, camera: CameraPerception) -> tuple[float, float]:
    tx, ty, tyaw = world.pose_of("r0")
    ex, ey, eyaw = camera.pipeline.pose
    return math.hypot(tx - ex, ty - ey), abs((tyaw - eyaw + math.pi) % (2 * math.pi) - math.pi)


def test_config_is_validated_and_sources_are_named(layout, detector) -> None:
    with pytest.raises(ConfigError, match="period") as err:
        CameraPerceptionConfig(period=0.0)
    assert err.value.key == "period"
    with pytest.raises(ConfigError) as err:
        CameraPerceptionConfig(min_sightings=0)
    assert err.value.key == "min_sightings"
    with pytest.raises(ConfigError) as err:
        CameraPerceptionConfig(initial_pose=(0.0, 1.0))  # type: ignore[arg-type]
    assert err.value.key == "initial_pose"
    world, pose, bricks = _camera_world(layout, detector)
    assert pose.perception == bricks.perception == "camera"
    assert world.skills["r0"].perception == "camera"
    assert pose.camera is bricks.camera  # one pipeline per robot
    # The walls bound the estimate (spinning wheels against a wall carry odometry through it).
    pose.camera.pipeline.filter.mean[:2] = (0.3, -1.6)
    world.step()
    x, y, _ = pose.pose()
    assert x == pytest.approx(0.3) and y == pytest.approx(-1.0 + pose.camera.config.footprint)
    assert pose.camera.clamped == 1


def test_pose_from_tags_and_odometry_after_a_loop(layout, detector, no_ground_truth) -> None:
    """Unknown start: the pan sweep finds a tag; then a 0.3 m-radius loop (9.4 s) on a floor
    cleared of bricks (a brick driven into makes the wheels slip: see the module doc)."""
    world, pose, _ = _camera_world(layout, detector, pose=(-0.3, -0.45, 0.0))
    _scatter(world, {})
    camera = pose.camera
    no_ground_truth()
    _run(world, 2.0)
    assert camera.fixes > 0, "no tag fix within 2 s of sweeping"
    errors: list[tuple[float, float]] = []
    _run(
        world,
        2 * math.pi / (2 / 3),
        (0.2, 2 / 3),
        lambda: errors.append(_pose_error(world, camera)),
    )
    pos = np.array([e[0] for e in errors])
    yaw = np.degrees([e[1] for e in errors])
    # Measured (seed 0): position max 1.6 cm, final 0.26 cm; heading max 0.8 deg.
    assert pos.max() < 0.03 and pos[-1] < 0.015
    assert yaw.max() < 2.0
    assert camera.frames >= 50  # 5 Hz over 11.4 s
    assert camera.fixes >= 20  # measured 34


def _scatter(world, keep: dict[int, tuple[float, float, float]]) -> None:
    """Bricks ``keep`` (handle -> x, y, yaw) where given, every other brick parked behind."""
    others = [h for h in world.brick_handles() if h not in keep]
    for h, (x, y) in zip(others, _PARK, strict=False):
        world.set_brick(h, x, y, 0.0)
    for h, (x, y, yaw) in keep.items():
        world.set_brick(h, x, y, yaw)


def test_bricks_found_with_stable_handles(layout, detector, no_ground_truth) -> None:
    start = (0.0, -0.5, 0.0)
    config = CameraPerceptionConfig(initial_pose=start, glance_every=0.0)
    world, _, bricks = _camera_world(layout, detector, pose=start, config=config)
    names = world._brick_names
    red, yellow, green, white = (
        world.brick_handles(c)[0] for c in ("red", "yellow", "green", "white")
    )
    placed = {
        red: (0.65, -0.45, 0.3),
        yellow: (0.8, -0.62, 1.2),
        green: (0.95, -0.35, -0.4),
        white: (0.7, -0.7, 0.0),
    }
    _scatter(world, placed)
    no_ground_truth()
    _run(world, 1.5)
    seen = {ob.handle: ob for ob in bricks.observe()}
    assert len(seen) == 4, seen
    matched: dict[int, int] = {}
    for ob in seen.values():
        errs = {h: math.hypot(ob.x - x, ob.y - y) for h, (x, y, _) in placed.items()}
        h = min(errs, key=errs.__getitem__)
        # Measured: 0.15-0.4 cm (the start pose is given; tags keep it).
        assert errs[h] < 0.015, (ob, errs)
        assert ob.colour == names[h].rsplit("_", 1)[0]
        matched[ob.handle] = h
    assert sorted(matched.values()) == sorted(placed)
    # Turn away (the bricks leave the view) and back: the same handles.
    _run(world, 2.0, (0.0, 0.8))
    away = {ob.handle for ob in bricks.observe()}
    assert set(seen) <= away  # kept while out of view
    _run(world, 2.0, (0.0, -0.8))
    _run(world, 1.0)
    back = {ob.handle: ob for ob in bricks.observe()}
    assert set(seen) <= set(back)
    for handle, h in matched.items():
        x, y, _ = placed[h]
        assert math.hypot(back[handle].x - x, back[handle].y - y) < 0.015  # measured <= 0.46 cm
    # Take a brick away where the camera can see: its track goes within a few frames.
    world.set_brick(red, *_PARK[-1])
    _run(world, 1.5)
    assert next(k for k, h in matched.items() if h == red) not in {
        ob.handle for ob in bricks.observe()
    }


def test_grasp_estimate_for_a_brick_out_of_the_driving_view(
    layout, detector, no_ground_truth
) -> None:
    """Seen at 0.65 m, driven up to (then out of the driving view), estimated for a grasp by the
    camera estimator between begin_grasp and end_grasp; then the camera goes back to the
    driving pose."""
    start = (0.0, -0.5, 0.0)
    config = CameraPerceptionConfig(initial_pose=start, glance_every=0.0)
    world, pose, bricks = _camera_world(layout, detector, pose=start, config=config)
    camera = pose.camera
    red = world.brick_handles("red")[0]
    name = world._brick_names[red]
    _scatter(world, {red: (0.68, -0.47, 0.5)})
    no_ground_truth()
    _run(world, 1.0)
    (ob,) = bricks.observe()
    _run(world, 1.5, (0.2, 0.0))  # 0.3 m closer: the brick is now below the view
    _run(world, 0.5)
    handle = ob.handle
    assert handle in {o.handle for o in bricks.observe()}
    assert bricks.estimate(handle) is not None and not camera.in_session  # the track's pose
    bricks.begin_grasp(handle)
    assert bricks.estimate(handle) is not None and camera.in_session
    _run(world, 1.5, each=lambda: bricks.estimate(handle))
    est = bricks.estimate(handle)
    assert est is not None
    truth = _local_truth(world, name)
    yaw_err = abs((est.yaw - truth[3] + math.pi / 2) % math.pi - math.pi / 2)
    # Measured: 1.1 mm, 0.7-1.2 deg (first fix 0.25 s after the first estimate() call).
    assert math.hypot(est.x - truth[0], est.y - truth[1]) < 0.005
    assert math.degrees(yaw_err) < 3.0
    assert bricks.estimate(handle + 1000) is None
    # Ticks that observe without an estimate keep the session; the pick's end ends it.
    world.step()
    bricks.observe()
    world.step()
    pose.pose()
    assert camera.in_session
    bricks.end_grasp()
    assert not camera.in_session and camera.sessions == 1
    _run(world, 1.0)
    tilt = world.robots["r0"].joint_states().position["tilt"]
    assert abs(tilt - config.drive_tilt) < 0.05


def _local_truth(world, name: str) -> np.ndarray:
    """(x, y, z, yaw) of a brick in the robot frame from the scene's truth (test only)."""
    x, y, yaw = world.pose_of("r0")
    pose = world.scene.brick_pose(name)
    c, s = math.cos(yaw), math.sin(yaw)
    w, qx, qy, qz = pose[3:7]
    # The brick's long (body y) axis in the world.
    ax, ay = 2 * (qx * qy - w * qz), 1 - 2 * (qx * qx + qz * qz)
    dx, dy = pose[0] - x, pose[1] - y
    return np.array([c * dx + s * dy, -s * dx + c * dy, pose[2], math.atan2(ay, ax) - yaw])


@pytest.mark.slow
def test_collect_delivers_a_brick_with_camera_perception(layout, detector, no_ground_truth):
    from pgswarm.behaviors.collect import Collect
    from pgswarm.core.status import Status

    world, _, _ = _camera_world(layout, detector, seed=0)
    skills = world.robot("r0")
    collect = Collect(skills, "red", "field", "area1", np.random.default_rng(0))
    no_ground_truth()
    delivered = 0
    while world.time < 120 and delivered < 1:
        delivered += collect.tick() is Status.SUCCESS
        world.step()
    assert delivered == 1, skills.events
    assert world.area_counts()[("area1", "red")] == 1
