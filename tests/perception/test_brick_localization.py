"""Depth-based brick localisation on a synthetic depth image of a box on the floor."""

from __future__ import annotations

import numpy as np

from pgswarm.perception.brick_localization import BRICK_HALF_HEIGHT, brick_position
from pgswarm.perception.camera import CameraIntrinsics

K = CameraIntrinsics.from_fovy(42.0, 320, 240)


def _camera(eye: np.ndarray, target: np.ndarray) -> np.ndarray:
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    return np.stack([x, np.cross(z, x), z], axis=1)


def _ray_cast(
    r_wc: np.ndarray, eye: np.ndarray, centre: np.ndarray, half: np.ndarray
) -> np.ndarray:
    """Depth image (z along the optical axis) of the floor plus an axis-aligned box."""
    v, u = np.mgrid[0 : K.height, 0 : K.width] + 0.5
    rays_cam = np.stack([(u - K.cx) / K.fx, (v - K.cy) / K.fy, np.ones_like(u)], -1)
    rays = rays_cam @ r_wc.T
    t_floor = np.where(rays[..., 2] < 0, -eye[2] / np.minimum(rays[..., 2], -1e-9), np.inf)
    lo, hi = centre - half, centre + half
    with np.errstate(divide="ignore", invalid="ignore"):
        t0 = (lo - eye) / rays
        t1 = (hi - eye) / rays
    t_near = np.nanmax(np.minimum(t0, t1), axis=-1)
    t_far = np.nanmin(np.maximum(t0, t1), axis=-1)
    t_box = np.where((t_near <= t_far) & (t_near > 0), t_near, np.inf)
    t = np.minimum(t_floor, t_box)
    return np.where(np.isfinite(t), t, 0.0)  # t is the depth: optical-axis component is 1


def _box_pixels(
    r_wc: np.ndarray, eye: np.ndarray, centre: np.ndarray, half: np.ndarray
) -> tuple[float, float, float, float]:
    corners = (
        np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
        + centre
    )
    px = K.project((corners - eye) @ r_wc)
    return (px[:, 0].min(), px[:, 1].min(), px[:, 0].max(), px[:, 1].max())


def test_brick_on_the_floor_is_found_within_a_centimetre() -> None:
    half = np.array([0.0318, 0.0159, BRICK_HALF_HEIGHT])
    errors = []
    for distance in (0.4, 0.8, 1.2, 1.5):
        for bearing in (-0.3, 0.0, 0.25):
            eye = np.array([0.0, 0.0, 0.5])
            centre = np.array(
                [distance * np.cos(bearing), distance * np.sin(bearing), BRICK_HALF_HEIGHT]
            )
            r_wc = _camera(eye, centre)
            depth = _ray_cast(r_wc, eye, centre, half)
            box = _box_pixels(r_wc, eye, centre, half)
            fix = brick_position(box, depth, K, r_wc, eye)
            assert fix is not None and fix.source == "floor"
            errors.append(float(np.linalg.norm(fix.position[:2] - centre[:2])))
    assert max(errors) < 0.005, errors


def test_depth_overrides_the_floor_for_a_lifted_brick() -> None:
    half = np.array([0.0318, 0.0159, BRICK_HALF_HEIGHT])
    eye = np.array([0.0, 0.0, 0.5])
    centre = np.array([0.6, 0.1, 0.25])  # held up in a gripper, not on the floor
    r_wc = _camera(eye, centre)
    depth = _ray_cast(r_wc, eye, centre, half)
    fix = brick_position(_box_pixels(r_wc, eye, centre, half), depth, K, r_wc, eye)
    assert fix is not None and fix.source == "depth"
    assert np.linalg.norm(fix.position - centre) < 0.02


def test_no_depth_gives_none() -> None:
    eye = np.array([0.0, 0.0, 0.5])
    r_wc = _camera(eye, np.array([1.0, 0.0, 0.0]))
    # Looking up, with no depth: no floor, no return.
    r_up = _camera(eye, np.array([1.0, 0.0, 1.0]))
    assert brick_position((100, 100, 120, 110), np.zeros((240, 320)), K, r_up, eye) is None
    # Without depth, the floor answer stands.
    fix = brick_position((150, 150, 170, 160), None, K, r_wc, eye)
    assert fix is not None and fix.source == "floor"
