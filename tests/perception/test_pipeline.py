"""The perception tick: pose fixes from rendered twin frames, odometry prediction, brick boxes to
world positions, frames processed once, border boxes dropped."""

from __future__ import annotations

import math

import numpy as np
import pytest

from pgswarm.perception.brick_localization import brick_position
from pgswarm.perception.camera import CameraIntrinsics
from pgswarm.perception.detector.boxes import Detection
from pgswarm.perception.pipeline import (
    PerceptionPipeline,
    camera_pose_in_world,
    intrinsics_of,
)
from pgswarm.perception.tag_map import TagMap
from pgswarm.robot import CameraFrame, Odometry
from pgswarm.scenario import load_scenario

K = CameraIntrinsics.from_fovy(42.0, 320, 240)
View = tuple[tuple[np.ndarray, np.ndarray], np.ndarray, CameraFrame, TagMap]


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


@pytest.fixture(scope="module")
def twin_view() -> View:
    """Robot r0 standing still 1.1 m in front of tag 0 (on the north wall), slightly turned,
    camera tilted 0.3 rad down and panned 0.1 rad: one rendered frame."""
    from pgswarm.sim.scene import SceneOptions, build_scene
    from pgswarm.sim.twin_robot import TwinRobot

    layout = load_scenario("brick_layering").layout("physical")
    scene = build_scene(layout, robots=1, bricks={}, seed=0, options=SceneOptions(sleep=False))
    r0 = scene.robot("r0")
    yaw = math.pi / 2 - 0.15
    q = scene.data.qpos
    q[r0.free_qpos : r0.free_qpos + 2] = (-0.62, -0.1)
    q[r0.free_qpos + 3 : r0.free_qpos + 7] = (math.cos(yaw / 2), 0.0, 0.0, math.sin(yaw / 2))
    q[r0.joints["pan"]] = 0.1
    q[r0.joints["tilt"]] = 0.3
    scene.data.qvel[:] = 0.0
    scene.set_state(scene.state())
    robot = TwinRobot(scene, "r0", camera_resolution=(320, 240))
    frame = robot.camera()
    truth = robot.oracle_pose()
    cam = r0.camera
    twin_camera = (
        scene.data.cam_xmat[cam].reshape(3, 3) @ np.diag([1.0, -1.0, -1.0]),
        scene.data.cam_xpos[cam].copy(),
    )
    robot.close()
    assert frame is not None
    return twin_camera, truth, frame, TagMap.from_layout(layout)


def test_stationary_robot_facing_a_tag_gets_a_fix_within_cm(twin_view: View) -> None:
    _, truth, frame, tag_map = twin_view
    # Start the filter 10 cm and 3 deg off: the fix must pull it in.
    start = truth + np.array([0.06, -0.08, 0.05])
    pipeline = PerceptionPipeline(tag_map, start, initial_std=np.array([0.1, 0.1, 0.1]))
    tick = pipeline.tick(Odometry((0.0, 0.0, 0.0), (0.0, 0.0), frame.stamp), frame)
    assert tick.new_frame and tick.tags == (0,)
    assert tick.fix is not None and tick.fix_accepted
    assert np.linalg.norm(tick.fix[:2] - truth[:2]) < 0.03
    assert abs(_wrap(tick.fix[2] - truth[2])) < math.radians(2.0)
    assert np.linalg.norm(tick.pose[:2] - truth[:2]) < 0.03
    assert tick.std[0] < 0.03


def test_pipeline_camera_chain_matches_the_twin_camera(twin_view: View) -> None:
    (r_twin, p_twin), truth, frame, _ = twin_view
    r, p = camera_pose_in_world(truth, frame.pan, frame.tilt)
    assert np.linalg.norm(p - p_twin) < 0.002
    angle = math.acos(np.clip((np.trace(r.T @ r_twin) - 1) / 2, -1, 1))
    assert angle < math.radians(0.3)
    k = intrinsics_of(frame)
    assert (k.width, k.height) == (320, 240) and k.cx == 160.0


def test_a_frame_is_processed_once() -> None:
    class Counting:
        calls = 0

        def detect(self, images: np.ndarray) -> list[list[Detection]]:
            Counting.calls += 1
            return [[]]

    tag_map = TagMap({}, {})
    pipeline = PerceptionPipeline(tag_map, np.zeros(3), brick_detector=Counting())
    frame = CameraFrame(np.zeros((240, 320, 3), np.uint8), None, K.matrix, 1.0, 0.0, 0.5)
    odom = Odometry((0.0, 0.0, 0.0), (0.0, 0.0), 1.0)
    assert pipeline.tick(odom, frame).new_frame
    assert not pipeline.tick(odom, frame).new_frame
    assert Counting.calls == 1


def test_odometry_increments_move_the_estimate_in_the_world_frame() -> None:
    pipeline = PerceptionPipeline(TagMap({}, {}), np.array([1.0, 2.0, math.pi / 2]))
    # The odometry frame starts elsewhere and turned: only increments count.
    pipeline.tick(Odometry((5.0, 5.0, math.pi), (0.0, 0.0), 0.0), None)
    tick = pipeline.tick(Odometry((4.0, 5.0, math.pi), (0.5, 0.0), 2.0), None)
    np.testing.assert_allclose(tick.pose, [1.0, 3.0, math.pi / 2], atol=1e-9)
    assert not tick.new_frame and tick.fix is None


def test_bricks_use_the_filtered_pose_and_drop_border_boxes() -> None:
    pose = np.array([0.3, -0.2, 0.4])
    pan, tilt = 0.1, 0.7
    pipeline = PerceptionPipeline(TagMap({}, {}), pose)
    frame = CameraFrame(np.zeros((240, 320, 3), np.uint8), None, K.matrix, 0.0, pan, tilt)
    inner = Detection((140.0, 150.0, 170.0, 165.0), 2, 0.9)
    border = Detection((300.0, 100.0, 320.0, 120.0), 0, 0.9)
    weak = Detection((100.0, 100.0, 120.0, 120.0), 1, 0.2)
    seen = pipeline.bricks(frame, boxes=[inner, border, weak])
    assert len(seen) == 1 and seen[0].color == "green"
    r, p = camera_pose_in_world(pose, pan, tilt)
    expected = brick_position(inner.box, None, K, r, p)
    assert expected is not None
    np.testing.assert_allclose(seen[0].position, expected.position)
    # And the position is in front of the robot, on the floor.
    ahead = seen[0].position[:2] - pose[:2]
    assert ahead @ np.array([math.cos(pose[2]), math.sin(pose[2])]) > 0.3
