"""A labelled image set for the brick detector, stored as one compressed .npz file."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pgswarm.errors import InputError

__all__ = ["DetectionSet"]


@dataclass
class DetectionSet:
    """images: (N, H, W, 3) uint8 RGB; boxes[i]: (G_i, 4) float32 (x0, y0, x1, y1) [px];
    labels[i]: (G_i,) int64 class indices; meta: how the set was made (generator, seed, ...)."""

    images: np.ndarray
    boxes: list[np.ndarray]
    labels: list[np.ndarray]
    meta: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.images.ndim != 4 or self.images.shape[-1] != 3 or self.images.dtype != np.uint8:
            raise InputError(
                f"images must be uint8 (N, H, W, 3), got {self.images.dtype} {self.images.shape}"
            )
        if not (len(self.boxes) == len(self.labels) == len(self.images)):
            raise InputError(
                f"{len(self.images)} images but {len(self.boxes)} box sets and {len(self.labels)} label sets"
            )

    def __len__(self) -> int:
        return len(self.images)

    def save(self, path: str | Path) -> None:
        counts = np.array([len(b) for b in self.boxes], dtype=np.int64)
        np.savez_compressed(
            path,
            images=self.images,
            counts=counts,
            boxes=np.concatenate(self.boxes).astype(np.float32)
            if counts.sum()
            else np.zeros((0, 4), np.float32),
            labels=np.concatenate(self.labels).astype(np.int64)
            if counts.sum()
            else np.zeros(0, np.int64),
            meta=np.array(repr(self.meta)),
        )

    @classmethod
    def load(cls, path: str | Path) -> DetectionSet:
        path = Path(path)
        try:
            data = np.load(path, allow_pickle=False)
            counts = data["counts"]
            splits = np.cumsum(counts)[:-1]
            boxes = np.split(data["boxes"], splits)
            labels = np.split(data["labels"], splits)
            images = data["images"]
            meta_text = str(data["meta"])
        except (OSError, KeyError, ValueError) as exc:
            raise InputError(f"not a detection set ({exc})", path) from exc
        import ast

        meta = ast.literal_eval(meta_text) if meta_text else {}
        return cls(images, list(boxes), list(labels), meta)

    def subset(self, index: np.ndarray) -> DetectionSet:
        idx = np.asarray(index)
        return DetectionSet(
            self.images[idx],
            [self.boxes[i] for i in idx],
            [self.labels[i] for i in idx],
            dict(self.meta),
        )
