"""Floor bricks tracked in the world frame from one robot's per-frame detections.

A detection (a :class:`~pgswarm.perception.pipeline.FrameBrick`; floor bricks only: centre below
``floor_z_max``, a held brick is not a brick on the floor) joins the nearest track within
``match_radius`` (a different colour counts ``colour_penalty`` [m] farther), else starts a new
track with a new ``handle``. Positions are smoothed (weight at least ``smoothing``); the colour
is the most voted class of the detector (:data:`~pgswarm.scenario.BRICK_COLORS`). A track is
reported once seen ``min_sightings`` times, and kept ``keep`` [s] after it was last seen (so a
brick that left the view while the robot drove up to it can still be picked); it is dropped
sooner when it should be in view (its centre projects well inside the image at ``miss_range``
from the camera and depth there is not nearer, i.e. not hidden) but ``max_misses`` frames in a
row do not show it (picked up or moved by another robot).

The track of the brick a grasp session is on (``pinned``) is placed by the session's fixes
(:meth:`BrickTracker.place`), not by the detections; it joins detections within 6 cm and is
never counted missing or dropped while pinned, so the brick being picked keeps its handle and
is not mistaken for an obstacle.

Measured (scripted 30 s drives, see :mod:`pgswarm.perception.gaze`): 23-29 of 32 true bricks
tracked; positions 0.15-0.46 cm off with the start pose given
(``tests/perception/test_camera_sources.py``).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from pgswarm.core.bricks import BrickEstimate, BrickObservation
from pgswarm.core.geometry import half_wrap
from pgswarm.perception.camera_config import CameraPerceptionConfig
from pgswarm.perception.pipeline import FrameBrick, camera_pose_in_world, intrinsics_of
from pgswarm.robot import CameraFrame
from pgswarm.scenario import BRICK_COLORS

__all__ = ["BrickTrack", "BrickTracker"]

_PINNED_RADIUS = 0.06  # [m] a pinned track joins detections this far off (its fixes place it)


@dataclass
class BrickTrack:
    """One brick tracked in the world: handle, centre xyz (3,) [m], colour votes (4,) (one per
    BRICK_COLORS), world yaw of the long axis [rad] or None (never fitted), sightings, last seen
    [s], consecutive misses."""

    handle: int
    xyz: np.ndarray
    votes: np.ndarray
    yaw: float | None = None
    sightings: int = 1
    last: float = 0.0
    misses: int = 0

    @property
    def colour(self) -> str:
        """The most voted colour (a BRICK_COLORS name)."""
        return BRICK_COLORS[int(np.argmax(self.votes))]

    def local(self, pose: np.ndarray) -> BrickEstimate:
        """The track in the robot frame of ``pose`` ((3,) x, y [m], yaw [rad]); yaw 0 when the
        track was never fitted."""
        x, y, yaw = (float(v) for v in pose)
        c, s = math.cos(yaw), math.sin(yaw)
        dx, dy = float(self.xyz[0]) - x, float(self.xyz[1]) - y
        local_yaw = 0.0 if self.yaw is None else half_wrap(self.yaw - yaw)
        return BrickEstimate(c * dx + s * dy, -s * dx + c * dy, float(self.xyz[2]), local_yaw)


class BrickTracker:
    """World-frame brick tracks of one robot (the module doc says how they live and die).

    Args:
        config: the numbers (match_radius, colour_penalty, smoothing, min_sightings, keep,
            max_misses, miss_range, miss_margin, floor_z_max are used).
    """

    def __init__(self, config: CameraPerceptionConfig):
        self.config = config
        self.tracks: dict[int, BrickTrack] = {}
        self._next_handle = 0

    def update(
        self,
        frame: CameraFrame,
        bricks: Sequence[FrameBrick],
        pose: np.ndarray,
        pinned: int = -1,
    ) -> None:
        """Match one frame's detected bricks to the tracks (new tracks for the rest) and count
        misses. pose: (3,) the robot pose estimate at the frame [m, m, rad]; pinned: handle of
        the grasp session's track (-1: none)."""
        cfg = self.config
        now = frame.stamp
        obs = [b for b in bricks if b.position[2] <= cfg.floor_z_max]
        tracks = list(self.tracks.values())
        pairs: list[tuple[float, int, int]] = []
        for i, b in enumerate(obs):
            label = BRICK_COLORS.index(b.color) if b.color in BRICK_COLORS else -1
            for j, tr in enumerate(tracks):
                d = float(np.hypot(*(b.position[:2] - tr.xyz[:2])))
                if label >= 0 and int(np.argmax(tr.votes)) != label:
                    d += cfg.colour_penalty
                radius = cfg.match_radius
                if tr.handle == pinned:
                    radius = max(radius, _PINNED_RADIUS)
                if d <= radius:
                    pairs.append((d, i, j))
        pairs.sort()
        used_obs: set[int] = set()
        used_tracks: set[int] = set()
        for _, i, j in pairs:
            if i in used_obs or j in used_tracks:
                continue
            used_obs.add(i)
            used_tracks.add(j)
            tr, b = tracks[j], obs[i]
            w = max(cfg.smoothing, 1.0 / (tr.sightings + 1))
            if tr.handle != pinned:  # a session's fixes place its track
                tr.xyz = (1 - w) * tr.xyz + w * np.asarray(b.position, float)
            if b.color in BRICK_COLORS:
                tr.votes[BRICK_COLORS.index(b.color)] += 1
            tr.sightings += 1
            tr.last = now
            tr.misses = 0
        for i, b in enumerate(obs):
            if i in used_obs or b.color not in BRICK_COLORS:
                continue
            votes = np.zeros(len(BRICK_COLORS))
            votes[BRICK_COLORS.index(b.color)] = 1
            handle = self._next_handle
            self._next_handle += 1
            self.tracks[handle] = BrickTrack(
                handle, np.asarray(b.position, float).copy(), votes, last=now
            )
        self._count_misses(frame, pose, {tracks[j].handle for j in used_tracks} | {pinned})

    def _count_misses(self, frame: CameraFrame, pose: np.ndarray, skip: set[int]) -> None:
        """Tracks that this frame should show but does not: one more miss each."""
        cfg = self.config
        k = intrinsics_of(frame)
        r_wc, p_wc = camera_pose_in_world(pose, frame.pan, frame.tilt)
        for tr in self.tracks.values():
            if tr.handle in skip:
                continue
            pc = r_wc.T @ (tr.xyz - p_wc)
            if pc[2] <= 1e-3:
                continue
            rng = float(np.linalg.norm(pc))
            if not cfg.miss_range[0] <= rng <= cfg.miss_range[1]:
                continue
            u = k.fx * pc[0] / pc[2] + k.cx
            v = k.fy * pc[1] / pc[2] + k.cy
            m = cfg.miss_margin
            if not (m <= u <= k.width - m and m <= v <= k.height - m):
                continue
            if frame.depth is not None:
                d = float(frame.depth[int(v), int(u)])
                if 0 < d < pc[2] - 0.05:
                    continue  # something nearer hides it (a robot, the arm)
            tr.misses += 1

    def prune(self, now: float, pinned: int = -1) -> None:
        """Drop tracks missed ``max_misses`` times or unseen for ``keep`` s (now [s]), except
        the pinned one."""
        cfg = self.config
        for handle in list(self.tracks):
            tr = self.tracks[handle]
            if handle == pinned:
                continue
            if tr.misses >= cfg.max_misses or now - tr.last > cfg.keep:
                del self.tracks[handle]

    def place(self, handle: int, xyz: np.ndarray, yaw: float, now: float) -> None:
        """Move track ``handle`` to a grasp fix: centre xyz (3,) world [m], long-axis yaw
        [rad], at time now [s] (it then counts as seen and reported)."""
        track = self.tracks.get(handle)
        if track is None:
            return
        track.xyz = np.asarray(xyz, float)
        track.yaw = yaw
        track.last = now
        track.misses = 0
        track.sightings = max(track.sightings, self.config.min_sightings)

    def observations(self, pose: np.ndarray, pinned: int = -1) -> list[BrickObservation]:
        """Reported tracks (seen ``min_sightings`` times, or pinned) by handle, with their
        robot-frame pose from ``pose`` ((3,) x, y [m], yaw [rad])."""
        out = []
        for tr in self.tracks.values():
            if tr.sightings < self.config.min_sightings and tr.handle != pinned:
                continue
            x, y, z = (float(v) for v in tr.xyz)
            out.append(BrickObservation(tr.handle, tr.colour, x, y, z, tr.local(pose)))
        out.sort(key=lambda ob: ob.handle)
        return out
