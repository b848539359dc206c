"""Robot camera renders: an arena tag is seen where the tag map, projected through the camera,
says it is (detected with pupil_apriltags in a 320 x 240 EGL frame, shadows off)."""

from __future__ import annotations

import math
import os

os.environ.setdefault("MUJOCO_GL", "egl")

import mujoco
import numpy as np
import pytest

from pgswarm.errors import PgswarmError
from pgswarm.perception import TagDetector
from pgswarm.scenario import load_scenario
from pgswarm.sim.render import Renderer, camera_matrix, project
from pgswarm.sim.scene import Scene, build_scene
from pgswarm.sim.tags import tag_corners

LAYOUT = load_scenario("brick_layering").layout("physical")
LARGE = load_scenario("two_walls").layout("large")
WIDTH, HEIGHT = 320, 240


def _pose_robot(scene: Scene, x: float, y: float, yaw: float, tilt: float) -> None:
    robot = scene.robots["r0"]
    adr = robot.free_qpos
    scene.data.qpos[adr : adr + 7] = [x, y, 0, math.cos(yaw / 2), 0, 0, math.sin(yaw / 2)]
    scene.data.qpos[robot.joints["tilt"]] = tilt
    scene.data.qpos[robot.joints["pan"]] = 0.0
    mujoco.mj_forward(scene.model, scene.data)


@pytest.fixture(scope="module")
def renderer_and_scene():
    scene = build_scene(LAYOUT, robots=1, bricks={"red": 2}, seed=0)
    with Renderer(scene.model, WIDTH, HEIGHT) as renderer:
        yield renderer, scene


def test_large_layout_tag_is_seen_where_the_map_says() -> None:
    scene = build_scene(LARGE, robots=1, bricks={}, seed=0)
    with Renderer(scene.model, WIDTH, HEIGHT) as renderer:
        _pose_robot(scene, 2.5, -3.6, math.atan2(-1.4, 1.0), tilt=0.2)
        _check_tag(renderer, scene, LARGE, tag_id=2)


@pytest.mark.parametrize(
    ("tag_id", "x", "y", "yaw"),
    [(1, 0.25, 0.1, 0.0), (0, -0.6, -0.1, math.pi / 2), (3, -0.3, -0.2, math.pi)],
)
def test_robot_camera_sees_the_tag_where_the_map_says(renderer_and_scene, tag_id, x, y, yaw):
    renderer, scene = renderer_and_scene
    _pose_robot(scene, x, y, yaw, tilt=0.3)
    _check_tag(renderer, scene, LAYOUT, tag_id)


def _check_tag(renderer: Renderer, scene: Scene, layout, tag_id: int) -> None:
    image = renderer.rgb(scene.data, scene.robots["r0"].camera)
    assert image.shape == (HEIGHT, WIDTH, 3) and image.dtype == np.uint8
    gray = np.ascontiguousarray(image.mean(axis=2).astype(np.uint8))
    detections = TagDetector().detect(gray)
    assert [d.tag_id for d in detections] == [tag_id]
    tag = next(t for t in layout.tags if t.id == tag_id)
    expected = project(scene.model, scene.data, "r0/camera", tag_corners(tag), WIDTH, HEIGHT)
    seen = detections[0].corners  # TagDetector gives the map's corner order
    assert np.abs(seen - expected).max() < 1.5, (seen, expected)
    side = np.linalg.norm(expected[1] - expected[0])
    assert side > 17, "tag too small to be a fair check"


