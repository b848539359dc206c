"""A compact YOLO-style single-stage brick detector (torch), its training and its evaluation.

Classes are the four Duplo colours; boxes are axis-aligned in pixels (x0, y0, x1, y1).
"""

from pgswarm.perception.detector.boxes import Detection, box_iou, nms
from pgswarm.perception.detector.metrics import average_precision, mean_average_precision
from pgswarm.perception.detector.model import (
    CLASSES,
    SHIPPED_WEIGHTS,
    BrickDetector,
    DetectorConfig,
)

__all__ = [
    "CLASSES",
    "SHIPPED_WEIGHTS",
    "BrickDetector",
    "Detection",
    "DetectorConfig",
    "average_precision",
    "box_iou",
    "mean_average_precision",
    "nms",
]
