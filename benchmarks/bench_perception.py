"""Milliseconds per frame of the perception pipeline at 320x240 and 640x480, on one thread.

Frames are rendered in the twin: robot r0 of the Brick Layering physical arena looking at the
north wall's tag with bricks on the floor in front of it, so the tag detector and the brick
detector both do real work. Stages: tag detection, camera pose from the tags, brick detector
inference (the shipped weights), and the whole perception tick
(:class:`pgswarm.perception.PerceptionPipeline`: tags -> pose fix -> EKF update, detections ->
brick positions from depth). Rendering itself is timed separately: it is the twin's cost, not
the perception's.

Run: MUJOCO_GL=egl .venv/bin/python benchmarks/bench_perception.py [--repeats N]
"""

from __future__ import annotations

import argparse
import math
import os
import statistics
import time
from collections.abc import Callable

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import mujoco
import numpy as np
import torch

from pgswarm.perception import (
    PerceptionPipeline,
    TagDetector,
    TagMap,
    estimate_camera_pose,
)
from pgswarm.perception.camera import CameraIntrinsics
from pgswarm.perception.detector import SHIPPED_WEIGHTS, BrickDetector
from pgswarm.robot import CameraFrame, Odometry
from pgswarm.scenario import load_scenario
from pgswarm.sim.render import Renderer, camera_matrix
from pgswarm.sim.scene import SceneOptions, build_scene


def _time(fn: Callable[[], object], repeats: int) -> float:
    fn()
    samples = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t)
    return statistics.median(samples) * 1000


def _staged_scene():  # type: ignore[no-untyped-def]
    """The physical arena with r0 at (-0.4, 0.1) facing the north wall's tag 0, bricks ahead."""
    layout = load_scenario("brick_layering").layout("physical")
    scene = build_scene(
        layout,
        robots=1,
        bricks={"red": 2, "yellow": 2, "green": 1, "white": 1},
        seed=0,
        options=SceneOptions(sleep=False),
    )
    d = scene.data
    robot = scene.robots["r0"]
    x, y, yaw = -0.4, 0.1, math.atan2(1.0 - 0.1, -0.7 + 0.4)
    d.qpos[robot.free_qpos : robot.free_qpos + 7] = [
        x,
        y,
        0,
        math.cos(yaw / 2),
        0,
        0,
        math.sin(yaw / 2),
    ]
    d.qpos[robot.joints["tilt"]] = 0.35
    for k, name in enumerate(scene.bricks):
        b = scene.bricks[name]
        r = 0.45 + 0.12 * k
        bx, by = x + r * math.cos(yaw + 0.25 * (k - 2.5)), y + r * math.sin(yaw + 0.25 * (k - 2.5))
        d.qpos[b.qpos : b.qpos + 7] = [bx, by, 0.0096, math.cos(k / 2), 0, 0, math.sin(k / 2)]
    mujoco.mj_forward(scene.model, d)
    return layout, scene, (x, y, yaw)


def _measure(width, height, scene, camera, tilt, pose, tag_map, tags, detector, repeats):  # type: ignore[no-untyped-def]
    """(render, tags, pose, detector, tick) ms and (tags, bricks) seen at one resolution."""
    with Renderer(scene.model, width, height) as renderer:
        t_render = _time(
            lambda: (renderer.rgb(scene.data, camera), renderer.depth(scene.data, camera)), repeats
        )
        rgb = renderer.rgb(scene.data, camera)
        depth = renderer.depth(scene.data, camera)
    k_mat = camera_matrix(scene.model, camera, width, height)
    k = CameraIntrinsics(k_mat[0, 0], k_mat[1, 1], k_mat[0, 2], k_mat[1, 2], width, height)
    found = tags.detect(rgb)
    t_tags = _time(lambda: tags.detect(rgb), repeats)
    t_pose = _time(lambda: estimate_camera_pose(found, tag_map, k), repeats)
    t_det = _time(lambda: detector.detect(rgb), repeats)
    pipeline = PerceptionPipeline(
        tag_map, np.array(pose), tag_detector=tags, brick_detector=detector
    )
    stamp = [0.0]

    def tick() -> object:
        stamp[0] += 0.2  # a new frame every call, as at 5 Hz
        frame = CameraFrame(rgb, depth, k_mat, stamp[0], 0.0, tilt)
        return pipeline.tick(Odometry(pose, (0.0, 0.0), stamp[0]), frame)

    t_tick = _time(tick, repeats)
    n_bricks = len(getattr(tick(), "bricks", ()) or ())
    return t_render, t_tags, t_pose, t_det, t_tick, len(found), n_bricks


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--repeats", type=int, default=30)
    args = parser.parse_args()
    torch.set_num_threads(1)
    detector = BrickDetector.load(SHIPPED_WEIGHTS)
    layout, scene, pose = _staged_scene()
    tag_map = TagMap.from_layout(layout)
    camera = scene.robots["r0"].camera
    tilt = float(scene.data.qpos[scene.robots["r0"].joints["tilt"]])
    print(
        f"brick detector: shipped weights, {sum(p.numel() for p in detector.parameters()):,} parameters"
    )
    header = f"{'resolution':>10} {'render ms':>9} {'tags ms':>8} {'pose ms':>8} {'detector ms':>11} {'tick ms':>8} {'tags':>4} {'bricks':>6}"
    print(header)
    tags = TagDetector(threads=1)
    for width, height in ((320, 240), (640, 480)):
        row = _measure(
            width, height, scene, camera, tilt, pose, tag_map, tags, detector, args.repeats
        )
        print(
            f"{width}x{height:<6} "
            + " ".join(
                f"{v:{w}.2f}" if isinstance(v, float) else f"{v:{w}d}"
                for v, w in zip(row, (9, 8, 8, 11, 8, 4, 6), strict=True)
            )
        )
    print("goal: detector >= 30 frames/s at 320x240 on one core")


if __name__ == "__main__":
    main()
