"""AprilTag detection on real photographs (ground truth from the AprilTag 3 test set) and on
synthetic views whose geometry is known exactly."""

from __future__ import annotations

import re
from pathlib import Path

import cv2
import numpy as np
import pytest

from pgswarm.errors import PgswarmError
from pgswarm.perception import CameraIntrinsics, TagDetector

REAL = Path(__file__).resolve().parents[2].parent / "shared" / "testdata" / "apriltag_real"
_NUM = r"\(([-\d.]+) ([-\d.]+)\)"


def _ground_truth(txt: Path) -> list[tuple[int, np.ndarray]]:
    tags = []
    for line in txt.read_text().splitlines():
        if not line.strip():
            continue
        tag_id = int(line.split(",")[0])
        pts = [(float(x), float(y)) for x, y in re.findall(_NUM, line)]
        assert len(pts) == 4, line
        tags.append((tag_id, np.array(pts)))
    return tags


def _corner_error(found: np.ndarray, truth: np.ndarray) -> float:
    """Max corner distance [px] under the best cyclic relabelling (corner orders differ)."""
    best = np.inf
    for order in (found, found[::-1]):
        for shift in range(4):
            best = min(
                best, float(np.max(np.linalg.norm(np.roll(order, shift, 0) - truth, axis=1)))
            )
    return best


@pytest.mark.skipif(not REAL.is_dir(), reason="../shared/testdata/apriltag_real is not present")
def test_real_photographs_match_ground_truth() -> None:
    # The reference settings stated in the data's README.
    detector = TagDetector(quad_decimate=1.0, refine_edges=False, threads=1)
    listed = matched = extra = 0
    worst = 0.0
    for jpg in sorted(REAL.glob("*.jpg")):
        image = cv2.imread(str(jpg), cv2.IMREAD_GRAYSCALE)
        assert image is not None, jpg
        truth = _ground_truth(jpg.with_suffix(".txt"))
        found = detector.detect(image)
        used: set[int] = set()
        for tag_id, corners in truth:
            listed += 1
            errors = [
                (_corner_error(d.corners, corners), i)
                for i, d in enumerate(found)
                if d.tag_id == tag_id and i not in used
            ]
            if errors and min(errors)[0] < 2.0:
                err, i = min(errors)
                used.add(i)
                matched += 1
                worst = max(worst, err)
        extra += len(found) - len(used)
    assert listed == 47
    # README: pupil-apriltags 1.0.4 finds 46 of 47 (misses one ~12 px tag) within 0.14 px.
    assert matched >= 46, f"found {matched} of {listed}"
    assert worst <= 0.5, f"worst corner error {worst:.3f} px"
    assert extra == 0


def _marker(tag_id: int, px: int = 300) -> np.ndarray:
    """A tag36h11 image with a white quiet border of one cell on each side, grey uint8."""
    dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11)
    inner = cv2.aruco.generateImageMarker(dictionary, tag_id, px)
    pad = px // 8
    return cv2.copyMakeBorder(inner, pad, pad, pad, pad, cv2.BORDER_CONSTANT, value=255)


def test_corners_come_in_opencv_marker_order() -> None:
    image = np.full((480, 640), 255, np.uint8)
    tag = _marker(7, 200)
    pad = 200 // 8
    image[100 : 100 + tag.shape[0], 200 : 200 + tag.shape[1]] = tag
    (det,) = TagDetector().detect(image)
    assert det.tag_id == 7
    x0, y0 = 200 + pad, 100 + pad
    x1, y1 = x0 + 200, y0 + 200
    expected = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], float)  # TL, TR, BR, BL
    assert np.max(np.abs(det.corners - expected)) < 1.5


def test_rotated_tag_keeps_its_own_corner_order() -> None:
    image = np.full((480, 640), 255, np.uint8)
    tag = _marker(3, 200)
    image[100 : 100 + tag.shape[0], 200 : 200 + tag.shape[1]] = tag
    (upright,) = TagDetector().detect(image)
    rotated = cv2.rotate(image, cv2.ROTATE_90_CLOCKWISE)
    (turned,) = TagDetector().detect(rotated)
    # Rotating the image 90 deg clockwise maps (x, y) -> (H - 1 - y, x).
    mapped = np.stack([image.shape[0] - 1 - upright.corners[:, 1], upright.corners[:, 0]], 1)
    assert np.max(np.abs(turned.corners - mapped)) < 1.5  # corners lie 200 px apart


def test_rgb_input_and_bad_input() -> None:
    grey = np.full((240, 320), 255, np.uint8)
    tag = _marker(1, 120)
    grey[40 : 40 + tag.shape[0], 80 : 80 + tag.shape[1]] = tag
    rgb = np.repeat(grey[..., None], 3, axis=2)
    assert [d.tag_id for d in TagDetector().detect(rgb)] == [1]
    with pytest.raises(PgswarmError, match="uint8"):
        TagDetector().detect(grey.astype(float))
    with pytest.raises(PgswarmError, match="tag36h11"):
        TagDetector(family="tag25h9")


def test_intrinsics_from_fovy() -> None:
    k = CameraIntrinsics.from_fovy(42.0, 640, 480)
    # Half the image height subtends half the vertical field of view.
    assert np.degrees(2 * np.arctan(240 / k.fy)) == pytest.approx(42.0)
    assert (k.cx, k.cy) == (320, 240)
    with pytest.raises(PgswarmError):
        CameraIntrinsics(0, 1, 0, 0, 10, 10)
