"""AprilTag (tag36h11) detection with pupil-apriltags (AprilTag 3).

Corners are returned in OpenCV's marker order, in the tag's own frame seen from the front:
top-left, top-right, bottom-right, bottom-left. (pupil-apriltags reports top-right, top-left,
bottom-left, bottom-right; the detector reorders them.)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from pgswarm.errors import PgswarmError

__all__ = ["TagDetection", "TagDetector"]

# pupil-apriltags corner k -> OpenCV marker corner order (TL, TR, BR, BL).
_PUPIL_TO_OPENCV = (1, 0, 3, 2)

# One native detector per configuration, shared by every TagDetector of that configuration.
_DETECTORS: dict[tuple[str, int, float, bool], Any] = {}


def _safe_detector_class() -> type:
    """pupil-apriltags' Detector with its native teardown in the safe order.

    Its own ``__del__`` frees the tag family before the detector, whose destroy then reads the
    freed family (AprilTag's example destroys the detector first): a use-after-free that showed
    here as a crashed test worker and as glibc's "corrupted size vs. prev_size" at exit.
    """
    from pupil_apriltags import Detector  # lazy: keeps `import pgswarm.perception` light

    class SafeDetector(Detector):
        def __del__(self) -> None:
            ptr = getattr(self, "tag_detector_ptr", None)
            if ptr is None:
                return
            self.libc.apriltag_detector_destroy.restype = None
            self.libc.apriltag_detector_destroy(ptr)
            self.tag_detector_ptr = None
            families: dict[str, Any] = self.tag_families
            for family, tf in families.items():
                destroy = getattr(self.libc, f"{family}_destroy")
                destroy.restype = None
                destroy(tf)
            families.clear()

    return SafeDetector


def _shared_detector(family: str, threads: int, quad_decimate: float, refine_edges: bool) -> Any:
    key = (family, threads, quad_decimate, refine_edges)
    if key not in _DETECTORS:
        _DETECTORS[key] = _safe_detector_class()(
            families=family,
            nthreads=threads,
            quad_decimate=quad_decimate,
            refine_edges=int(refine_edges),
        )
    return _DETECTORS[key]


@dataclass(frozen=True)
class TagDetection:
    """One detected tag. corners: (4, 2) [px], order TL, TR, BR, BL; center: (2,) [px]."""

    tag_id: int
    corners: np.ndarray
    center: np.ndarray
    decision_margin: float
    hamming: int


class TagDetector:
    """A reusable tag36h11 detector (not for use from several threads at once).

    quad_decimate: detect quads on an image decimated by this factor (1 = full resolution, best
    for small tags); refine_edges: snap quad edges to strong gradients; threads: worker threads.
    """

    def __init__(
        self,
        family: str = "tag36h11",
        quad_decimate: float = 1.0,
        refine_edges: bool = True,
        threads: int = 1,
        max_hamming: int = 2,
    ):
        if family != "tag36h11":
            raise PgswarmError(f"tag family '{family}' is not supported; families: 'tag36h11'")
        self.max_hamming = max_hamming
        self._detector = _shared_detector(family, threads, float(quad_decimate), bool(refine_edges))

    def detect(self, image: np.ndarray) -> list[TagDetection]:
        """Detect tags. image: (H, W) uint8 grey or (H, W, 3) uint8 RGB -> detections by id."""
        img = np.asarray(image)
        if img.ndim == 3:
            img = (img[..., :3] @ np.array([0.299, 0.587, 0.114])).astype(np.uint8)
        if img.dtype != np.uint8 or img.ndim != 2:
            raise PgswarmError(
                f"tag detection needs a uint8 (H, W) or (H, W, 3) image, got {img.dtype} {img.shape}"
            )
        found = []
        for r in self._detector.detect(np.ascontiguousarray(img)):
            if r.hamming > self.max_hamming:
                continue
            corners = np.asarray(r.corners, dtype=float)[list(_PUPIL_TO_OPENCV)]
            found.append(
                TagDetection(
                    tag_id=int(r.tag_id),
                    corners=corners,
                    center=np.asarray(r.center, dtype=float),
                    decision_margin=float(r.decision_margin),
                    hamming=int(r.hamming),
                )
            )
        found.sort(key=lambda d: (d.tag_id, float(d.center[0]), float(d.center[1])))
        return found
