"""Detection metrics: average precision at an IoU threshold (all-point interpolation, as VOC
2010+ and COCO's AP50 compute it), per class and averaged."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from pgswarm.perception.detector.boxes import Detection, box_iou

__all__ = ["average_precision", "mean_average_precision"]


def average_precision(
    detections: Sequence[Sequence[Detection]],
    truths: Sequence[np.ndarray],
    truth_labels: Sequence[np.ndarray],
    label: int,
    iou_threshold: float = 0.5,
) -> float:
    """AP of one class over a set of images.

    detections[i]: detections of image i; truths[i]: (G_i, 4) boxes [px]; truth_labels[i]: (G_i,).
    Returns NaN when the class never occurs in the truth.
    """
    records: list[tuple[float, int, int]] = []  # (score, image, detection index)
    for i, dets in enumerate(detections):
        records += [(d.score, i, k) for k, d in enumerate(dets) if d.label == label]
    records.sort(key=lambda r: -r[0])
    gt = [
        np.asarray(t, float)[np.asarray(lbl) == label]
        for t, lbl in zip(truths, truth_labels, strict=True)
    ]
    n_truth = sum(len(g) for g in gt)
    if n_truth == 0:
        return float("nan")
    used = [np.zeros(len(g), bool) for g in gt]
    tp = np.zeros(len(records))
    for r, (_, i, k) in enumerate(records):
        if len(gt[i]) == 0:
            continue
        ious = box_iou(np.asarray(detections[i][k].box), gt[i])[0]
        j = int(np.argmax(ious))
        if ious[j] >= iou_threshold and not used[i][j]:
            used[i][j] = True
            tp[r] = 1
    if not records:
        return 0.0
    ctp = np.cumsum(tp)
    recall = ctp / n_truth
    precision = ctp / np.arange(1, len(records) + 1)
    # All-point interpolation: precision envelope, integrated over recall.
    mrec = np.concatenate([[0.0], recall, [1.0]])
    mpre = np.concatenate([[0.0], precision, [0.0]])
    mpre = np.maximum.accumulate(mpre[::-1])[::-1]
    steps = np.where(mrec[1:] != mrec[:-1])[0]
    return float(np.sum((mrec[steps + 1] - mrec[steps]) * mpre[steps + 1]))


def mean_average_precision(
    detections: Sequence[Sequence[Detection]],
    truths: Sequence[np.ndarray],
    truth_labels: Sequence[np.ndarray],
    num_classes: int,
    iou_threshold: float = 0.5,
) -> tuple[float, list[float]]:
    """(mAP over the classes present, per-class AP list; NaN for absent classes)."""
    per_class = [
        average_precision(detections, truths, truth_labels, c, iou_threshold)
        for c in range(num_classes)
    ]
    present = [ap for ap in per_class if not np.isnan(ap)]
    return (float(np.mean(present)) if present else float("nan")), per_class