def test_projection_matches_the_camera_model(renderer_and_scene) -> None:
    renderer, scene = renderer_and_scene
    _pose_robot(scene, 0.0, 0.0, 0.0, tilt=0.3)
    cam = scene.robots["r0"].camera
    k = camera_matrix(scene.model, cam, WIDTH, HEIGHT)
    assert k[0, 0] == pytest.approx(HEIGHT / 2 / math.tan(math.radians(21)))
    centre = scene.data.cam_xpos[cam]
    forward = -scene.data.cam_xmat[cam].reshape(3, 3)[:, 2]
    uv = project(
        scene.model, scene.data, cam, np.array([centre + forward, centre - forward]), WIDTH, HEIGHT
    )
    assert np.allclose(uv[0], [WIDTH / 2, HEIGHT / 2]) and np.all(np.isnan(uv[1]))
    # Depth along the optical axis to the wall ahead (east wall face, x = 1.2; below its top).
    depth = renderer.depth(scene.data, cam)
    assert depth.shape == (HEIGHT, WIDTH)
    ahead = (1.2 - centre[0]) / forward[0]
    assert 0 < (centre + ahead * forward)[2] < LAYOUT.wall_height
    assert depth[HEIGHT // 2, WIDTH // 2] == pytest.approx(ahead, abs=0.01)
    with pytest.raises(PgswarmError, match="no camera 'r9/camera'"):
        renderer.rgb(scene.data, "r9/camera")


def test_segmentation_shows_a_brick_where_its_centre_projects(renderer_and_scene) -> None:
    renderer, scene = renderer_and_scene
    _pose_robot(scene, 0.0, -0.2, 0.0, tilt=0.6)
    brick = scene.bricks["red_0"]
    adr = brick.qpos
    scene.data.qpos[adr : adr + 7] = [0.55, -0.2, 0.0096, 1, 0, 0, 0]
    mujoco.mj_forward(scene.model, scene.data)
    ids = renderer.segmentation(scene.data, scene.robots["r0"].camera)
    assert ids.shape == (HEIGHT, WIDTH) and ids.dtype == np.int32
    u, v = project(
        scene.model, scene.data, "r0/camera", scene.data.xpos[[brick.body]], WIDTH, HEIGHT
    )[0]
    seen = ids[int(v), int(u)]
    assert seen >= 0 and scene.model.geom_bodyid[seen] == brick.body
    assert (ids == -1).sum() < ids.size  # the floor is a geom too


def _depth_edges(depth: np.ndarray, step: float = 0.02) -> np.ndarray:
    """(H, W) bool: pixels whose 3 x 3 neighbourhood spans more than ``step`` [m] of depth."""
    pad = np.pad(depth, 1, mode="edge")
    h, w = depth.shape
    shifts = np.stack([pad[i : i + h, j : j + w] for i in range(3) for j in range(3)])
    return (shifts.max(axis=0) - shifts.min(axis=0)) > step


@pytest.mark.parametrize(
    ("x", "y", "yaw", "tilt"),
    [(0.0, 0.0, 0.0, 0.3), (0.25, 0.1, 0.0, 0.6), (-0.6, -0.1, math.pi / 2, 0.2)],
)
def test_rgbd_is_one_pass_with_rgbs_colour_and_depths_depth(
    renderer_and_scene, x: float, y: float, yaw: float, tilt: float
) -> None:
    """rgbd's colour is rgb()'s, bit for bit. Its depth is the colour pass's multisampled
    depth buffer, depth() a second, segmented pass without multisampling: on surfaces within
    the D435's 10 m (away from depth edges, where a pixel's samples straddle two surfaces) they
    agree to a few mm (measured: 99.9th percentile <= 3.9 mm, max 11.8 mm over six views)."""
    renderer, scene = renderer_and_scene
    _pose_robot(scene, x, y, yaw, tilt)
    cam = scene.robots["r0"].camera
    rgb, depth = renderer.rgbd(scene.data, cam)
    assert rgb.dtype == np.uint8 and rgb.shape == (HEIGHT, WIDTH, 3)
    assert depth.dtype == np.float32 and depth.shape == (HEIGHT, WIDTH)
    assert np.array_equal(rgb, renderer.rgb(scene.data, cam))
    two_pass = renderer.depth(scene.data, cam)
    both = np.isfinite(depth) & np.isfinite(two_pass) & (two_pass <= 10.0)
    smooth = both & ~_depth_edges(two_pass)
    assert smooth.sum() > 0.2 * smooth.size
    diff = np.abs(depth - two_pass)[smooth]
    assert np.median(diff) < 0.0015 and np.percentile(diff, 99.9) < 0.005 and diff.max() < 0.02


def test_rgbd_depth_equals_depth_without_multisampling() -> None:
    """With no multisampling the one pass reads exactly the depth the second pass does: the
    metric conversion is mujoco.Renderer's (any slip in it would show here)."""
    scene = build_scene(LAYOUT, robots=1, bricks={"red": 2}, seed=0)
    scene.model.vis.quality.offsamples = 0
    with Renderer(scene.model, WIDTH, HEIGHT) as renderer:
        _pose_robot(scene, -0.3, -0.2, math.pi, tilt=0.1)
        cam = scene.robots["r0"].camera
        rgb, depth = renderer.rgbd(scene.data, cam)
        two_pass = renderer.depth(scene.data, cam)
        seen = two_pass <= 10.0  # geoms (the sky is the far plane in depth(), the skybox here)
        assert seen.sum() > 0.2 * seen.size
        assert np.array_equal(depth[seen], two_pass[seen])
        assert np.array_equal(rgb, renderer.rgb(scene.data, cam))
