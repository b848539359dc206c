"""Where one robot's camera looks while no grasp session holds it: pan/tilt while driving.

Measured (see the report that added the camera sources, and
``tests/perception/test_camera_sources.py``): tilt ``drive_tilt`` (0.4 rad: the 42 deg
vertical field of view then spans 2-44 deg below the horizon, so a 15 cm-high wall tag is in
view from 0.5 m to beyond 3 m and the floor from 0.5 m out), pan 0 (bricks ahead, where the
skills look for them), and every ``glance_every`` [s] a glance of ``glance_time`` [s] at the
nearest tag within ``glance_range`` seen from the *estimated* pose (pan toward it, tilt onto its
centre): the arena has one tag per wall, which a straight-ahead view rarely sees. Near the
target rows (a slot within ``row_range`` ahead) the tilt follows the nearest slot instead (up to
``row_max_tilt``): a place is judged by seeing the new brick in the row after backing off,
0.3-0.45 m ahead, which the driving tilt does not show.

While the pose is unknown (position std above ``localise_std``: at the start without an initial
pose) or lost (no tag fix for ``lost_after`` [s], away from the rows), the pan sweeps
(``sweep_pan``, ``sweep_period``), every other sweep at the steeper ``sweep_near_tilt`` (a tag
less than ~0.4 m away, as when the base is stuck against its wall, is below the driving view).

Measured on this 2-core CPU (scripted 30 s drives through the field, seeds 0-1, 302 frames;
2026-12-12): tilt 0.3 / 0.4 / 0.55 rad without glances: fixes on 50 / 51 / 39 % of frames,
position RMSE 1.05 / 1.12 / 1.00 cm, true bricks tracked 23 / 26 / 29 of 32; tilt 0.4 with a
1.2 s glance every 4 s (the default): fixes 60 %, 1.05 cm, 27 / 32; every 2.5 s: 67 %, 0.83 cm,
25 / 32.
"""

from __future__ import annotations

import math

import numpy as np

from pgswarm.core.geometry import wrap
from pgswarm.perception.brick_localization import BRICK_HALF_HEIGHT
from pgswarm.perception.camera_config import CameraPerceptionConfig
from pgswarm.perception.extrinsics import camera_in_robot
from pgswarm.scenario import Layout

__all__ = ["Gaze"]


class Gaze:
    """Pan/tilt of one robot's camera while driving (the module doc says where it looks).

    Args:
        layout: the map (tag positions, the areas' slots).
        config: the numbers (drive_tilt, glance_*, localise_std, sweep_*, row_*, lost_after).
        start: time the perception started [s] (the sweep's phase origin).

    ``glance_until`` [s] ends the current tag glance (-inf: none); ``last_glance`` [s] is when
    a grasp session last started one (:mod:`pgswarm.perception.grasp_session`).
    """

    def __init__(self, layout: Layout, config: CameraPerceptionConfig, start: float):
        self.config = config
        self._tags = np.array([t.position for t in layout.tags], dtype=float).reshape(-1, 3)
        slots = [layout.areas[name].slots() for name in layout.area_order]
        self._slots = np.concatenate(slots) if slots else np.zeros((0, 2))
        self._start = start
        self._next_glance = start + config.glance_every
        self.glance_until = -math.inf
        self.last_glance = -math.inf

    def drive(
        self, now: float, pose: np.ndarray, std: np.ndarray, last_fix: float
    ) -> tuple[float, float]:
        """(pan, tilt) [rad] at time now [s] for the pose estimate ``pose`` ((3,) x, y [m], yaw
        [rad]) with std ``std`` ((3,) [m, m, rad]); last_fix: time of the last accepted tag
        fix [s]."""
        cfg = self.config
        phase = 2 * math.pi * (now - self._start) / cfg.sweep_period
        # Sweeps alternate between the driving tilt and a steeper one (a tag less than ~0.4 m
        # away, as when the base is stuck against its wall, is below the driving view).
        sweep_tilt = cfg.drive_tilt if math.sin(phase / 2) >= 0 else cfg.sweep_near_tilt
        if max(std[0], std[1]) > cfg.localise_std:
            return cfg.sweep_pan * math.sin(phase), sweep_tilt
        if cfg.glance_every > 0 and now >= self._next_glance:
            self.glance_until = now + cfg.glance_time
            self._next_glance = now + cfg.glance_every
        rows = self.row_look(pose)
        if rows is not None:
            return rows
        if now - last_fix > cfg.lost_after:
            return cfg.sweep_pan * math.sin(phase), sweep_tilt
        if now < self.glance_until:
            look = self.tag_look(pose)
            if look is not None:
                return look
        return 0.0, cfg.drive_tilt

    def row_look(self, pose: np.ndarray) -> tuple[float, float] | None:
        """(0, tilt) [rad] onto the nearest slot of the areas ahead (within ``row_bearing``
        [rad] and ``row_range`` [m] of the robot centre), or None: placing into a row and
        checking that the brick landed need the floor 0.25-0.45 m ahead, which the driving tilt
        does not show."""
        cfg = self.config
        d = self._slots[:, :2] - pose[:2]
        dist = np.hypot(d[:, 0], d[:, 1])
        bearing = np.abs(wrap(np.arctan2(d[:, 1], d[:, 0]) - pose[2]))
        ahead = (dist >= cfg.row_range[0]) & (dist <= cfg.row_range[1])
        ahead &= bearing <= cfg.row_bearing
        if not np.any(ahead):
            return None
        k = int(np.argmin(np.where(ahead, dist, np.inf)))
        _, cam = camera_in_robot(0.0, cfg.drive_tilt)
        along = float(dist[k] * math.cos(float(bearing[k])))
        tilt = math.atan2(float(cam[2]) - BRICK_HALF_HEIGHT, max(along - float(cam[0]), 0.05))
        return 0.0, float(np.clip(tilt, cfg.drive_tilt, cfg.row_max_tilt))

    def tag_look(self, pose: np.ndarray) -> tuple[float, float] | None:
        """(pan, tilt) [rad] onto the nearest tag within ``glance_range`` and the pan range,
        seen from ``pose`` ((3,) x, y [m], yaw [rad]), or None."""
        best: tuple[float, float, float] | None = None
        for tag in self._tags:
            dx, dy = tag[0] - pose[0], tag[1] - pose[1]
            dist = math.hypot(dx, dy)
            bearing = wrap(math.atan2(dy, dx) - pose[2])
            near = dist <= self.config.glance_range and abs(bearing) < 1.45
            if near and (best is None or dist < best[0]):
                best = (dist, bearing, float(tag[2]))
        if best is None:
            return None
        dist, bearing, height = best
        _, cam = camera_in_robot(bearing, 0.0)
        tilt = math.atan2(float(cam[2]) - height, max(dist - math.hypot(cam[0], cam[1]), 0.1))
        return bearing, float(np.clip(tilt, 0.05, 0.6))
