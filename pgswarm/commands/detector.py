"""``pgswarm detector dataset|train|eval``: make the brick detector from the twin's renders.

- ``dataset [SCENARIO] [--layout L] [--count N] [--seed S] [--size WxH] [--out DIR]`` renders
  labelled robot-camera views of a scenario's arena (SCENARIO: a shipped scenario's name, a
  folder or its scenario.yaml; default brick_layering; domain randomised; boxes from the
  simulator's segmentation) into ``DIR/dataset.npz`` (default out/dataset/).
- ``train --data DATA [--out DIR]`` trains the detector on CPU (one thread) or on a GPU when one
  is present, and writes ``DIR/brick_detector.pt`` (default out/) with the command, seed and
  data it came from; the shipped weights (``--out pgswarm/perception/detector/weights``) only
  with ``--force``.
- ``eval --data DATA [--weights PT] [--json PATH]`` reports mAP@0.5 per class on a held-out set
  and the inference rate.

DATA is a dataset's .npz file or the folder ``dataset`` wrote it into. Output files are checked
before any work (an existing file only with ``--force``).

Example::

    pgswarm detector dataset --count 3000 --seed 0 --out out/detector/train
    pgswarm detector dataset --count 400 --seed 1000 --out out/detector/heldout
    pgswarm detector train --data out/detector/train --out out/detector
    pgswarm detector eval --data out/detector/heldout --weights out/detector/brick_detector.pt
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
    add_scenario,
    check_out_dir,
    check_seed,
    exit_epilog,
    load_detector,
    scenario_of,
)
from pgswarm.perception.detector.shipped import SHIPPED_WEIGHTS

__all__ = [
    "DATASET_FILE",
    "DATASET_OUT",
    "DEFAULT_WEIGHTS",
    "TRAIN_OUT",
    "WEIGHTS_FILE",
    "register",
]

DEFAULT_WEIGHTS = SHIPPED_WEIGHTS
"""The shipped weights: what ``eval`` reads by default."""
DATASET_FILE = "dataset.npz"
"""The file ``dataset`` writes into its --out folder."""
DATASET_OUT = Path("out") / "dataset"
"""The folder ``dataset`` writes into by default."""
WEIGHTS_FILE = SHIPPED_WEIGHTS.name
"""The file ``train`` writes into its --out folder (the shipped weights' name)."""
TRAIN_OUT = Path("out")
"""The folder ``train`` writes into by default (the shipped weights' folder only with --force)."""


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
    common = {"epilog": exit_epilog(), "formatter_class": HelpFormatter}
    d = sub.add_parser(
        "dataset",
        help="render labelled views from the twin",
        description="Render labelled robot-camera views of a scenario's arena in the twin "
        f"(domain randomised) into DIR/{DATASET_FILE}.",
        **common,
    )
    add_scenario(d, optional="brick_layering", alias=True)
    d.add_argument("--layout", default=None, help="layout (default: the scenario's default)")
    d.add_argument("--count", type=int, default=2000, help="number of views")
    d.add_argument("--seed", type=int, default=0, help="randomisation seed")
    d.add_argument("--size", type=_size, default="320x240", metavar="WxH", help="image size [px]")
    d.add_argument(
        "--out",
        type=Path,
        default=DATASET_OUT,
        metavar="DIR",
        help=f"output folder: {DATASET_FILE} is written into it",
    )
    add_force(d)
    add_quiet(d)
    d.set_defaults(func=_dataset)

    t = sub.add_parser(
        "train",
        help="train the detector on a dataset",
        description=f"Train the brick detector on a dataset and write DIR/{WEIGHTS_FILE}.",
        **common,
    )
    t.add_argument("--data", type=Path, required=True, help=_DATA_HELP.format("training set"))
    t.add_argument("--epochs", type=int, default=30, help="epochs")
    t.add_argument("--batch", type=int, default=16, help="batch size")
    t.add_argument("--lr", type=float, default=3e-3, help="peak learning rate")
    t.add_argument("--width", type=int, default=16, help="network width")
    t.add_argument("--seed", type=int, default=0, help="seed")
    t.add_argument(
        "--out",
        type=Path,
        default=TRAIN_OUT,
        metavar="DIR",
        help=f"output folder: {WEIGHTS_FILE} is written into it (the shipped weights' folder "
        "only with --force)",
    )
    add_force(t)
    add_quiet(t)
    t.set_defaults(func=_train)

    e = sub.add_parser(
        "eval",
        help="mAP@0.5 per class on a held-out set",
        description="mAP@0.5 per class of detector weights on a held-out set, and the "
        "inference rate.",
        **common,
    )
    e.add_argument("--data", type=Path, required=True, help=_DATA_HELP.format("held-out set"))
    e.add_argument(
        "--weights", type=Path, default=DEFAULT_WEIGHTS, help="weights (default: the shipped ones)"
    )
    e.add_argument(
        "--json", type=Path, default=None, metavar="PATH", help="also write the figures as JSON"
    )
    add_force(e)
    add_quiet(e)
    e.set_defaults(func=_eval)


_DATA_HELP = "{} (a .npz from 'dataset', or the folder it wrote " + DATASET_FILE + " into)"


def _data_file(path: Path) -> Path:
    """A dataset given as its .npz file or as the folder ``dataset`` wrote it into."""
    return path / DATASET_FILE if path.is_dir() else path


def _dataset(args: argparse.Namespace) -> int:
    os.environ.setdefault("MUJOCO_GL", "egl")
    from tqdm import tqdm

    from pgswarm.errors import PgswarmError
    from pgswarm.perception.detector.dataset import DetectionSet
    from pgswarm.results import atomic_path
    from pgswarm.scenario import load_scenario
    from pgswarm.sim.labelled_views import render_labelled_views

    if not 0 < args.count <= 1_000_000:
        raise PgswarmError(f"--count must be 1..1000000, got {args.count}")
    check_seed(args.seed)
    out = check_out_dir(args.out, (DATASET_FILE,), args.force)[DATASET_FILE]
    scenario = load_scenario(scenario_of(args, "brick_layering") or "brick_layering")
    layout = scenario.layout(args.layout)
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
    views.meta["scenario"] = scenario.name
    with atomic_path(out) as tmp:
        DetectionSet(views.images, views.boxes, views.labels, views.meta).save(tmp)
    n_boxes = sum(len(b) for b in views.boxes)
    print(f"wrote {out}: {args.count} views, {n_boxes} boxes")
    return 0


def _train(args: argparse.Namespace) -> int:
    import torch
    from tqdm import tqdm

    from pgswarm.errors import InputError
    from pgswarm.perception.detector.dataset import DetectionSet
    from pgswarm.perception.detector.model import DetectorConfig
    from pgswarm.perception.detector.train import TrainConfig, train_detector
    from pgswarm.results import atomic_path

    check_seed(args.seed)
    target = Path(args.out) / WEIGHTS_FILE
    if target.resolve() == SHIPPED_WEIGHTS.resolve() and not args.force:
        raise InputError(
            "--out: this folder holds the shipped weights; pass --force to replace them", target
        )
    out = check_out_dir(args.out, (WEIGHTS_FILE,), args.force)[WEIGHTS_FILE]
    if not torch.cuda.is_available():
        torch.set_num_threads(1)
    data = DetectionSet.load(_data_file(args.data))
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
    print(f"wrote {out} after {seconds:.0f} s; final loss {history[-1]['loss']:.3f}")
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
    data_file = _data_file(args.data)
    data = DetectionSet.load(data_file)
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
        "data": str(data_file),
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
        meta["data"] = file_identity(data_file)
        write_json(out, {**result, "meta": meta})
    return 0
