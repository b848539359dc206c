"""The network: a small convolutional backbone, one feature merge, and a YOLO-style dense head.

Output grid: stride 8 (40 x 30 cells at 320 x 240). Each cell predicts objectness, a box and
class scores. Box decoding follows YOLOv5: centre = (cell + 2 sigmoid(t) - 0.5) * stride, size =
anchor * (2 sigmoid(t))^2, so a cell can reach half a cell beyond itself and sizes span 0..4
anchors. One anchor suffices: Duplo bricks span ~10-130 px at the working distances.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from pgswarm.errors import PgswarmError
from pgswarm.perception.detector.boxes import Detection, nms
from pgswarm.perception.detector.shipped import SHIPPED_WEIGHTS

__all__ = ["CLASSES", "SHIPPED_WEIGHTS", "BrickDetector", "DetectorConfig", "decode"]

CLASSES = ("red", "yellow", "green", "white")


def _inside(dets: list[Detection], width: int, height: int) -> list[Detection]:
    """The detections whose box centre lies in a width x height [px] image, clipped to it."""
    out = []
    for d in dets:
        x0, y0, x1, y1 = d.box
        if not (0 <= (x0 + x1) / 2 < width and 0 <= (y0 + y1) / 2 < height):
            continue
        box = (max(0.0, x0), max(0.0, y0), min(float(width), x1), min(float(height), y1))
        out.append(Detection(box, d.label, d.score))
    return out


@dataclass(frozen=True)
class DetectorConfig:
    """Architecture and post-processing.

    width: channels of the first stage (later stages use 2x, 4x, 8x); stride: output stride
    [px]; anchor: box size at a raw prediction of 0 is anchor [px]; score_threshold, nms_iou:
    post-processing.
    """

    width: int = 16
    stride: int = 8
    anchor: float = 32.0
    score_threshold: float = 0.3
    nms_iou: float = 0.5
    num_classes: int = len(CLASSES)


def _conv(c_in: int, c_out: int, k: int = 3, s: int = 1) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(c_in, c_out, k, s, k // 2, bias=False), nn.BatchNorm2d(c_out), nn.SiLU()
    )


class _Residual(nn.Module):
    def __init__(self, c: int):
        super().__init__()
        self.body = nn.Sequential(_conv(c, c // 2, 1), _conv(c // 2, c, 3))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x + self.body(x)


class BrickDetector(nn.Module):
    """Images in, dense predictions out.

    forward(x): x (B, 3, H, W) float in [0, 1], H and W multiples of 16 -> (B, H/8, W/8, 5 + C)
    raw outputs: objectness logit, box (tx, ty, tw, th), class logits.
    """

    def __init__(self, config: DetectorConfig | None = None):
        super().__init__()
        self.config = config or DetectorConfig()
        self.metadata: dict[str, Any] = {}  # provenance of loaded weights (command, seed, data)
        w = self.config.width
        self.stage8 = nn.Sequential(
            _conv(3, w, 3, 2),
            _conv(w, 2 * w, 3, 2),
            _Residual(2 * w),
            _conv(2 * w, 4 * w, 3, 2),
            _Residual(4 * w),
        )
        self.stage16 = nn.Sequential(_conv(4 * w, 8 * w, 3, 2), _Residual(8 * w), _Residual(8 * w))
        self.merge = nn.Sequential(_conv(12 * w, 4 * w, 1), _Residual(4 * w))
        self.head = nn.Conv2d(4 * w, 5 + self.config.num_classes, 1)
        with torch.no_grad():  # start with low objectness: few false positives early on
            bias = self.head.bias
            assert bias is not None
            bias[0] = -4.0

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        c8 = self.stage8(x)
        c16 = self.stage16(c8)
        up = nn.functional.interpolate(c16, size=c8.shape[-2:], mode="nearest")
        out = self.head(self.merge(torch.cat([c8, up], dim=1)))
        return out.permute(0, 2, 3, 1)

    # Inference -------------------------------------------------------------------
    @torch.no_grad()
    def detect(self, images: np.ndarray) -> list[list[Detection]]:
        """Detect bricks. images: (H, W, 3) or (B, H, W, 3) uint8 RGB of any size, read-only
        arrays included -> detections per image, boxes in the image's pixels [px].

        The network needs sides that are multiples of 16: the image is padded with black at
        the right and bottom (never scaled: the brick sizes it learned stay what they are),
        and a box whose centre lies in the padding is dropped, the others clipped to the
        image."""
        batch = np.asarray(images)
        if batch.ndim == 3:
            batch = batch[None]
        if batch.ndim != 4 or batch.shape[-1] != 3 or batch.dtype != np.uint8:
            raise PgswarmError(
                f"detector needs uint8 (B, H, W, 3) RGB, got {batch.dtype} {batch.shape}"
            )
        h, w = batch.shape[1:3]
        if h == 0 or w == 0:
            raise PgswarmError(f"detector got an empty image, {h}x{w} px")
        pad_h, pad_w = -h % 16, -w % 16
        if pad_h or pad_w:
            batch = np.pad(batch, ((0, 0), (0, pad_h), (0, pad_w), (0, 0)))
        elif not batch.flags.writeable or not batch.flags.c_contiguous:
            batch = np.ascontiguousarray(batch).copy()  # torch wants a writable buffer
        was_training = self.training
        self.eval()
        x = torch.from_numpy(batch).permute(0, 3, 1, 2).float().div_(255.0)
        x = x.contiguous(memory_format=torch.channels_last)
        raw = self(x)
        self.train(was_training)
        out = [decode(r, self.config) for r in raw]
        if pad_h or pad_w:
            out = [_inside(dets, w, h) for dets in out]
        return out

    # Files ---------------------------------------------------------------------------
    def save(self, path: str | Path, metadata: dict[str, Any] | None = None) -> None:
        """Weights (float16 to keep the shipped file small), config and provenance."""
        state = {k: v.half() if v.is_floating_point() else v for k, v in self.state_dict().items()}
        torch.save({"config": asdict(self.config), "state": state, "meta": metadata or {}}, path)

    @classmethod
    def load(cls, path: str | Path) -> BrickDetector:
        path = Path(path)
        if not path.is_file():
            raise PgswarmError(f"{path}: detector weights not found")
        blob = torch.load(path, map_location="cpu", weights_only=True)
        model = cls(DetectorConfig(**blob["config"]))
        model.load_state_dict(
            {k: v.float() if v.is_floating_point() else v for k, v in blob["state"].items()}
        )
        model.metadata = blob.get("meta", {})
        model.eval()
        return model


def decode_boxes(raw: torch.Tensor, config: DetectorConfig) -> torch.Tensor:
    """Boxes from raw outputs. raw: (..., Gy, Gx, 5 + C) -> (..., Gy, Gx, 4) (x0, y0, x1, y1) [px]."""
    gy, gx = raw.shape[-3], raw.shape[-2]
    ys, xs = torch.meshgrid(torch.arange(gy), torch.arange(gx), indexing="ij")
    s = config.stride
    t = raw[..., 1:5].sigmoid() * 2
    cx = (xs + t[..., 0] - 0.5) * s
    cy = (ys + t[..., 1] - 0.5) * s
    w = config.anchor * t[..., 2] ** 2
    h = config.anchor * t[..., 3] ** 2
    return torch.stack([cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2], dim=-1)


def decode(raw: torch.Tensor, config: DetectorConfig) -> list[Detection]:
    """Detections of one image from its raw grid (Gy, Gx, 5 + C), after class-wise NMS."""
    boxes = decode_boxes(raw, config).reshape(-1, 4)
    obj = raw[..., 0].sigmoid().reshape(-1)
    cls = raw[..., 5:].sigmoid().reshape(-1, config.num_classes)
    score, label = (obj[:, None] * cls).max(dim=1)
    keep = score > config.score_threshold
    b, sc, lb = boxes[keep].numpy(), score[keep].numpy(), label[keep].numpy()
    found: list[Detection] = []
    for c in np.unique(lb):
        idx = np.where(lb == c)[0]
        for k in nms(b[idx], sc[idx], config.nms_iou):
            i = idx[k]
            found.append(Detection(tuple(float(v) for v in b[i]), int(c), float(sc[i])))  # type: ignore[arg-type]
    found.sort(key=lambda d: -d.score)
    return found
