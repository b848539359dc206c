"""What recording a run costs: wall time with and without ``--record``, and file size.

Run: ``MUJOCO_GL=egl .venv/bin/python benchmarks/bench_record.py [--twin-ticks 300]
[--flat-ticks 600] [--repeats 3] [--skip-twin | --skip-flat]``. Cases, each run in this
process with the same options and seed, plain and recorded taking turns (round-robin, so load on a shared machine hits them
alike; the fastest of the repeats is reported):

- twin: 4 LoCoBots, oracle perception, recorded with camera images at 2 Hz JPEG (goal: at
  most 15 % extra wall time), and without images (to tell rendering from recording);
- flat: 64 agents, the large layout, recorded with the flat world's default rates (goal: at
  most 25 %).

Wall time covers the run's loop and the recording (set-up and teardown excluded: the world's
build, the renderer's first frame). File size is reported per simulated minute. The goals are
printed next to the figures, never asserted.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

GOALS = {"twin": 0.15, "flat": 0.25}


def run_once(world: str, agents: int, ticks: int, record: dict | None, path: Path) -> float:
    """Wall time [s] of the loop of one run (recording it when ``record`` is given)."""
    from pgswarm.runner import RunOptions, build, loop, summarise
    from pgswarm.telemetry.recorder import Recorder, RecordOptions

    built = build(RunOptions("brick_layering", world=world, agents=agents, seed=0,
                             max_ticks=ticks))  # fmt: skip
    recorder = None
    if record is not None:
        recorder = Recorder(built, path, RecordOptions(**record))
        built.hooks.append(recorder)
    t0 = time.perf_counter()
    outcome, n = loop(built)
    summarise(built, outcome, n)
    if recorder is not None:
        recorder.close(outcome, n)
    wall = time.perf_counter() - t0
    for robot in getattr(built.world, "robots", {}).values():
        robot.close()  # the cameras' GL contexts
    return wall


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--twin-ticks", type=int, default=300, help="twin ticks (50 ms each)")
    ap.add_argument("--flat-ticks", type=int, default=600, help="flat ticks (0.2 s each)")
    ap.add_argument("--repeats", type=int, default=3, help="runs per case (fastest reported)")
    ap.add_argument("--skip-twin", action="store_true", help="only the flat world")
    ap.add_argument("--skip-flat", action="store_true", help="only the twin")
    args = ap.parse_args()
    os.environ.setdefault("MUJOCO_GL", "egl")
    cases = []
    if not args.skip_twin:
        cases += [
            ("twin", 4, args.twin_ticks, 0.05, "images 2 Hz JPEG",
             {"image_rate": 2.0, "image_format": "jpeg"}),
            ("twin", 4, args.twin_ticks, 0.05, "no images", {"image_format": "none"}),
        ]  # fmt: skip
    if not args.skip_flat:
        cases.append(("flat", 64, args.flat_ticks, 0.2, "default rates", {}))
    with tempfile.TemporaryDirectory() as tmp:
        print(f"{'world':<5} {'agents':>6} {'ticks':>6} {'recorded':<17} {'plain s':>8} "
              f"{'rec s':>8} {'extra':>7} {'goal':>5}  {'MB/sim min':>10}")  # fmt: skip
        for world, agents, ticks, dt, label, record in cases:
            path = Path(tmp) / f"{world}.mcap"
            run_once(world, agents, min(ticks, 20), record, path)  # warm-up: imports, caches
            plain, rec = [], []
            for _ in range(args.repeats):
                plain.append(run_once(world, agents, ticks, None, path))
                rec.append(run_once(world, agents, ticks, record, path))
            extra = min(rec) / min(plain) - 1
            size = path.stat().st_size / 1e6 / (ticks * dt / 60)
            ok = "ok" if extra <= GOALS[world] else "OVER"
            print(f"{world:<5} {agents:>6} {ticks:>6} {label:<17} {min(plain):>8.2f} "
                  f"{min(rec):>8.2f} {extra:>+7.1%} {GOALS[world]:>5.0%}  {size:>10.2f} {ok}")  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
