"""``pgswarm detector dataset|train|eval``: make the brick detector from the twin's renders.

- ``dataset`` renders labelled robot-camera views of a scenario's arena (domain randomised;
  boxes from the simulator's segmentation) into an .npz file.
- ``train`` trains the detector on CPU (one thread) or on a GPU when one is present, and writes
  weights that record the command, seed and data they came from.
- ``eval`` reports mAP@0.5 per class on a held-out set and the inference rate.
"""

from __future__ import annotations

import argparse
import os
import shlex
import sys
import time
from pathlib import Path

from pgswarm.commands._common import (
    HelpFormatter,
    add_force,
    add_quiet,
    check_seed,
    exit_epilog,
    load_detector,
)
from pgswarm.perception.detector.shipped import SHIPPED_WEIGHTS

__all__ = ["DEFAULT_WEIGHTS", "TRAIN_OUT", "register"]

DEFAULT_WEIGHTS = SHIPPED_WEIGHTS
"""The shipped weights: what ``eval`` reads by default."""
TRAIN_OUT = Path("out") / "detector.pt"
"""Where ``train`` writes by default (the shipped weights only with --force)."""


def _size(text: str) -> tuple[int, int]:
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError as exc:
        raise argparse.ArgumentTypeError(
            f"expected WIDTHxHEIGHT such as 320x240, got {text!r}"
        ) from exc
    if w <= 0 or h <= 0 or w % 16 or h % 16:
        raise argparse.ArgumentTypeError(
            f"width and height must be positive multiples of 16, got {text!r}"
        )
    return w, h


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``detector`` subcommand and its actions."""
    p = subparsers.add_parser(
        "detector",
        help="make, train and evaluate the YOLO-style brick detector",
        description=__doc__,
        epilog=exit_epilog(),
        formatter_class=HelpFormatter,
    )
    sub = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    d = sub.add_parser("dataset", help="render labelled views from the twin")
    d.add_argument("--scenario", default="brick_layering", help="scenario (default brick_layering)")
    d.add_argument("--layout", default=None, help="layout (default: the scenario's default)")
    d.add_argument("--count", type=int, default=2000, help="number of views (default 2000)")
    d.add_argument("--seed", type=int, default=0, help="randomisation seed (default 0)")
    d.add_argument("--size", type=_size, default=(320, 240), help="WIDTHxHEIGHT (default 320x240)")
    d.add_argument("--out", type=Path, required=True, metavar="PATH", help="output .npz")
    add_force(d)
    add_quiet(d)
    d.set_defaults(func=_dataset)

    t = sub.add_parser("train", help="train the detector on a dataset")
    t.add_argument("--data", type=Path, required=True, help="training set (.npz from 'dataset')")
    t.add_argument("--epochs", type=int, default=30, help="epochs (default 30)")
    t.add_argument("--batch", type=int, default=16, help="batch size (default 16)")
    t.add_argument("--lr", type=float, default=3e-3, help="peak learning rate (default 3e-3)")
    t.add_argument("--width", type=int, default=16, help="network width (default 16)")
    t.add_argument("--seed", type=int, default=0, help="seed (default 0)")
    t.add_argument(
        "--out",
        type=Path,
        default=TRAIN_OUT,
        metavar="PATH",
        help=f"weights .pt (default {TRAIN_OUT}; the shipped weights only with --force)",
    )
    add_force(t)
    add_quiet(t)
    t.set_defaults(func=_train)

    e = sub.add_parser("eval", help="mAP@0.5 per class on a held-out set")
    e.add_argument("--data", type=Path, required=True, help="held-out set (.npz)")
    e.add_argument(
        "--weights", type=Path, default=DEFAULT_WEIGHTS, help="weights (default: shipped)"
    )
    e.add_argument(
        "--json", type=Path, default=None, metavar="PATH", help="also write the figures as JSON"
    )
    add_force(e)
    add_quiet(e)
    e.set_defaults(func=_eval)


def _dataset(args: argparse.Namespace) -> int:
    os.environ.setdefault("MUJOCO_GL", "egl")
    from tqdm import tqdm

    from pgswarm.errors import PgswarmError
    from pgswarm.perception.detector.dataset import DetectionSet
    from pgswarm.results import atomic_path, check_output
    from pgswarm.scenario import load_scenario
    from pgswarm.sim.labelled_views import render_labelled_views

    if not 0 < args.count <= 1_000_000:
        raise PgswarmError(f"--count must be 1..1000000, got {args.count}")
    check_seed(args.seed)
    out = check_output(args.out, "--out", (".npz",), args.force)
    layout = load_scenario(args.scenario).layout(args.layout)
    bar = tqdm(
        total=args.count,
        desc="rendering",
        unit="view",
        disable=args.quiet or not sys.stderr.isatty(),
    )

    def tick(_index: int) -> None:
        bar.update()

    width, height = args.size
    views = render_labelled_views(layout, args.count, args.seed, width, height, progress=tick)
    bar.close()
    views.meta["scenario"] = args.scenario
    with atomic_path(out) as tmp:
        DetectionSet(views.images, views.boxes, views.labels, views.meta).save(tmp)
    n_boxes = sum(len(b) for b in views.boxes)
    print(f"wrote {args.out}: {args.count} views, {n_boxes} boxes")
    return 0


def _train(args: argparse.Namespace) -> int:
    import torch
    from tqdm import tqdm

    from pgswarm.errors import InputError
    from pgswarm.perception.detector.dataset import DetectionSet
    from pgswarm.perception.detector.model import DetectorConfig
    from pgswarm.perception.detector.train import TrainConfig, train_detector
    from pgswarm.results import atomic_path, check_output

    check_seed(args.seed)
    if args.out.resolve() == SHIPPED_WEIGHTS.resolve() and not args.force:
        raise InputError(
            "--out: these are the shipped weights; pass --force to replace them", args.out
        )
    out = check_output(args.out, "--out", (".pt",), args.force)
    if not torch.cuda.is_available():
        torch.set_num_threads(1)
    data = DetectionSet.load(args.data)
    bar = tqdm(desc="training", unit="step", disable=args.quiet or not sys.stderr.isatty())
    started = time.perf_counter()

    interactive = sys.stderr.isatty()
    steps_per_epoch = max(1, -(-len(data) // args.batch))

    def progress(step: int, total: int, losses: dict[str, float]) -> None:
        bar.total = total
        bar.update(1)
        bar.set_postfix(loss=f"{losses['loss']:.3f}")
        if not interactive and not args.quiet and step % steps_per_epoch == 0:
            elapsed = time.perf_counter() - started
            print(
                f"epoch {step // steps_per_epoch}/{args.epochs}: loss {losses['loss']:.3f}, {elapsed:.0f} s",
                flush=True,
            )

    model, history = train_detector(
        data,
        DetectorConfig(width=args.width),
        TrainConfig(epochs=args.epochs, batch=args.batch, lr=args.lr, seed=args.seed),
        progress,
    )
    bar.close()
    seconds = time.perf_counter() - started
    with atomic_path(out) as tmp:
        model.save(
            tmp,
            {
                "command": "pgswarm detector train "
                + shlex.join(sys.argv[3:] if len(sys.argv) > 3 else []),
                "seed": args.seed,
                "data": data.meta,
                "epochs": args.epochs,
                "train_seconds": round(seconds, 1),
                "final_loss": round(history[-1]["loss"], 4),
                "device": "cpu",
            },
        )
    print(f"wrote {args.out} after {seconds:.0f} s; final loss {history[-1]['loss']:.3f}")
    return 0


def _eval(args: argparse.Namespace) -> int:
    import numpy as np
    import torch

    from pgswarm.perception.detector import CLASSES, mean_average_precision
    from pgswarm.perception.detector.dataset import DetectionSet
    from pgswarm.results import check_output, metadata, utc_now, write_json

    started_utc, start = utc_now(), time.perf_counter()
    out = None if args.json is None else check_output(args.json, "--json", None, args.force)
    torch.set_num_threads(1)
    model = load_detector(args.weights, "--weights")
    data = DetectionSet.load(args.data)
    detections = []
    started = time.perf_counter()
    for i in range(0, len(data), 16):
        detections += model.detect(data.images[i : i + 16])
    batch_rate = len(data) / (time.perf_counter() - started)
    started = time.perf_counter()
    n_single = min(50, len(data))
    for i in range(n_single):
        model.detect(data.images[i])
    single_rate = n_single / (time.perf_counter() - started)
    m, per_class = mean_average_precision(detections, data.boxes, data.labels, len(CLASSES))
    result = {
        "weights": str(args.weights),
        "data": str(args.data),
        "data_meta": data.meta,
        "images": len(data),
        "boxes": int(sum(len(b) for b in data.boxes)),
        "map50": m,
        "ap50": dict(zip(CLASSES, per_class, strict=True)),
        "frames_per_s_single": single_rate,
        "frames_per_s_batch16": batch_rate,
        "size": list(data.images.shape[2:0:-1]),
    }
    print(f"mAP@0.5 {m:.3f} over {len(data)} images ({result['boxes']} boxes)")
    for name, ap in zip(CLASSES, per_class, strict=True):
        print(f"  {name:<7} AP@0.5 {ap:.3f}" if not np.isnan(ap) else f"  {name:<7} (absent)")
    print(
        f"inference: {single_rate:.0f} frames/s one at a time, {batch_rate:.0f} in batches of 16 (one thread)"
    )
    if out is not None:
        from pgswarm.results import file_identity

        meta = metadata(started_utc, time.perf_counter() - start)
        meta["detector_weights"] = file_identity(args.weights)
        meta["data"] = file_identity(args.data)
        write_json(out, {**result, "meta": meta})
    return 0
