"""Executive cost: where a flat-world run's time goes, and before/after ratios in one run.

Full Brick Layering runs (the `large` layout, 256 bricks) with 4..64 agents; each run is timed in
a fresh subprocess with the time split into world (``FlatWorld.step``), behaviours (their
``tick``), radio (``Radio.deliver``) and executive + runner (the rest). With ``--baseline DIR``
(a folder holding an older ``pgswarm`` package, e.g. made with
``git archive <rev> pgswarm | tar -x -C DIR``) every configuration is run with both codes,
interleaved, so the ratios compare the two under the same load on a shared machine.

    .venv/bin/python benchmarks/bench_executive.py [--agents 4 64] [--seeds 1] [--baseline DIR]

The columns: ticks, wall [s], exec [s] (executive + runner), and with a baseline the ratios
before/after of wall and of exec per tick (the two codes may need different tick counts).
Speed goals are never asserted here.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]


def child(agents: int, seed: int) -> dict[str, Any]:
    """One timed run in this process (called in a subprocess); the figures as a dict."""
    from pgswarm import runner
    from pgswarm.comms.radio import Radio
    from pgswarm.flat import FlatWorld

    acc = {"world": 0.0, "behaviour": 0.0, "radio": 0.0}
    clock = time.perf_counter

    def timed(cls: Any, name: str, key: str) -> None:
        inner = getattr(cls, name)

        def wrapper(self: Any, *args: Any, **kw: Any) -> Any:
            t0 = clock()
            try:
                return inner(self, *args, **kw)
            finally:
                acc[key] += clock() - t0

        setattr(cls, name, wrapper)

    timed(FlatWorld, "step", "world")
    timed(Radio, "deliver", "radio")
    timed(runner._Counted, "tick", "behaviour")
    start = clock()
    result = runner.run(
        runner.RunOptions("brick_layering", layout="large", agents=agents, seed=seed)
    )
    wall = clock() - start
    return {
        "agents": agents,
        "seed": seed,
        "ticks": result.ticks,
        "completed": result.completed,
        "world_goal": result.world_goal,
        "wall": wall,
        "exec": wall - sum(acc.values()),
        **acc,
    }


def _spawn(code_root: Path, agents: int, seed: int) -> dict[str, Any]:
    env = dict(os.environ, PYTHONPATH=str(code_root), OMP_NUM_THREADS="1")
    out = subprocess.run(
        [sys.executable, __file__, "--child", str(agents), str(seed)],
        env=env,
        capture_output=True,
        text=True,
        check=True,
        cwd=str(ROOT),
    )
    return dict(json.loads(out.stdout.strip().splitlines()[-1]))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--agents", type=int, nargs="*", default=[4, 8, 16, 32, 64])
    parser.add_argument("--seeds", type=int, default=1, help="runs per agent count")
    parser.add_argument("--baseline", type=Path, default=None, help="folder with old pgswarm/")
    parser.add_argument("--child", type=int, nargs=2, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child is not None:
        print(json.dumps(child(*args.child)))
        return 0
    codes = [("after", ROOT)]
    if args.baseline is not None:
        if not (args.baseline / "pgswarm").is_dir():
            parser.error(f"--baseline {args.baseline}: no pgswarm/ package inside")
        codes.insert(0, ("before", args.baseline.resolve()))
    cols = "".join(f" {c + '_' + k:>13}" for c, _ in codes for k in ("ticks", "wall_s", "exec_s"))
    ratio_cols = " wall_ratio exec_ratio" if len(codes) == 2 else ""
    print(f"{'agents':>6}{cols} {'split(after): world/behav/radio/exec s':>40}{ratio_cols}")
    ticks_after: dict[int, float] = {}
    for n in args.agents:
        rows: dict[str, list[dict[str, Any]]] = {c: [] for c, _ in codes}
        for seed in range(args.seeds):
            for name, root in codes:  # interleaved: both codes see the same load
                rows[name].append(_spawn(root, n, seed))
        line = f"{n:>6}"
        mean: dict[str, dict[str, float]] = {}
        for name, _ in codes:
            mean[name] = {
                k: statistics.mean(float(r[k]) for r in rows[name])
                for k in ("ticks", "wall", "exec", "world", "behaviour", "radio")
            }
            m = mean[name]
            line += f" {m['ticks']:>13.0f} {m['wall']:>13.2f} {m['exec']:>13.2f}"
        a = mean["after"]
        split = f"{a['world']:.2f}/{a['behaviour']:.2f}/{a['radio']:.2f}/{a['exec']:.2f}"
        line += f" {split:>40}"
        if len(codes) == 2:
            b = mean["before"]
            # exec per agent-tick, so that a change in ticks does not count as speed
            per = (b["exec"] / b["ticks"]) / (a["exec"] / a["ticks"])
            line += f" {b['wall'] / a['wall']:>10.2f} {per:>10.2f}"
        bad = [r for rs in rows.values() for r in rs if not (r["completed"] and r["world_goal"])]
        if bad:
            line += f"  ({len(bad)} run(s) not completed)"
        print(line, flush=True)
        ticks_after[n] = a["ticks"]
    if 4 in ticks_after and 64 in ticks_after:
        print(
            f"ticks(4)/ticks(64) = {ticks_after[4] / ticks_after[64]:.2f}   "
            f"(paper: 23537/3643 = {23537 / 3643:.2f})"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
