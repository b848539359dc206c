"""A compact YOLO-style single-stage brick detector (torch), its training and its evaluation.

Classes are the four Duplo colours; boxes are axis-aligned in pixels (x0, y0, x1, y1).
"""

from typing import TYPE_CHECKING

from pgswarm._lazy import lazy_exports

if TYPE_CHECKING:
    from pgswarm.perception.detector.boxes import Detection, box_iou, nms
    from pgswarm.perception.detector.metrics import average_precision, mean_average_precision
    from pgswarm.perception.detector.model import CLASSES, BrickDetector, DetectorConfig
    from pgswarm.perception.detector.protocol import BoxDetector
    from pgswarm.perception.detector.shipped import SHIPPED_WEIGHTS, load_detector

__all__ = [
    "CLASSES",
    "SHIPPED_WEIGHTS",
    "BoxDetector",
    "BrickDetector",
    "Detection",
    "DetectorConfig",
    "average_precision",
    "box_iou",
    "load_detector",
    "mean_average_precision",
    "nms",
]

# Public name -> the submodule that defines it, imported on first use (PEP 562), so that
# importing this package (or a light submodule of it) stays cheap.
_EXPORTS: dict[str, str] = {
    "CLASSES": "pgswarm.perception.detector.model",
    "SHIPPED_WEIGHTS": "pgswarm.perception.detector.shipped",
    "BoxDetector": "pgswarm.perception.detector.protocol",
    "BrickDetector": "pgswarm.perception.detector.model",
    "Detection": "pgswarm.perception.detector.boxes",
    "DetectorConfig": "pgswarm.perception.detector.model",
    "average_precision": "pgswarm.perception.detector.metrics",
    "box_iou": "pgswarm.perception.detector.boxes",
    "load_detector": "pgswarm.perception.detector.shipped",
    "mean_average_precision": "pgswarm.perception.detector.metrics",
    "nms": "pgswarm.perception.detector.boxes",
}

if not TYPE_CHECKING:
    __getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
