"""From a detection box and aligned depth to a brick position in the world.

Bricks lie on the floor, so the ray through the box centre meets the plane at half a brick's
height close to the brick's centre (the box centre is close to the projection of the brick's
centre: ~1-2 mm at 0.4-1.5 m in the synthetic test). Depth checks that assumption: the median
of the nearest half of the valid returns in the box core gives the range to the visible surface;
when it disagrees with the floor-plane range by more than ``tolerance`` (a brick held, stacked or
a camera pose that is off), the depth point along the ray, moved half a brick deeper, is used.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pgswarm.facts import BRICK_HALF_SIZE, BRICK_REST_Z
from pgswarm.perception.camera import CameraIntrinsics

__all__ = ["BRICK_HALF_DEPTH", "BRICK_HALF_HEIGHT", "BrickFix", "brick_position"]

BRICK_HALF_HEIGHT = BRICK_REST_Z  # [m], Duplo 2x4 body (pgswarm.facts)
# Visible face to centre: between the half width (15.9 mm) and half length (31.8 mm) [m].
BRICK_HALF_DEPTH = (BRICK_HALF_SIZE[0] + BRICK_HALF_SIZE[1]) / 2


@dataclass(frozen=True)
class BrickFix:
    """position: (3,) brick centre in the world [m]; source: 'floor' (ray meets the floor plane,
    confirmed by depth or without depth) or 'depth' (depth overrode the floor assumption);
    range_m: distance from the camera [m]."""

    position: np.ndarray
    source: str
    range_m: float


def _core_depth(
    box: tuple[float, float, float, float], depth: np.ndarray, core: float
) -> float | None:
    x0, y0, x1, y1 = box
    cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
    hw, hh = (x1 - x0) * core / 2, (y1 - y0) * core / 2
    h, w = depth.shape
    r0, r1 = int(max(0, np.floor(cy - hh))), int(min(h, np.ceil(cy + hh) + 1))
    c0, c1 = int(max(0, np.floor(cx - hw))), int(min(w, np.ceil(cx + hw) + 1))
    patch = depth[r0:r1, c0:c1]
    valid = patch[(patch > 0) & np.isfinite(patch)]
    if valid.size == 0:
        return None
    return float(np.median(np.sort(valid)[: max(1, valid.size // 2)]))


def brick_position(
    box: tuple[float, float, float, float],
    depth: np.ndarray | None,
    intrinsics: CameraIntrinsics,
    camera_rotation: np.ndarray,
    camera_position: np.ndarray,
    core: float = 0.5,
    tolerance: float = 0.05,
) -> BrickFix | None:
    """Where the brick in ``box`` is; None when neither the floor nor depth gives a point.

    box: (x0, y0, x1, y1) [px]; depth: (H, W) [m] along the optical axis, aligned to colour,
    0 = no return (or None); camera_rotation: (3, 3) world <- optical camera; camera_position:
    (3,) [m]; core: centred fraction of the box whose depths count; tolerance: largest range
    disagreement [m] (plus 5 % of the range) for which the floor answer stands.
    """
    x0, y0, x1, y1 = box
    u, v = (x0 + x1) / 2, (y0 + y1) / 2
    ray_cam = np.array(
        [(u - intrinsics.cx) / intrinsics.fx, (v - intrinsics.cy) / intrinsics.fy, 1.0]
    )
    ray = camera_rotation @ ray_cam  # scaled so that its optical-axis component is 1
    floor_s = None
    if ray[2] < -1e-6:
        floor_s = (BRICK_HALF_HEIGHT - camera_position[2]) / ray[2]
    z = None if depth is None else _core_depth(box, depth, core)
    unit = float(np.linalg.norm(ray))
    if floor_s is not None and (
        z is None or abs(z - floor_s) * unit <= tolerance + 0.05 * floor_s * unit
    ):
        p = camera_position + floor_s * ray
        return BrickFix(np.array([p[0], p[1], BRICK_HALF_HEIGHT]), "floor", floor_s * unit)
    if z is None:
        return None
    surface = camera_position + z * ray
    horizontal = np.array([ray[0], ray[1], 0.0])
    norm = float(np.linalg.norm(horizontal))
    if norm > 1e-9:
        surface = surface + horizontal / norm * BRICK_HALF_DEPTH
    return BrickFix(surface, "depth", z * unit)
