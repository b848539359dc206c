"""Labelled views for the detector: boxes agree with the bricks' projected poses; seeded."""

from __future__ import annotations

import numpy as np
import pytest

from pgswarm.scenario import load_scenario
from pgswarm.sim.labelled_views import Randomisation, render_labelled_views
from pgswarm.sim.render import project


@pytest.fixture(scope="module")
def layout():  # type: ignore[no-untyped-def]
    return load_scenario("brick_layering").layout("physical")


def test_views_have_boxes_inside_the_image_with_valid_labels(layout) -> None:  # type: ignore[no-untyped-def]
    views = render_labelled_views(layout, 8, seed=3)
    assert views.images.shape == (8, 240, 320, 3) and views.images.dtype == np.uint8
    total = 0
    for boxes, labels in zip(views.boxes, views.labels, strict=True):
        total += len(boxes)
        assert np.all(boxes[:, 0] < boxes[:, 2]) and np.all(boxes[:, 1] < boxes[:, 3])
        assert (
            np.all(boxes >= 0)
            and np.all(boxes[:, [0, 2]] <= 320)
            and np.all(boxes[:, [1, 3]] <= 240)
        )
        assert set(labels.tolist()) <= {0, 1, 2, 3}
    assert total >= 8  # bricks are put in view on purpose
    assert views.meta["seed"] == 3


def test_same_seed_same_views_other_seed_other_views(layout) -> None:  # type: ignore[no-untyped-def]
    a = render_labelled_views(layout, 3, seed=5)
    b = render_labelled_views(layout, 3, seed=5)
    c = render_labelled_views(layout, 3, seed=6)
    assert np.array_equal(a.images, b.images)
    assert all(np.array_equal(x, y) for x, y in zip(a.boxes, b.boxes, strict=True))
    assert not np.array_equal(a.images, c.images)


def test_boxes_contain_the_projected_brick_centres(layout) -> None:  # type: ignore[no-untyped-def]
    """Re-create one view's scene state and check each labelled box holds a brick's centre."""
    from pgswarm.sim import labelled_views as lv

    rng = np.random.default_rng(11)
    stage = lv._Stage(layout, 6, 4, 320, 240, 11)
    try:
        for _ in range(4):
            _, boxes, labels = lv._draw_view(stage, rng, Randomisation())
            m, d = stage.scene.model, stage.scene.data
            centres = np.array([d.xpos[stage.scene.bricks[n].body] for n in stage.brick_names])
            uv = project(m, d, "r0/camera", centres, 320, 240)
            for box, label in zip(boxes, labels, strict=True):
                inside = (
                    (uv[:, 0] >= box[0] - 2)
                    & (uv[:, 0] <= box[2] + 2)
                    & (uv[:, 1] >= box[1] - 2)
                    & (uv[:, 1] <= box[3] + 2)
                    & (stage.colour_index == label)
                )
                assert inside.any(), (box, label)
    finally:
        stage.close()
