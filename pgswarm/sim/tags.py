"""AprilTag 36h11 markers of an arena: their images, their world poses and the tag map file.

Images come from OpenCV's copy of the tag family (``cv2.aruco.DICT_APRILTAG_36h11``), generated
at build time, never downloaded. An image is the 8 x 8-cell black-bordered code plus a white quiet
border (default one cell, as in the AprilTag reference images); a layout's tag ``size`` is the
edge of the black square, so the printed square including the quiet border is ``size * 10 / 8``.

Tag frame (right-handed): origin at the tag centre; x to the viewer's right and y up (world +z)
as seen by someone facing the tag; z the outward normal (the layout's ``facing``, into the arena).

Corner order in the tag map, written into the file too: top-left, top-right, bottom-right,
bottom-left as seen facing the tag (OpenCV ArUco's order). The perception's TagDetector reports
detected corners in the same order.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import yaml

from pgswarm.errors import ConfigError
from pgswarm.scenario import Layout, TagSpec

__all__ = [
    "CORNER_ORDER",
    "TAG_CELLS",
    "TAG_FAMILY",
    "tag_corners",
    "tag_frame",
    "tag_image",
    "tag_map",
    "write_tag_map",
]

TAG_FAMILY = "tag36h11"
TAG_CELLS = 8  # cells across the black square of a tag36h11 code (6 data + 2 border)
CORNER_ORDER = ("top-left", "top-right", "bottom-right", "bottom-left")
_MAX_ID = 586  # tag36h11 has 587 codes


def tag_image(tag_id: int, cell_px: int = 8, quiet_cells: int = 1) -> np.ndarray:
    """The tag's image, upright as printed: row 0 at the top.

    tag_id: 0..586; cell_px: pixels per code cell; quiet_cells: width of the white border [cells].
    Returns (S, S) uint8 with S = (8 + 2 * quiet_cells) * cell_px, 0 black and 255 white.
    """
    if not 0 <= tag_id <= _MAX_ID:
        raise ConfigError(f"tag id {tag_id} is not in {TAG_FAMILY} (ids 0..{_MAX_ID})")
    if cell_px < 1 or quiet_cells < 0:
        raise ConfigError(
            f"cell_px must be >= 1 and quiet_cells >= 0, got {cell_px}, {quiet_cells}"
        )
    import cv2

    dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_APRILTAG_36h11)
    code = cv2.aruco.generateImageMarker(dictionary, tag_id, TAG_CELLS * cell_px, borderBits=1)
    pad = quiet_cells * cell_px
    return np.pad(code, pad, mode="constant", constant_values=255).astype(np.uint8)


def tag_frame(tag: TagSpec) -> tuple[np.ndarray, np.ndarray]:
    """The tag frame in the world: rotation (3, 3) with columns x, y, z of the tag, origin (3,) [m].

    The layout's own convention (:meth:`TagSpec.frame`), returned with the tag centre.
    """
    return tag.frame(), np.asarray(tag.position, dtype=float)


def tag_corners(tag: TagSpec) -> np.ndarray:
    """(4, 3) world positions of the black square's corners [m], in :data:`CORNER_ORDER`
    (:meth:`TagSpec.corners_world`)."""
    return tag.corners_world()


def _quat_wxyz(rotation: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (3, 3)."""
    import mujoco

    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, np.ascontiguousarray(rotation).reshape(9))
    return quat


def tag_map(layout: Layout) -> dict[str, Any]:
    """The tag map of a layout as plain data (what :func:`write_tag_map` writes).

    Keys: family, frame, corner_order, layout, tags (sorted by id): id, size [m], center (3,) [m],
    normal (3,), quat_wxyz (4,) of the tag frame in the world, corners (4, 3) [m].
    """
    tags = []
    for tag in sorted(layout.tags, key=lambda t: t.id):
        rotation, origin = tag_frame(tag)
        tags.append(
            {
                "id": tag.id,
                "size": float(tag.size),
                "center": [round(float(v), 6) for v in origin],
                "normal": [round(float(v), 6) for v in rotation[:, 2]],
                "quat_wxyz": [round(float(v), 9) for v in _quat_wxyz(rotation)],
                "corners": [[round(float(v), 6) for v in c] for c in tag_corners(tag)],
            }
        )
    return {
        "family": TAG_FAMILY,
        "layout": layout.name,
        "frame": (
            "world: origin at the arena centre on the floor, x right, y toward the north "
            "(target) wall, z up [m]. Tag frame: x right and y up as seen facing the tag, "
            "z out of the tag face into the arena; size is the black square's edge."
        ),
        "corner_order": list(CORNER_ORDER),
        "corner_order_note": "as seen facing the tag (OpenCV ArUco order)",
        "tags": tags,
    }


def write_tag_map(layout: Layout, path: str | Path) -> Path:
    """Write the layout's tag map as YAML (see :func:`tag_map`); returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = yaml.safe_dump(tag_map(layout), sort_keys=False, default_flow_style=None, width=100)
    path.write_text(
        f"# AprilTag map written by pgswarm.sim.tags for layout '{layout.name}'.\n{text}"
    )
    return path
