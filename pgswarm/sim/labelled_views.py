"""Rendered robot-camera views with ground-truth brick boxes, for training and testing detectors.

Each view poses the scene kinematically (no physics stepping): robot r0 somewhere in the arena
looking at a random spot on the floor, bricks scattered in and around its view with random
yaw (some touching or overlapping in depth, so they occlude each other), other robots as
clutter, and domain randomisation of the lights, floor and wall colours and the camera's
mounting (height and tilt jitter). Boxes come from a segmentation render: the tight box of each
brick's visible pixels, kept when at least ``min_pixels`` are visible, so partly hidden bricks get
the box of what can be seen.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import mujoco
import numpy as np

from pgswarm.errors import PgswarmError
from pgswarm.facts import BRICK_REST_Z
from pgswarm.scenario import BRICK_COLORS, Layout
from pgswarm.sim.render import Renderer
from pgswarm.sim.scene import Scene, SceneOptions, build_scene

__all__ = ["LabelledViews", "Randomisation", "brick_boxes", "render_labelled_views"]


@dataclass(frozen=True)
class Randomisation:
    """Ranges of the domain randomisation (uniform draws).

    light: scale of the lights' diffuse intensity; tint: per-channel colour change of floor and
    walls; camera_z: jitter of the camera mount height [m]; tilt: camera tilt [rad] (down);
    pan: camera pan [rad]; look_distance: distance to the floor point looked at [m];
    bricks: how many bricks are put near the view per image; min_pixels: smallest visible brick.
    """

    light: tuple[float, float] = (0.4, 1.3)
    tint: float = 0.25
    camera_z: float = 0.02
    tilt: tuple[float, float] = (0.25, 0.85)
    pan: tuple[float, float] = (-0.4, 0.4)
    look_distance: tuple[float, float] = (0.35, 1.6)
    bricks: tuple[int, int] = (2, 12)
    min_pixels: int = 12


@dataclass
class LabelledViews:
    """images: (N, H, W, 3) uint8; boxes[i]: (G, 4) float32 [px]; labels[i]: (G,) int64 indices
    into BRICK_COLORS; meta: how they were made."""

    images: np.ndarray
    boxes: list[np.ndarray]
    labels: list[np.ndarray]
    meta: dict[str, object]


def brick_boxes(
    geom_ids: np.ndarray, brick_of_geom: np.ndarray, min_pixels: int
) -> dict[int, tuple[float, float, float, float]]:
    """Brick index -> tight box (x0, y0, x1, y1) [px] of its visible pixels.

    geom_ids: (H, W) geom id per pixel, -1 for none (:meth:`Renderer.segmentation`);
    brick_of_geom: (ngeom,) brick index of each geom, -1 for geoms of no brick; bricks with
    fewer than ``min_pixels`` visible pixels are left out.
    """
    brick = np.where(geom_ids >= 0, brick_of_geom[np.clip(geom_ids, 0, None)], -1)
    out: dict[int, tuple[float, float, float, float]] = {}
    for k in np.unique(brick[brick >= 0]):
        rows, cols = np.nonzero(brick == k)
        if rows.size >= min_pixels:
            out[int(k)] = (
                float(cols.min()),
                float(rows.min()),
                float(cols.max() + 1),
                float(rows.max() + 1),
            )
    return out


class _Stage:
    """One scene and renderer reused for every view."""

    def __init__(
        self,
        layout: Layout,
        bricks_per_colour: int,
        robots: int,
        width: int,
        height: int,
        seed: int,
    ):
        counts = dict.fromkeys(BRICK_COLORS, bricks_per_colour)
        self.scene: Scene = build_scene(
            layout, robots=robots, bricks=counts, seed=seed, options=SceneOptions(sleep=False)
        )
        m = self.scene.model
        if width > m.vis.global_.offwidth or height > m.vis.global_.offheight:
            raise PgswarmError(f"view {width}x{height} exceeds the offscreen buffer")
        self.renderer = Renderer(m, width, height)
        self.camera = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, "r0/camera")
        self.brick_of_geom = np.full(m.ngeom, -1, dtype=int)
        self.brick_names = list(self.scene.bricks)
        for k, name in enumerate(self.brick_names):
            self.brick_of_geom[m.geom_bodyid == self.scene.bricks[name].body] = k
        self.colour_index = np.array(
            [BRICK_COLORS.index(self.scene.bricks[n].color) for n in self.brick_names]
        )
        self.base_light = m.light_diffuse.copy()
        self.base_mat = m.mat_rgba.copy()
        self.base_geom = m.geom_rgba.copy()
        self.base_cam_pos = m.cam_pos[self.camera].copy()
        self.tintable = [
            i
            for i in range(m.nmat)
            if any(s in (m.material(i).name or "") for s in ("floor", "field", "wall", "area"))
        ]

    def close(self) -> None:
        self.renderer.close()


def _draw_view(
    stage: _Stage, rng: np.random.Generator, rand: Randomisation
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    scene, m, d = stage.scene, stage.scene.model, stage.scene.data
    layout = scene.layout
    scene.reset()
    half = np.array(layout.arena) / 2 - 0.25
    # Lighting and colours.
    m.light_diffuse[:] = stage.base_light * rng.uniform(*rand.light)
    m.mat_rgba[:] = stage.base_mat
    for i in stage.tintable:
        m.mat_rgba[i, :3] = np.clip(
            stage.base_mat[i, :3] * (1 + rng.uniform(-rand.tint, rand.tint, 3)), 0, 1
        )
    # The camera robot: a random pose, looking at a random floor point ahead.
    r0 = scene.robot("r0")
    pose = np.array(
        [
            rng.uniform(-half[0], half[0]),
            rng.uniform(-half[1], half[1]),
            rng.uniform(-math.pi, math.pi),
        ]
    )
    scene.set_free_pose("r0", pose[0], pose[1], pose[2], z=0.0)
    pan, tilt = rng.uniform(*rand.pan), rng.uniform(*rand.tilt)
    d.qpos[r0.joints["pan"]] = pan
    d.qpos[r0.joints["tilt"]] = tilt
    jitter = np.array([0.0, 0.0, rng.uniform(-rand.camera_z, rand.camera_z)])
    m.cam_pos[stage.camera] = stage.base_cam_pos + jitter
    # Bricks: a cluster around the looked-at floor point, the rest far away (out of view).
    heading = pose[2] + pan
    reach = rng.uniform(*rand.look_distance)
    focus = pose[:2] + reach * np.array([math.cos(heading), math.sin(heading)])
    n_near = int(rng.integers(rand.bricks[0], rand.bricks[1] + 1))
    order = rng.permutation(len(stage.brick_names))
    placed: list[np.ndarray] = []
    for rank, k in enumerate(order):
        brick = stage.brick_names[k]
        if rank < n_near:
            for _ in range(20):
                spread = 0.15 + 0.35 * reach
                xy = focus + rng.normal(0, spread, 2) * [1.0, 1.0]
                if np.linalg.norm(xy - pose[:2]) > 0.3 and all(
                    np.linalg.norm(xy - p) > 0.05 for p in placed
                ):
                    break
            placed.append(xy)
        else:
            xy = np.array([100.0 + 0.1 * k, 100.0])  # parked out of the arena
        scene.set_free_pose(brick, xy[0], xy[1], rng.uniform(-math.pi, math.pi), z=BRICK_REST_Z)
    # Other robots: clutter, sometimes in view.
    for name in scene.robots:
        if name == "r0":
            continue
        xy = focus + rng.normal(0, 0.6, 2) if rng.random() < 0.5 else rng.uniform(-half, half)
        if np.linalg.norm(xy - pose[:2]) < 0.45:
            xy = pose[:2] - 0.6 * np.array([math.cos(heading), math.sin(heading)])
        scene.set_free_pose(name, xy[0], xy[1], rng.uniform(-math.pi, math.pi), z=0.0)
    mujoco.mj_forward(m, d)
    rgb = stage.renderer.rgb(d, stage.camera)
    geom_ids = stage.renderer.segmentation(d, stage.camera)
    found = brick_boxes(geom_ids, stage.brick_of_geom, rand.min_pixels)
    boxes = [found[k] for k in sorted(found)]
    labels = [stage.colour_index[k] for k in sorted(found)]
    return (
        rgb,
        np.asarray(boxes, np.float32).reshape(-1, 4),
        np.asarray(labels, np.int64),
    )


def render_labelled_views(
    layout: Layout,
    count: int,
    seed: int,
    width: int = 320,
    height: int = 240,
    randomisation: Randomisation | None = None,
    bricks_per_colour: int = 6,
    robots: int = 4,
    progress: Callable[[int], None] | None = None,
) -> LabelledViews:
    """Render ``count`` labelled views of ``layout`` (seeded: the same arguments give the same set).

    progress(i) is called after each view.
    """
    rand = randomisation or Randomisation()
    rng = np.random.default_rng(seed)
    stage = _Stage(layout, bricks_per_colour, robots, width, height, seed)
    images = np.zeros((count, height, width, 3), np.uint8)
    boxes: list[np.ndarray] = []
    labels: list[np.ndarray] = []
    try:
        for i in range(count):
            images[i], b, lab = _draw_view(stage, rng, rand)
            boxes.append(b)
            labels.append(lab)
            if progress is not None:
                progress(i)
    finally:
        stage.close()
    meta: dict[str, object] = {
        "generator": "pgswarm.sim.labelled_views",
        "layout": layout.name,
        "seed": seed,
        "count": count,
        "size": [width, height],
        "classes": list(BRICK_COLORS),
        "randomisation": repr(rand),
    }
    return LabelledViews(images, boxes, labels, meta)
