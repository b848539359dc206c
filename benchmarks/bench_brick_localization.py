"""Brick localisation in the twin: detection box + aligned depth -> world position, error by
camera range band (median, 90th percentile, max) and the miss rate.

Views of the Brick Layering physical arena with bricks at 0.35-1.6 m in front of the camera
(pgswarm.commands.perception.measure_bricks), scored with the twin's true camera pose so that
the error is that of box + depth alone. Boxes: ground truth from a segmentation render, and the
trained detector when its weights exist (the shipped file, or --detector PATH), matched to the
truth at IoU >= 0.5 with the right colour. Goal (issue #6, not asserted): <= 1.5 cm at 0.4-1.5 m.

    .venv/bin/python benchmarks/bench_brick_localization.py [--views 300] [--seed 0]
        [--detector PATH] [--resolution 320 240]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

from pgswarm.commands.perception import BrickRecord, measure_bricks

BANDS = ((0.4, 0.7), (0.7, 1.0), (1.0, 1.5), (1.5, 2.0))
SHIPPED = Path(__file__).resolve().parents[1] / "pgswarm/perception/detector/weights"


def table(rec: BrickRecord) -> None:
    """Print one table of a measurement."""
    print(
        f"boxes: {rec.boxes}; {len(rec.view)} visible bricks, false positives {rec.false_positives}"
    )
    print(
        f"{'range_m':>9} {'in_view':>7} {'found':>6} {'miss':>6} {'median_cm':>9} "
        f"{'p90_cm':>7} {'max_cm':>7} {'depth':>5}"
    )
    for low, high in BANDS:
        m = rec.in_view & (rec.range_m >= low) & (rec.range_m < high)
        hit = m & rec.detected
        e = 100 * rec.error_xy[hit]
        stats = (
            f"{np.median(e):9.2f} {np.percentile(e, 90):7.2f} {e.max():7.2f}"
            if e.size
            else f"{'-':>9} {'-':>7} {'-':>7}"
        )
        miss = 1 - hit.sum() / m.sum() if m.any() else float("nan")
        print(
            f"{low:4.1f}-{high:<4.1f} {int(m.sum()):7d} {int(hit.sum()):6d} {miss:6.3f} {stats} "
            f"{int((rec.source[hit] == 'depth').sum()):5d}"
        )
    m = rec.in_view & (rec.range_m >= 0.4) & (rec.range_m <= 1.5) & rec.detected
    e = 100 * rec.error_xy[m]
    if e.size:
        print(
            f"0.4-1.5 m: median {np.median(e):.2f} cm, p90 {np.percentile(e, 90):.2f} cm, "
            f"max {e.max():.2f} cm (goal <= 1.5 cm)"
        )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--views", type=int, default=300)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--detector", default=None, help="detector weights (.pt)")
    parser.add_argument("--resolution", type=int, nargs=2, default=[320, 240])
    args = parser.parse_args(argv)
    res = (args.resolution[0], args.resolution[1])
    start = time.perf_counter()
    table(measure_bricks(args.views, args.seed, res))
    print(f"({time.perf_counter() - start:.1f} s)\n")
    weights = Path(args.detector) if args.detector else SHIPPED / "brick_detector.pt"
    if not weights.is_file():
        print(f"no detector weights at {weights}: detector boxes not measured")
        return 0
    from pgswarm.perception.detector import BrickDetector

    detector = BrickDetector.load(weights)
    start = time.perf_counter()
    table(measure_bricks(args.views, args.seed, res, detector, detector_name=str(weights)))
    print(f"({time.perf_counter() - start:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
