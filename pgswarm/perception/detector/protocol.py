"""What perception needs of a brick detector: the one box-detector protocol (no torch).

:class:`~pgswarm.perception.detector.BrickDetector` (the shipped network) implements it; so do
test fakes and the one-frame cache of the camera sources. The pipeline
(:mod:`pgswarm.perception.pipeline`) and the grasp-time estimator
(:mod:`pgswarm.perception.grasp_estimate`) take any :class:`BoxDetector`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Protocol

import numpy as np

from pgswarm.perception.detector.boxes import Detection

__all__ = ["BoxDetector"]


class BoxDetector(Protocol):
    """Anything that finds bricks in RGB images.

    ``detect(images)``: images (H, W, 3) or (B, H, W, 3) uint8 RGB -> per image a sequence of
    :class:`~pgswarm.perception.detector.boxes.Detection` (box (x0, y0, x1, y1) [px], label: index
    into BRICK_COLORS (red, yellow, green, white), score in [0, 1]); one image gives one list.
    """

    def detect(self, images: np.ndarray) -> Sequence[Sequence[Detection]]: ...
