"""The brick detector: box arithmetic, AP, the network's contract, files, and that it learns."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import torch

from pgswarm.errors import PgswarmError
from pgswarm.perception.detector import (
    BrickDetector,
    Detection,
    DetectorConfig,
    average_precision,
    box_iou,
    mean_average_precision,
    nms,
)
from pgswarm.perception.detector.dataset import DetectionSet
from pgswarm.perception.detector.train import TrainConfig, build_targets, train_detector

torch.set_num_threads(1)


def test_iou_of_known_boxes() -> None:
    a = np.array([[0, 0, 10, 10]])
    b = np.array([[5, 0, 15, 10], [20, 20, 30, 30], [0, 0, 10, 10]])
    assert np.allclose(box_iou(a, b), [[50 / 150, 0.0, 1.0]])


def test_nms_keeps_the_best_of_overlapping_boxes() -> None:
    boxes = np.array([[0, 0, 10, 10], [1, 0, 11, 10], [50, 50, 60, 60]], float)
    keep = nms(boxes, np.array([0.8, 0.9, 0.3]), 0.5)
    assert keep.tolist() == [1, 2]


def test_average_precision_by_hand() -> None:
    truth = [np.array([[0, 0, 10, 10], [20, 0, 30, 10]], float)]
    labels = [np.array([0, 0])]
    # One hit, then a false positive, then the second hit: P/R = (1, .5), (.5, .5), (.67, 1).
    dets = [
        [
            Detection((0, 0, 10, 10), 0, 0.9),
            Detection((40, 40, 50, 50), 0, 0.8),
            Detection((20, 0, 30, 10), 0, 0.7),
        ]
    ]
    # Envelope: precision 1 up to recall 0.5, then 2/3 up to recall 1.
    assert average_precision(dets, truth, labels, 0) == pytest.approx(0.5 * 1 + 0.5 * 2 / 3)
    # A duplicate detection of the same box is a false positive.
    dup = [[Detection((0, 0, 10, 10), 0, 0.9), Detection((0, 0, 10, 10), 0, 0.8)]]
    assert average_precision(dup, truth, labels, 0) == pytest.approx(0.5)
    m, per = mean_average_precision(dets, truth, labels, 2)
    assert np.isnan(per[1]) and m == pytest.approx(per[0])


def test_targets_mark_the_centre_cell_and_two_neighbours() -> None:
    pos, tbox, tcls = build_targets([np.array([[10, 10, 30, 22]])], [np.array([2])], (4, 5), 8)
    # Centre (20, 16) / 8 = (2.5, 2.0): cell (row 2, col 2), right neighbour, upper neighbour.
    assert sorted(map(tuple, torch.nonzero(pos[0]).tolist())) == [(1, 2), (2, 2), (2, 3)]
    assert torch.all(tcls[0][pos[0]] == 2)
    assert torch.allclose(tbox[0, 2, 2], torch.tensor([10.0, 10, 30, 22]))


def test_network_output_shape_and_input_checks() -> None:
    model = BrickDetector(DetectorConfig(width=8))
    raw = model(torch.zeros(2, 3, 96, 128))
    assert raw.shape == (2, 12, 16, 9)
    with pytest.raises(PgswarmError, match="empty image"):
        model.detect(np.zeros((0, 128, 3), np.uint8))
    with pytest.raises(PgswarmError, match="uint8"):
        model.detect(np.zeros((96, 128, 3), np.float32))


def test_save_and_load_give_the_same_detections(tmp_path: Path) -> None:
    torch.manual_seed(0)
    model = BrickDetector(DetectorConfig(width=8, score_threshold=0.0))
    with torch.no_grad():
        model.head.bias[0] = 2.0  # make sure something is detected
    path = tmp_path / "w.pt"
    model.save(path, {"seed": 0})
    loaded = BrickDetector.load(path)
    image = np.random.default_rng(0).integers(0, 255, (96, 128, 3), dtype=np.uint8)
    a, b = model.detect(image)[0][:5], loaded.detect(image)[0][:5]
    assert len(a) == 5 and [d.label for d in a] == [d.label for d in b]
    assert np.allclose([d.box for d in a], [d.box for d in b], atol=0.5)  # float16 weights
    assert loaded.metadata == {"seed": 0}
    with pytest.raises(PgswarmError, match="not found"):
        BrickDetector.load(tmp_path / "missing.pt")


_COLOURS = np.array([[200, 30, 30], [230, 200, 30], [40, 160, 60], [235, 235, 235]])


def _rectangles(n: int, seed: int, h: int = 96, w: int = 128) -> DetectionSet:
    """Coloured rectangles on noisy grey: a stand-in with known boxes."""
    rng = np.random.default_rng(seed)
    images = np.zeros((n, h, w, 3), np.uint8)
    boxes, labels = [], []
    for i in range(n):
        images[i] = np.clip(rng.integers(60, 140, 3) + rng.normal(0, 12, (h, w, 3)), 0, 255)
        b, lab = [], []
        for _ in range(rng.integers(1, 4)):
            bw, bh = rng.integers(10, 40), rng.integers(8, 30)
            x0, y0 = rng.integers(0, w - bw), rng.integers(0, h - bh)
            c = rng.integers(0, 4)
            patch = _COLOURS[c] * rng.uniform(0.7, 1.0) + rng.normal(0, 8, (bh, bw, 3))
            images[i, y0 : y0 + bh, x0 : x0 + bw] = np.clip(patch, 0, 255)
            b.append([x0, y0, x0 + bw, y0 + bh])
            lab.append(c)
        boxes.append(np.array(b, np.float32))
        labels.append(np.array(lab))
    return DetectionSet(images, boxes, labels, {"generator": "rectangles", "seed": seed})


def test_dataset_round_trip(tmp_path: Path) -> None:
    data = _rectangles(5, 0)
    data.save(tmp_path / "d.npz")
    back = DetectionSet.load(tmp_path / "d.npz")
    assert np.array_equal(back.images, data.images) and back.meta == data.meta
    assert all(np.array_equal(a, b) for a, b in zip(back.boxes, data.boxes, strict=True))
    (tmp_path / "bad.npz").write_bytes(b"nope")
    with pytest.raises(PgswarmError, match=r"bad\.npz"):
        DetectionSet.load(tmp_path / "bad.npz")


def test_training_learns_to_find_rectangles() -> None:
    train_set, held_out = _rectangles(128, 0), _rectangles(48, 1)
    model, history = train_detector(
        train_set, DetectorConfig(width=8, anchor=24), TrainConfig(epochs=25, lr=5e-3, seed=0)
    )
    assert history[-1]["loss"] < 0.5 * history[0]["loss"]
    m, _ = mean_average_precision(model.detect(held_out.images), held_out.boxes, held_out.labels, 4)
    assert m > 0.5, m


def test_shipped_weights_find_bricks_in_fresh_twin_views() -> None:
    """The committed weights on views rendered now with a seed no training set used."""
    from pgswarm.perception.detector import SHIPPED_WEIGHTS
    from pgswarm.scenario import load_scenario
    from pgswarm.sim.labelled_views import render_labelled_views

    model = BrickDetector.load(SHIPPED_WEIGHTS)
    assert model.metadata["data"]["count"] >= 1000  # trained on a real set, not a test stub
    views = render_labelled_views(
        load_scenario("brick_layering").layout("physical"), 40, seed=424242
    )
    m, per_class = mean_average_precision(model.detect(views.images), views.boxes, views.labels, 4)
    assert m > 0.85, per_class
    # Any size, read-only arrays included: the detector pads to multiples of 16 itself. A view
    # cut to 301 x 227 px finds the boxes the full view finds inside the cut, clipped to it.
    import warnings

    full = views.images[:8]
    cut = full[:, :227, :301]
    cut.setflags(write=False)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # e.g. torch's "The given NumPy array is not writable"
        got = model.detect(cut)
    want = model.detect(np.ascontiguousarray(full))
    compared = 0
    for dets, ref in zip(got, want, strict=True):
        assert all(0 <= d.box[0] <= d.box[2] <= 301 for d in dets)
        assert all(0 <= d.box[1] <= d.box[3] <= 227 for d in dets)
        for r in (r for r in ref if r.box[2] < 290 and r.box[3] < 216):  # away from the cut
            same = [
                box_iou(np.array(d.box), np.array(r.box))[0, 0] for d in dets if d.label == r.label
            ]
            assert max(same, default=0.0) > 0.9, r
            compared += 1
    assert compared >= 8
