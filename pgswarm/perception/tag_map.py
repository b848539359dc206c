"""The arena's tag map: where each AprilTag is in the world, as data a robot loads.

File format (YAML)::

    family: tag36h11
    corner_order: [top-left, top-right, bottom-right, bottom-left]   # seen from the front
    tags:
      - {id: 0, size: 0.12, center: [x, y, z], corners: [[x, y, z], ...]}   # world frame [m]

The twin writes it from the scenario layout; on hardware it is measured and kept in hardware/.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from pgswarm.errors import ConfigError
from pgswarm.scenario import Layout

__all__ = ["CORNER_ORDER", "TagMap", "tag_corners_world"]

CORNER_ORDER = ("top-left", "top-right", "bottom-right", "bottom-left")


def tag_corners_local(size: float) -> np.ndarray:
    """(4, 3) corners in the tag frame (x right, y up, z out of the face) [m], CORNER_ORDER."""
    h = size / 2
    return np.array([[-h, h, 0.0], [h, h, 0.0], [h, -h, 0.0], [-h, -h, 0.0]])


def tag_corners_world(layout: Layout) -> dict[int, np.ndarray]:
    """Tag id -> (4, 3) world corners [m] of every tag in a layout."""
    return {tag.id: tag.corners_world() for tag in layout.tags}


@dataclass(frozen=True)
class TagMap:
    """Known tags. corners: id -> (4, 3) world corners [m]; sizes: id -> edge [m]."""

    corners: dict[int, np.ndarray]
    sizes: dict[int, float]

    @classmethod
    def from_layout(cls, layout: Layout) -> TagMap:
        return cls(tag_corners_world(layout), {t.id: t.size for t in layout.tags})

    def pose(self, tag_id: int) -> tuple[np.ndarray, np.ndarray]:
        """World pose of a tag: (R (3, 3) world <- tag, centre (3,) [m]) from its corners."""
        c = self.corners[tag_id]
        x = c[1] - c[0]
        y = c[0] - c[3]
        x /= np.linalg.norm(x)
        y -= x * (x @ y)
        y /= np.linalg.norm(y)
        return np.stack([x, y, np.cross(x, y)], axis=1), c.mean(axis=0)

    def save(self, path: str | Path) -> None:
        tags = [
            {
                "id": int(i),
                "size": float(self.sizes[i]),
                "center": [round(float(v), 6) for v in self.corners[i].mean(axis=0)],
                "corners": [[round(float(v), 6) for v in row] for row in self.corners[i]],
            }
            for i in sorted(self.corners)
        ]
        doc = {"family": "tag36h11", "corner_order": list(CORNER_ORDER), "tags": tags}
        Path(path).write_text(yaml.safe_dump(doc, sort_keys=False))

    @classmethod
    def load(cls, path: str | Path) -> TagMap:
        path = Path(path)
        try:
            doc = yaml.safe_load(path.read_text())
        except (OSError, yaml.YAMLError) as exc:
            raise ConfigError(f"cannot read tag map: {exc}", path) from exc
        if not isinstance(doc, dict) or not isinstance(doc.get("tags"), list):
            raise ConfigError("expected a mapping with a list 'tags'", path, "tags")
        if doc.get("family", "tag36h11") != "tag36h11":
            raise ConfigError(f"family {doc['family']!r}; supported: 'tag36h11'", path, "family")
        corners: dict[int, np.ndarray] = {}
        sizes: dict[int, float] = {}
        for k, tag in enumerate(doc["tags"]):
            key = f"tags[{k}]"
            try:
                tag_id = int(tag["id"])
                c = np.asarray(tag["corners"], dtype=float)
                size = float(tag["size"])
            except (KeyError, TypeError, ValueError) as exc:
                raise ConfigError(f"needs id, size and corners ({exc})", path, key) from exc
            if c.shape != (4, 3):
                raise ConfigError(f"corners must be 4 x [x, y, z], got {c.tolist()}", path, key)
            if tag_id in corners:
                raise ConfigError(f"duplicate tag id {tag_id}", path, key)
            corners[tag_id], sizes[tag_id] = c, size
        return cls(corners, sizes)
