"""Camera pose from tags: exact synthetic projections, noise, ambiguity, and the tag map file."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from pgswarm.errors import ConfigError
from pgswarm.perception import (
    CameraIntrinsics,
    TagDetection,
    TagDetector,
    TagMap,
    estimate_camera_pose,
)
from pgswarm.scenario import load_scenario

K = CameraIntrinsics.from_fovy(42.0, 640, 480)


def _look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    """(3, 3) world <- camera rotation of an OpenCV camera at eye looking at target (z up)."""
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    return np.stack([x, y, z], axis=1)


def _detections(
    tag_map: TagMap, r_wc: np.ndarray, eye: np.ndarray, noise_px: float = 0.0, seed: int = 0
) -> list[TagDetection]:
    rng = np.random.default_rng(seed)
    found = []
    for tag_id, corners in tag_map.corners.items():
        cam = (corners - eye) @ r_wc  # world -> camera
        if np.any(cam[:, 2] <= 0.05):
            continue
        px = K.project(cam) + rng.normal(0, noise_px, (4, 2))
        if np.any(px < 0) or np.any(px[:, 0] >= K.width) or np.any(px[:, 1] >= K.height):
            continue
        found.append(TagDetection(tag_id, px, px.mean(0), 50.0, 0))
    return found


@pytest.fixture(scope="module")
def tag_map() -> TagMap:
    return TagMap.from_layout(load_scenario("brick_layering").layout("physical"))


def test_exact_projection_recovers_the_pose(tag_map: TagMap) -> None:
    eye = np.array([0.2, -0.3, 0.5])
    r_wc = _look_at(eye, np.array([-0.7, 1.0, 0.15]))  # toward tag 0 on the north wall
    found = _detections(tag_map, r_wc, eye)
    assert [d.tag_id for d in found] == [0]
    est = estimate_camera_pose(found, tag_map, K)
    assert est is not None
    assert np.linalg.norm(est.position - eye) < 1e-6
    assert np.allclose(est.rotation, r_wc, atol=1e-6)
    assert est.reprojection_px < 1e-6


def test_two_tags_with_noise_stay_within_a_centimetre(tag_map: TagMap) -> None:
    eye = np.array([-0.6, -0.6, 0.5])
    r_wc = _look_at(eye, np.array([-1.2, 0.5, 0.15]))  # sees tags 0 (north) and 3 (west)
    errors = []
    for seed in range(20):
        found = _detections(tag_map, r_wc, eye, noise_px=0.3, seed=seed)
        assert {d.tag_id for d in found} == {0, 3}
        est = estimate_camera_pose(found, tag_map, K)
        assert est is not None and not est.ambiguous
        errors.append(np.linalg.norm(est.position - eye))
    assert np.median(errors) < 0.01, errors


def test_unknown_tags_are_ignored(tag_map: TagMap) -> None:
    stray = TagDetection(42, np.zeros((4, 2)), np.zeros(2), 50.0, 0)
    assert estimate_camera_pose([stray], tag_map, K) is None


def test_rendered_tag_end_to_end() -> None:
    """Warp a generated tag into an image through a known camera, detect it, recover the pose."""
    layout = load_scenario("brick_layering").layout("physical")
    tag = next(t for t in layout.tags if t.id == 1)  # east wall, facing -x
    tag_map = TagMap.from_layout(layout)
    eye = np.array([0.3, 0.2, 0.45])
    r_wc = _look_at(eye, np.array(tag.position))
    dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11)
    side = 400
    marker = cv2.aruco.generateImageMarker(dictionary, tag.id, side)
    src = np.array([[0, 0], [side, 0], [side, side], [0, side]], np.float32)  # TL TR BR BL
    dst = K.project((tag_map.corners[tag.id] - eye) @ r_wc).astype(np.float32)
    h = cv2.getPerspectiveTransform(src, dst)
    image = cv2.warpPerspective(
        marker, h, (K.width, K.height), borderValue=255, flags=cv2.INTER_AREA
    )
    found = TagDetector().detect(image)
    assert [d.tag_id for d in found] == [tag.id]
    assert np.max(np.abs(found[0].corners - dst)) < 1.0
    est = estimate_camera_pose(found, tag_map, K)
    assert est is not None
    assert np.linalg.norm(est.position - eye) < 0.03


def test_tag_map_round_trip_and_errors(tmp_path: Path, tag_map: TagMap) -> None:
    path = tmp_path / "tags.yaml"
    tag_map.save(path)
    loaded = TagMap.load(path)
    assert set(loaded.corners) == set(tag_map.corners)
    for i in tag_map.corners:
        assert np.allclose(loaded.corners[i], tag_map.corners[i], atol=1e-6)
    path.write_text("tags:\n  - {id: 0, size: 0.1, corners: [[0, 0, 0]]}\n")
    with pytest.raises(ConfigError, match=r"tags\[0\]"):
        TagMap.load(path)
    path.write_text("tags:\n  - {id: 0, size: 0.1}\n")
    with pytest.raises(ConfigError, match="corners"):
        TagMap.load(path)
