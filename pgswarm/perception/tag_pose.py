"""Camera pose in the world from detected AprilTags with known world poses.

Each tag gives a planar PnP problem with two near-equivalent solutions when it is small or seen
head-on (the planar ambiguity). IPPE_SQUARE returns both; with one tag the one with the lower
reprojection error wins and the estimate is flagged ``ambiguous`` when the two errors are close.
With several tags, every corner of every tag is refined jointly (Levenberg-Marquardt) from each
single-tag candidate, which resolves the ambiguity.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np

from pgswarm.perception.apriltag import TagDetection
from pgswarm.perception.camera import CameraIntrinsics
from pgswarm.perception.tag_map import TagMap, tag_corners_local

__all__ = ["CameraPoseEstimate", "estimate_camera_pose"]

# Second-best over best reprojection error below this ratio: the flip is plausible.
AMBIGUITY_RATIO = 2.0


@dataclass(frozen=True)
class CameraPoseEstimate:
    """Camera pose in the world (OpenCV camera frame: x right, y down, z forward).

    rotation: (3, 3) world <- camera; position: (3,) camera centre in the world [m];
    reprojection_px: RMS corner reprojection error [px]; tags: ids used; ambiguous: a single
    tag whose flipped solution reprojects nearly as well.
    """

    rotation: np.ndarray
    position: np.ndarray
    reprojection_px: float
    tags: tuple[int, ...]
    ambiguous: bool


def _to_world(rvec: np.ndarray, tvec: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World->camera (rvec, tvec) to (R world<-camera, camera position in world)."""
    r_cw, _ = cv2.Rodrigues(rvec)
    rotation = r_cw.T
    return rotation, -rotation @ tvec.reshape(3)


def _rms(
    obj: np.ndarray, img: np.ndarray, rvec: np.ndarray, tvec: np.ndarray, k: np.ndarray
) -> float:
    proj, _ = cv2.projectPoints(obj, rvec, tvec, k, None)
    return float(np.sqrt(np.mean(np.sum((proj.reshape(-1, 2) - img) ** 2, axis=1))))


def estimate_camera_pose(
    detections: Sequence[TagDetection],
    tag_map: TagMap,
    intrinsics: CameraIntrinsics,
    distortion: np.ndarray | None = None,
) -> CameraPoseEstimate | None:
    """Camera pose from every detected tag that the map knows; None when none is known.

    detections: from :class:`~pgswarm.perception.apriltag.TagDetector` on an image whose
    intrinsics are given (undistorted unless ``distortion`` holds OpenCV coefficients).
    """
    known = [d for d in detections if d.tag_id in tag_map.corners]
    if not known:
        return None
    k = intrinsics.matrix
    dist = None if distortion is None else np.asarray(distortion, dtype=float)
    world_pts = np.concatenate([tag_map.corners[d.tag_id] for d in known])
    image_pts = np.concatenate([d.corners for d in known]).astype(float)

    # Single-tag candidates (two per tag), expressed as world->camera transforms.
    candidates: list[tuple[float, np.ndarray, np.ndarray]] = []
    single_errors: list[float] = []
    for d in known:
        r_wt, centre = tag_map.pose(d.tag_id)
        local = tag_corners_local(tag_map.sizes[d.tag_id])
        n, rvecs, tvecs, errs = cv2.solvePnPGeneric(
            local, d.corners.astype(float), k, dist, flags=cv2.SOLVEPNP_IPPE_SQUARE
        )
        for i in range(n):
            r_ct, _ = cv2.Rodrigues(rvecs[i])
            # camera <- world = (camera <- tag) (tag <- world)
            r_cw = r_ct @ r_wt.T
            t_cw = tvecs[i].reshape(3) - r_cw @ centre
            rvec, _ = cv2.Rodrigues(r_cw)
            candidates.append((float(np.ravel(errs)[i]), rvec, t_cw))
        if len(known) == 1:
            single_errors = sorted(float(e) for e in np.ravel(errs)[:n])

    best: tuple[float, np.ndarray, np.ndarray] | None = None
    for _, rvec0, tvec0 in candidates:
        rvec, tvec = rvec0.copy(), tvec0.reshape(3, 1).copy()
        if len(known) > 1:
            ok, rvec, tvec = cv2.solvePnP(
                world_pts, image_pts, k, dist, rvec, tvec, True, cv2.SOLVEPNP_ITERATIVE
            )
            if not ok:
                continue
        err = _rms(world_pts, image_pts, rvec, tvec, k)
        if best is None or err < best[0]:
            best = (err, rvec, tvec)
    if best is None:
        return None
    ambiguous = len(single_errors) == 2 and single_errors[1] < AMBIGUITY_RATIO * max(
        single_errors[0], 1e-9
    )
    rotation, position = _to_world(best[1], best[2])
    return CameraPoseEstimate(
        rotation=rotation,
        position=position,
        reprojection_px=best[0],
        tags=tuple(d.tag_id for d in known),
        ambiguous=bool(ambiguous),
    )
