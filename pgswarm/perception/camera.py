"""Pinhole camera intrinsics (OpenCV convention: x right, y down, z forward)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from pgswarm.errors import PgswarmError

__all__ = ["CameraIntrinsics"]


@dataclass(frozen=True)
class CameraIntrinsics:
    """Intrinsics of an undistorted (or rectified) pinhole camera.

    fx, fy: focal lengths [px]; cx, cy: principal point [px]; width, height: image size [px].
    """

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    def __post_init__(self) -> None:
        if not (self.fx > 0 and self.fy > 0 and self.width > 0 and self.height > 0):
            raise PgswarmError(
                f"camera intrinsics need fx, fy, width, height > 0; got fx={self.fx}, "
                f"fy={self.fy}, size={self.width}x{self.height}"
            )

    @classmethod
    def from_fovy(cls, fovy_deg: float, width: int, height: int) -> CameraIntrinsics:
        """Square pixels, principal point at the image centre, vertical field of view [deg].

        This is how MuJoCo renders a camera with ``fovy``.
        """
        fy = height / 2 / math.tan(math.radians(fovy_deg) / 2)
        return cls(fy, fy, width / 2, height / 2, width, height)

    @property
    def matrix(self) -> np.ndarray:
        """(3, 3) camera matrix K."""
        return np.array([[self.fx, 0, self.cx], [0, self.fy, self.cy], [0, 0, 1.0]])

    def project(self, points_cam: np.ndarray) -> np.ndarray:
        """Project points in the camera frame. points_cam: (N, 3) [m] -> (N, 2) [px]."""
        p = np.asarray(points_cam, dtype=float)
        return np.stack(
            [self.fx * p[:, 0] / p[:, 2] + self.cx, self.fy * p[:, 1] / p[:, 2] + self.cy], axis=1
        )
