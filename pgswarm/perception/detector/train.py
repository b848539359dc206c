"""Training of the brick detector: YOLOv5-style target assignment, GIoU + BCE losses, Adam.

Assignment: each ground-truth box is a positive for the cell holding its centre and for the two
neighbouring cells nearest to the centre (the horizontal and the vertical one), as YOLOv5 does;
where two boxes claim a cell the smaller box wins (small, far bricks are the hard ones).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import torch

from pgswarm.perception.detector.dataset import DetectionSet
from pgswarm.perception.detector.model import BrickDetector, DetectorConfig, decode_boxes

__all__ = ["TrainConfig", "build_targets", "detection_loss", "train_detector"]


@dataclass(frozen=True)
class TrainConfig:
    """epochs, batch size, learning rate (Adam, cosine decay), seed; loss weights."""

    epochs: int = 30
    batch: int = 16
    lr: float = 3e-3
    weight_decay: float = 1e-4
    seed: int = 0
    box_weight: float = 5.0
    obj_weight: float = 1.0
    cls_weight: float = 1.0
    flip: bool = True
    color_jitter: float = 0.15


def build_targets(
    boxes: list[np.ndarray], labels: list[np.ndarray], grid: tuple[int, int], stride: int
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Targets for a batch. grid: (Gy, Gx).

    Returns positive mask (B, Gy, Gx) bool, target boxes (B, Gy, Gx, 4) [px], classes (B, Gy, Gx).
    """
    gy, gx = grid
    b = len(boxes)
    pos = torch.zeros(b, gy, gx, dtype=torch.bool)
    tbox = torch.zeros(b, gy, gx, 4)
    tcls = torch.zeros(b, gy, gx, dtype=torch.long)
    area = torch.full((b, gy, gx), math.inf)
    for i, (bx, lb) in enumerate(zip(boxes, labels, strict=True)):
        for box, label in zip(np.asarray(bx, float), np.asarray(lb), strict=True):
            cx, cy = (box[0] + box[2]) / 2 / stride, (box[1] + box[3]) / 2 / stride
            a = float((box[2] - box[0]) * (box[3] - box[1]))
            j, k = int(cx), int(cy)
            fx, fy = cx - j, cy - k
            cells = [(k, j), (k, j - 1 if fx < 0.5 else j + 1), (k - 1 if fy < 0.5 else k + 1, j)]
            for r, c in cells:
                if 0 <= r < gy and 0 <= c < gx and a < area[i, r, c]:
                    pos[i, r, c] = True
                    tbox[i, r, c] = torch.as_tensor(box, dtype=torch.float32)
                    tcls[i, r, c] = int(label)
                    area[i, r, c] = a
    return pos, tbox, tcls


def _giou(a: torch.Tensor, b: torch.Tensor) -> torch.Tensor:
    """Generalised IoU of matching boxes. a, b: (N, 4) -> (N,)."""
    x0, y0 = torch.maximum(a[:, 0], b[:, 0]), torch.maximum(a[:, 1], b[:, 1])
    x1, y1 = torch.minimum(a[:, 2], b[:, 2]), torch.minimum(a[:, 3], b[:, 3])
    inter = (x1 - x0).clamp(min=0) * (y1 - y0).clamp(min=0)
    area_a = (a[:, 2] - a[:, 0]) * (a[:, 3] - a[:, 1])
    area_b = (b[:, 2] - b[:, 0]) * (b[:, 3] - b[:, 1])
    union = area_a + area_b - inter + 1e-7
    cw = torch.maximum(a[:, 2], b[:, 2]) - torch.minimum(a[:, 0], b[:, 0])
    ch = torch.maximum(a[:, 3], b[:, 3]) - torch.minimum(a[:, 1], b[:, 1])
    hull = cw * ch + 1e-7
    iou = inter / union
    return iou - (hull - union) / hull


