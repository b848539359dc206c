"""AprilTag images, tag frames, and the tag map file against the layouts they come from."""

from __future__ import annotations

import numpy as np
import pytest
import yaml

from pgswarm.errors import ConfigError
from pgswarm.perception import TagDetector
from pgswarm.scenario import load_scenario
from pgswarm.sim.tags import (
    CORNER_ORDER,
    tag_corners,
    tag_frame,
    tag_image,
    tag_map,
    write_tag_map,
)

LAYOUTS = [
    load_scenario(s).layout(name)
    for s in ("brick_layering", "two_walls")
    for name in ("physical", "large")
]


@pytest.mark.parametrize("tag_id", [0, 3, 17, 586])
def test_tag_image_decodes_to_its_id_with_upright_corners(tag_id: int) -> None:
    cell, quiet = 6, 1
    image = tag_image(tag_id, cell_px=cell, quiet_cells=quiet)
    assert image.shape == ((8 + 2 * quiet) * cell,) * 2 and image.dtype == np.uint8
    # The quiet border is white, the code's own border black.
    assert np.all(image[:cell] == 255) and np.all(image[cell : 2 * cell, cell:-cell] == 0)
    padded = np.pad(image, 20, constant_values=255)
    detections = TagDetector().detect(padded)
    assert [d.tag_id for d in detections] == [tag_id]
    lo, hi = 20 + quiet * cell, 20 + (quiet + 8) * cell
    # Upright black square: TL, TR, BR, BL in (u, v) pixel coordinates.
    expected = np.array([[lo, lo], [hi, lo], [hi, hi], [lo, hi]], dtype=float)
    ours = detections[0].corners  # TagDetector gives the map's corner order
    assert np.allclose(ours, expected, atol=1.0)


def test_tag_image_rejects_unknown_ids() -> None:
    with pytest.raises(ConfigError, match=r"587|0\.\.586"):
        tag_image(587)
    with pytest.raises(ConfigError, match="tag36h11"):
        tag_image(-1)


@pytest.mark.parametrize("layout", LAYOUTS, ids=lambda lay: lay.name)
def test_tag_frames_and_corners_follow_the_layout(layout) -> None:
    for tag in layout.tags:
        rotation, origin = tag_frame(tag)
        assert np.allclose(rotation.T @ rotation, np.eye(3)) and np.isclose(
            np.linalg.det(rotation), 1
        )
        assert np.allclose(rotation[:2, 2], tag.facing) and np.allclose(origin, tag.position)
        corners = tag_corners(tag)
        assert np.allclose(corners.mean(axis=0), tag.position)
        edges = np.linalg.norm(np.roll(corners, -1, axis=0) - corners, axis=1)
        assert np.allclose(edges, tag.size)
        # The corners lie in the wall plane through the centre.
        assert np.allclose((corners - origin) @ rotation[:, 2], 0)
        top_left, top_right, bottom_right, bottom_left = corners
        assert top_left[2] > bottom_left[2] and np.isclose(top_left[2], top_right[2])
        # Seen facing the tag (looking along -normal), "right" is up x normal.
        right = np.cross([0, 0, 1], [*tag.facing, 0])
        assert (top_right - top_left) @ right > 0 and (bottom_right - bottom_left) @ right > 0


@pytest.mark.parametrize("layout", LAYOUTS, ids=lambda lay: lay.name)
def test_written_tag_map_matches_the_layout(layout, tmp_path) -> None:
    path = write_tag_map(layout, tmp_path / "map" / "tags.yaml")
    doc = yaml.safe_load(path.read_text())
    assert doc == yaml.safe_load(yaml.safe_dump(tag_map(layout)))
    assert doc["family"] == "tag36h11" and doc["corner_order"] == list(CORNER_ORDER)
    by_id = {t["id"]: t for t in doc["tags"]}
    assert sorted(by_id) == sorted(t.id for t in layout.tags)
    for tag in layout.tags:
        entry = by_id[tag.id]
        assert entry["size"] == pytest.approx(tag.size)
        assert np.allclose(entry["center"], tag.position, atol=1e-6)
        assert np.allclose(entry["corners"], tag_corners(tag), atol=1e-6)
        assert np.allclose(entry["normal"][:2], tag.facing, atol=1e-6)
        # quat_wxyz rotates the tag frame's x axis onto the viewer's right.
        w, x, y, z = entry["quat_wxyz"]
        x_axis = np.array([1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)])
        assert np.allclose(x_axis, tag_frame(tag)[0][:, 0], atol=1e-6)


def test_tag_map_loads_in_perception(tmp_path) -> None:
    tag_map_module = pytest.importorskip("pgswarm.perception.tag_map")
    layout = LAYOUTS[0]
    path = write_tag_map(layout, tmp_path / "tags.yaml")
    loaded = tag_map_module.TagMap.load(path)
    for tag in layout.tags:
        assert np.allclose(loaded.corners[tag.id], tag_corners(tag), atol=1e-6)
        rotation, center = loaded.pose(tag.id)
        assert np.allclose(rotation, tag_frame(tag)[0], atol=1e-6)
        assert np.allclose(center, tag.position, atol=1e-6)
