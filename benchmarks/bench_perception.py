"""Milliseconds per frame of the perception pipeline at 320x240 and 640x480, on one core.

Frames: two tag36h11 tags seen through the D435 colour camera model (42 deg vertical FOV) at
1.0-1.5 m, on a noisy floor-and-wall background, so the tag detector does real work. Stages:
tag detection, camera pose from tags, brick detector inference (shipped weights when present,
else an untrained network of the same size), and the whole tick (all three).

Run: .venv/bin/python benchmarks/bench_perception.py [--repeats N]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")

import cv2
import numpy as np
import torch

from pgswarm.perception import CameraIntrinsics, TagDetector, TagMap, estimate_camera_pose
from pgswarm.perception.detector import BrickDetector
from pgswarm.scenario import load_scenario

WEIGHTS = (
    Path(__file__).resolve().parent.parent
    / "pgswarm"
    / "perception"
    / "detector"
    / "weights"
    / "brick_detector.pt"
)


def _look_at(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def synthetic_frame(width: int, height: int, seed: int = 0) -> tuple[np.ndarray, CameraIntrinsics]:
    """An RGB frame with the physical layout's north and west tags in view."""
    rng = np.random.default_rng(seed)
    k = CameraIntrinsics.from_fovy(42.0, width, height)
    layout = load_scenario("brick_layering").layout("physical")
    tag_map = TagMap.from_layout(layout)
    eye = np.array([0.2, -0.4, 0.5])
    r_wc = _look_at(eye, np.array([-1.2, 1.0, 0.15]))
    noise = cv2.GaussianBlur(rng.normal(0, 25, (height, width)), (0, 0), 3)
    grey = np.clip(120 + noise, 0, 255).astype(np.uint8)
    dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11)
    for tag_id, corners in tag_map.corners.items():
        cam = (corners - eye) @ r_wc
        if np.any(cam[:, 2] < 0.1):
            continue
        dst = k.project(cam).astype(np.float32)
        if np.any(dst < 0) or np.any(dst[:, 0] >= width) or np.any(dst[:, 1] >= height):
            continue
        side = 200
        marker = cv2.aruco.generateImageMarker(dictionary, tag_id, side)
        border = cv2.copyMakeBorder(marker, 25, 25, 25, 25, cv2.BORDER_CONSTANT, value=255)
        src = np.array([[25, 25], [225, 25], [225, 225], [25, 225]], np.float32)
        h = cv2.getPerspectiveTransform(src, dst)
        warped = cv2.warpPerspective(border, h, (width, height), borderValue=0)
        mask = cv2.warpPerspective(np.full_like(border, 255), h, (width, height)) > 0
        grey[mask] = warped[mask]
    return np.repeat(grey[..., None], 3, axis=2), k


def _time(fn, repeats: int) -> float:  # type: ignore[no-untyped-def]
    fn()
    samples = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t)
    return statistics.median(samples) * 1000


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--repeats", type=int, default=30)
    args = parser.parse_args()
    torch.set_num_threads(1)
    detector = BrickDetector.load(WEIGHTS) if WEIGHTS.is_file() else BrickDetector()
    weights = "shipped" if WEIGHTS.is_file() else "untrained (same size)"
    tags = TagDetector(threads=1)
    tag_map = TagMap.from_layout(load_scenario("brick_layering").layout("physical"))
    print(
        f"brick detector: {weights}, {sum(p.numel() for p in detector.parameters()):,} parameters"
    )
    print(
        f"{'resolution':>10} {'tags ms':>8} {'pose ms':>8} {'detector ms':>12} {'tick ms':>8} {'tags seen':>9}"
    )
    for width, height in ((320, 240), (640, 480)):
        rgb, k = synthetic_frame(width, height)
        found = tags.detect(rgb)
        t_tags = _time(lambda rgb=rgb: tags.detect(rgb), args.repeats)
        t_pose = _time(
            lambda found=found, k=k: estimate_camera_pose(found, tag_map, k), args.repeats
        )
        t_det = _time(lambda rgb=rgb: detector.detect(rgb), args.repeats)

        def tick(rgb: np.ndarray = rgb, k: CameraIntrinsics = k) -> None:
            estimate_camera_pose(tags.detect(rgb), tag_map, k)
            detector.detect(rgb)

        t_tick = _time(tick, args.repeats)
        print(
            f"{width}x{height:<6} {t_tags:8.2f} {t_pose:8.2f} {t_det:12.2f} {t_tick:8.2f} {len(found):9d}"
        )
    print(
        f"detector at 320x240: {1000 / _time(lambda: detector.detect(synthetic_frame(320, 240)[0]), args.repeats):.0f} frames/s (goal >= 30)"
    )


if __name__ == "__main__":
    main()