def detection_loss(
    raw: torch.Tensor,
    targets: tuple[torch.Tensor, torch.Tensor, torch.Tensor],
    config: DetectorConfig,
    train: TrainConfig,
) -> tuple[torch.Tensor, dict[str, float]]:
    """Total loss and its parts. raw: (B, Gy, Gx, 5 + C) from the model."""
    pos, tbox, tcls = targets
    bce = torch.nn.functional.binary_cross_entropy_with_logits
    obj_target = pos.float()
    obj = bce(raw[..., 0], obj_target)
    if pos.any():
        pred = decode_boxes(raw, config)[pos]
        box = (1.0 - _giou(pred, tbox[pos])).mean()
        onehot = torch.nn.functional.one_hot(tcls[pos], config.num_classes).float()
        cls = bce(raw[..., 5:][pos], onehot)
    else:
        box = cls = raw.sum() * 0.0
    total = train.box_weight * box + train.obj_weight * obj * 10 + train.cls_weight * cls
    parts = {"box": float(box.detach()), "obj": float(obj.detach()), "cls": float(cls.detach())}
    return total, parts


def _augment(
    images: np.ndarray, boxes: list[np.ndarray], rng: np.random.Generator, train: TrainConfig
) -> tuple[np.ndarray, list[np.ndarray]]:
    out = images.astype(np.float32)
    new_boxes = []
    width = images.shape[2]
    for i in range(len(out)):
        b = np.asarray(boxes[i], np.float32).copy()
        if train.flip and rng.random() < 0.5:
            out[i] = out[i, :, ::-1]
            b[:, [0, 2]] = width - b[:, [2, 0]]
        if train.color_jitter:
            gain = 1 + rng.uniform(-train.color_jitter, train.color_jitter, 3)
            out[i] = out[i] * gain * (1 + rng.uniform(-train.color_jitter, train.color_jitter))
        new_boxes.append(b)
    return np.clip(out, 0, 255) / 255.0, new_boxes


def train_detector(
    data: DetectionSet,
    config: DetectorConfig | None = None,
    train: TrainConfig | None = None,
    progress: Callable[[int, int, dict[str, float]], None] | None = None,
) -> tuple[BrickDetector, list[dict[str, float]]]:
    """Train a detector on ``data``; returns the model and per-epoch mean losses.

    progress(step, total_steps, losses) is called after every optimiser step.
    """
    config = config or DetectorConfig()
    train = train or TrainConfig()
    torch.manual_seed(train.seed)
    rng = np.random.default_rng(train.seed)
    model = BrickDetector(config).to(memory_format=torch.channels_last)  # type: ignore[call-overload]
    opt = torch.optim.AdamW(model.parameters(), lr=train.lr, weight_decay=train.weight_decay)
    n = len(data)
    steps_per_epoch = max(1, math.ceil(n / train.batch))
    total = steps_per_epoch * train.epochs
    sched = torch.optim.lr_scheduler.OneCycleLR(
        opt, max_lr=train.lr, total_steps=total, pct_start=0.1
    )
    grid = (data.images.shape[1] // config.stride, data.images.shape[2] // config.stride)
    history: list[dict[str, float]] = []
    step = 0
    model.train()
    started = time.perf_counter()
    for _epoch in range(train.epochs):
        order = rng.permutation(n)
        sums: dict[str, float] = {"loss": 0.0, "box": 0.0, "obj": 0.0, "cls": 0.0}
        for s in range(steps_per_epoch):
            idx = order[s * train.batch : (s + 1) * train.batch]
            imgs, boxes = _augment(data.images[idx], [data.boxes[i] for i in idx], rng, train)
            x = (
                torch.from_numpy(imgs)
                .permute(0, 3, 1, 2)
                .contiguous(memory_format=torch.channels_last)
            )
            targets = build_targets(boxes, [data.labels[i] for i in idx], grid, config.stride)
            loss, parts = detection_loss(model(x), targets, config, train)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            sched.step()
            step += 1
            sums["loss"] += float(loss.detach())
            for k, v in parts.items():
                sums[k] += v
            if progress is not None:
                progress(step, total, {"loss": float(loss.detach()), **parts})
        history.append({k: v / steps_per_epoch for k, v in sums.items()})
    history[-1]["seconds"] = time.perf_counter() - started
    model.eval()
    return model, history
