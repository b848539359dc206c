"""``pgswarm run SCENARIO``: run a scenario in a world to completion and write the result JSON.

Example: ``pgswarm run brick_layering --agents 32 --seed 1 --events remove-red@step2+200``.
"""

from __future__ import annotations

import argparse
import sys
import time

from pgswarm.errors import ConfigError

__all__ = ["register", "run_command"]

_EVENTS_HELP = "world events, comma-separated or repeated (forms below)"
_EPILOG = """\
events:
  remove-COLOUR@stepK[+D]  once step K of the initial plan is done in the world, take every
                           COLOUR brick out of the areas into the field; the external sensor
                           starts telling agents near it D ticks later (adaptability)
  remove-COLOUR@tickT[+D]  the same at tick T
  churn:P:LO-HI[:x2]       every P ticks add or remove a random agent, keeping the count in
                           LO..HI; with :x2 double or halve it (robustness)
  agents+N@tickT           add N agents (late joiners) at tick T
  agents-N@tickT           remove N random agents at tick T

examples:
  pgswarm run brick_layering --agents 32 --seed 1
  pgswarm run brick_layering --agents 32 --events remove-red@step2+200
  pgswarm run brick_layering --agents 32 --events churn:500:4-64:x2
  pgswarm run brick_layering --layout physical --agents 4 --png out/final.png
  pgswarm run brick_layering --world twin --png out/twin.png   (4 LoCoBots in MuJoCo)
  pgswarm run brick_layering --world twin --events remove-red@step2+100

Ticks are the world's: 0.2 s in the flat world, 0.05 s (the control period) in the twin.
"""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``run`` subcommand."""
    p = subparsers.add_parser(
        "run",
        help="run a scenario in the flat world or the MuJoCo twin to completion",
        description=(
            "Run a scenario with N agents until every agent is done (or --max-ticks), print a "
            "summary and write the result as JSON. Worlds: flat (the fast 2D world) and twin "
            "(LoCoBot PX100s in MuJoCo physics, the scenario's default layout)."
        ),
        epilog=_EPILOG,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("scenario", help="scenario name (scenarios/<name>) or folder")
    p.add_argument(
        "--world", default="flat", choices=("flat", "twin"), help="world backend (default flat)"
    )
    p.add_argument(
        "--perception",
        default="oracle",
        choices=("oracle", "camera", "truth"),
        help=(
            "twin only: oracle (default; ground truth plus the noise model fitted from the "
            "camera pipeline), camera (rendered RGB-D: AprilTag localisation, brick detector, "
            "~15x slower) or truth (noise-free ground truth, for debugging)"
        ),
    )
    p.add_argument("--agents", type=int, default=None, help="number of agents (layout default)")
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument(
        "--layout",
        default=None,
        help="layout of the scenario, e.g. large or physical (default: large when present)",
    )
    p.add_argument(
        "--bricks-per-area",
        type=int,
        default=None,
        help="area size K: K slots per area and K bricks per colour (default: the layout's)",
    )
    p.add_argument("--events", action="append", default=[], metavar="SPEC", help=_EVENTS_HELP)
    p.add_argument("--max-ticks", type=int, default=100_000, help="tick limit (default 100000)")
    p.add_argument("--radio-range", type=float, default=1.0, help="radio range [m] (default 1)")
    p.add_argument("--png", default=None, help="draw the final state to this PNG file")
    p.add_argument("--json", default=None, help="result file (default out/run_....json)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=run_command)


def run_command(args: argparse.Namespace) -> int:
    """Run, print the summary, write JSON (and PNG). Exit 0 when the run completed, else 3."""
    from pgswarm.exit_codes import OUTCOME_EXIT
    from pgswarm.runner import RunOptions, default_json_path, run

    if args.max_ticks < 1:
        raise ConfigError(f"must be >= 1, got {args.max_ticks}", key="--max-ticks")
    opts = RunOptions(
        scenario=args.scenario,
        world=args.world,
        layout=args.layout,
        agents=args.agents,
        seed=args.seed,
        bricks_per_area=args.bricks_per_area,
        events=tuple(args.events),
        max_ticks=args.max_ticks,
        radio_range=args.radio_range,
        perception=args.perception,
    )
    bar = None
    progress = None
    if not args.quiet and sys.stderr.isatty():
        from tqdm import tqdm

        bar = tqdm(total=opts.max_ticks, unit="tick", file=sys.stderr, leave=False)

        def progress(tick: int, deliveries: int, agents: int) -> None:
            assert bar is not None
            bar.n = tick
            bar.set_postfix(deliveries=deliveries, agents=agents, refresh=False)
            bar.refresh()

    start = time.perf_counter()
    try:
        result = run(opts, progress=progress)
    finally:
        if bar is not None:
            bar.close()
    wall = time.perf_counter() - start
    json_path = result.write(args.json or default_json_path(result))
    state = {
        "completed": "completed (world goal held)",
        "tick_limit": "NOT completed: tick limit reached",
        "goal_not_held": "NOT completed: agents done but the world does not hold the goal",
        "no_agents": "NOT completed: no agents left",
        "replan_storm": "NOT completed: replanning storm (no progress)",
        "interrupted": "interrupted",
    }[result.outcome]
    print(
        f"{result.scenario} [{result.layout}] world={result.world} fidelity={result.fidelity} "
        f"agents={result.agents_initial} seed={result.seed}: {state}"
    )
    print(f"  ticks to completion: {result.ticks} ({result.ticks * result.dt:.0f} s simulated)")
    by = ", ".join(
        f"{area} {colour} {n}"
        for area, cols in sorted(result.deliveries.items())
        for colour, n in sorted(cols.items())
    )
    print(f"  deliveries: {result.deliveries_total} ({by or 'none'})")
    print(f"  replans: {result.replans}; final epochs agree: {result.agreement['agreed']}")
    for ev in result.events:
        print("  event:", ", ".join(f"{k}={v}" for k, v in ev.items()))
    print(f"  wall time: {wall:.2f} s; result: {json_path}")
    if args.png is not None and result.world_state is not None:
        _draw(result.world_state, args.png)
        print(f"  picture: {args.png}")
    return OUTCOME_EXIT[result.outcome]


def _draw(world: object, path: str) -> None:
    """The final state as a PNG: the flat world's drawing, or the twin's overview camera."""
    from pgswarm.flat import FlatWorld

    if isinstance(world, FlatWorld):
        from pgswarm.flat.render import draw_world

        draw_world(world, path)
        return
    from pathlib import Path

    from PIL import Image

    from pgswarm.sim.render import Renderer

    scene = world.scene  # type: ignore[attr-defined]
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    with Renderer(scene.model, 960, 720) as renderer:
        Image.fromarray(renderer.rgb(scene.data, "overview")).save(out)
