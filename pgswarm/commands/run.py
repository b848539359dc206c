"""``pgswarm run SCENARIO``: run a scenario in a world to its end and write the result JSON.

Example: ``pgswarm run brick_layering --agents 32 --seed 1 --events remove-red@step2+200``.

Output paths are checked before the run starts (``--json``, ``--png``: their folder can be
written, not a folder, a known extension, not an existing file unless ``--force``); the result
is written atomically with its ``meta`` (version, commit, command line, times, scenario hash,
noise model and detector) before anything is printed, so ``| head`` or Ctrl-C lose nothing.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from pgswarm.commands._common import (
    HelpFormatter,
    add_force,
    add_quiet,
    add_record_options,
    add_scenario,
    exit_epilog,
    quiet_stdout_on_broken_pipe,
)
from pgswarm.errors import ConfigError

__all__ = ["register", "run_command"]

_EVENTS_TOKEN = "@EVENTS_HELP@"
_EPILOG = f"""\
{_EVENTS_TOKEN}
examples:
  pgswarm run brick_layering --agents 32 --seed 1
  pgswarm run brick_layering --agents 32 --events remove-red@step2+200
  pgswarm run brick_layering --agents 32 --events churn:500:4-64:x2
  pgswarm run brick_layering --layout physical --agents 4 --png out/final.png
  pgswarm run brick_layering --world twin --png out/twin.png   (4 LoCoBots in MuJoCo)
  pgswarm run brick_layering --world twin --events remove-red@step2+100

{exit_epilog(outcomes=True)}
"""


class _RunHelp(HelpFormatter):
    """Fills in the events grammar (:data:`pgswarm.runner.EVENTS_HELP`, written once) only
    when the help is printed, so registering ``run`` does not import the runner."""

    def _format_text(self, text: str) -> str:
        if _EVENTS_TOKEN in text:
            from pgswarm.runner import EVENTS_HELP

            text = text.replace(_EVENTS_TOKEN, EVENTS_HELP)
        return super()._format_text(text)


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``run`` subcommand."""
    p = subparsers.add_parser(
        "run",
        help="run a scenario in the flat world or the MuJoCo twin to its end",
        description=(
            "Run a scenario with N agents until every agent is done (or --max-ticks), write "
            "the result as JSON and print a summary. Worlds: flat (the fast 2D world), twin "
            "(LoCoBot PX100s in MuJoCo physics, the scenario's default layout) and hardware (a "
            "fleet's robots over ROS 2 / DDS, real or `pgswarm twin serve`d, driven from this "
            "one process; see hardware/README.md)."
        ),
        epilog=_EPILOG,
        formatter_class=_RunHelp,
    )
    add_scenario(p)
    p.add_argument(
        "--world",
        default="flat",
        choices=("flat", "twin", "hardware"),
        help="world backend (hardware: the robots of --fleet over DDS)",
    )
    p.add_argument(
        "--fleet",
        default=None,
        metavar="FLEET",
        help="--world hardware: the fleet file (hardware/fleet.yaml; hardware/fleet_twin.yaml "
        "against `pgswarm twin serve`)",
    )
    p.add_argument(
        "--perception",
        default="oracle",
        choices=("oracle", "camera", "truth"),
        help=(
            "twin only: oracle (ground truth plus the noise model fitted from the camera "
            "pipeline), camera (rendered RGB-D: AprilTag localisation, brick detector, "
            "~15x slower) or truth (noise-free ground truth, for debugging)"
        ),
    )
    p.add_argument(
        "--agents", type=int, default=None, help="number of agents (default: the layout's)"
    )
    p.add_argument("--seed", type=int, default=0, help="random seed, 0..2**32-1")
    p.add_argument(
        "--layout",
        default=None,
        help="layout of the scenario, e.g. large or physical (default: large when present, "
        "else the scenario's default)",
    )
    p.add_argument(
        "--bricks-per-area",
        type=int,
        default=None,
        metavar="K",
        help="area size K: K slots per area and K bricks per colour (default: the layout's)",
    )
    p.add_argument(
        "--events",
        action="append",
        default=[],
        metavar="SPEC",
        help="world events, comma-separated or repeated (forms below)",
    )
    p.add_argument("--max-ticks", type=int, default=100_000, help="tick limit")
    p.add_argument("--radio-range", type=float, default=1.0, help="radio range [m]")
    p.add_argument("--png", default=None, metavar="PATH", help="draw the final state to this PNG")
    p.add_argument(
        "--json",
        default=None,
        metavar="PATH",
        help="result file (default: out/run_<scenario>_<layout>_<world>_n<agents>_s<seed>"
        "[_<events>]_<options hash>.json)",
    )
    _add_telemetry(p)
    add_force(p)
    add_quiet(p)
    p.set_defaults(func=run_command)


def _add_telemetry(p: argparse.ArgumentParser) -> None:
    """--record, --video, --live and their options (pgswarm.telemetry; docs/telemetry.md)."""
    g = p.add_argument_group("recording (MCAP with ROS 2 schemas, video, live Foxglove view)")
    g.add_argument("--record", default=None, metavar="PATH.mcap", help="record the run to MCAP")
    add_record_options(g)
    g.add_argument("--video", default=None, metavar="PATH.mp4", help="render the run to MP4")
    g.add_argument(
        "--video-rate",
        type=float,
        default=5.0,
        metavar="HZ",
        help="video frames per simulated second",
    )
    g.add_argument("--video-size", default="640x480", metavar="WxH", help="video frame size")
    g.add_argument(
        "--video-camera",
        default="overview",
        metavar="CAMERA",
        help="overview, or a twin robot id (its own camera)",
    )
    g.add_argument(
        "--live",
        action="store_true",
        help="serve the recording's channels on a Foxglove WebSocket while the run goes",
    )
    g.add_argument(
        "--live-port", type=int, default=8765, metavar="PORT", help="the live WebSocket's port"
    )
    g.add_argument(
        "--live-speed",
        type=float,
        default=1.0,
        metavar="X",
        help="with --live: simulated seconds per wall second (0: as fast as it runs)",
    )


_STATES = {
    "completed": "completed (world goal held)",
    "tick_limit": "NOT completed: tick limit reached",
    "goal_not_held": "NOT completed: agents done but the world does not hold the goal",
    "no_agents": "NOT completed: no agents left",
    "replan_storm": "NOT completed: replanning storm (no progress)",
    "interrupted": "interrupted",
}


def run_command(args: argparse.Namespace) -> int:
    """Check outputs, build, run, write JSON (and PNG), print the summary; the exit code is
    the outcome's (:data:`pgswarm.exit_codes.OUTCOME_EXIT`)."""
    import math

    from pgswarm.results import IMAGE_SUFFIXES, check_output, utc_now

    started_utc = utc_now()
    start = time.perf_counter()
    force = bool(getattr(args, "force", False))
    # Outputs first: a bad path fails now, not after the run.
    json_path = None if args.json is None else check_output(args.json, "--json", None, force)
    png_path = None if args.png is None else check_output(args.png, "--png", IMAGE_SUFFIXES, force)
    if json_path is not None and png_path is not None and json_path.resolve() == png_path.resolve():
        raise ConfigError("--json and --png name the same file")
    telemetry_request = _telemetry_request(args, force)
    if args.max_ticks < 1:
        raise ConfigError(f"must be >= 1, got {args.max_ticks}", key="--max-ticks")
    if not math.isfinite(args.radio_range) or args.radio_range < 0:
        raise ConfigError(
            f"must be a finite number >= 0 [m], got {args.radio_range}", key="--radio-range"
        )

    from pgswarm.exit_codes import OUTCOME_EXIT
    from pgswarm.runner import RunOptions, build, default_json_path, loop, summarise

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
        fleet=args.fleet,
    )
    if args.fleet is not None and args.world != "hardware":
        raise ConfigError("--fleet is for --world hardware", key="--fleet")
    if png_path is not None and args.world == "hardware":
        raise ConfigError(
            "draws the flat world or the twin; the hardware world has no picture", key="--png"
        )
    built = build(opts)
    telemetry = None
    if telemetry_request is not None:
        from pgswarm.telemetry.session import TelemetrySession

        telemetry = TelemetrySession(built, telemetry_request)
    if json_path is None:
        json_path = check_output(default_json_path(built), "--json (default)", None, force)
    bar = None
    progress = None
    if not args.quiet and sys.stderr.isatty():
        from tqdm import tqdm

        from pgswarm.runner import ProgressInfo

        start_info = ProgressInfo.of(built, 0)
        bar = tqdm(
            total=start_info.bricks_goal,
            initial=start_info.bricks_laid,
            unit="brick",
            desc="bricks laid",
            file=sys.stderr,
            leave=False,
        )

        def progress(info: ProgressInfo) -> None:
            """Bricks laid toward the goal; plan step, agents and tick in the postfix."""
            assert bar is not None
            bar.n = info.bricks_laid
            step = f"{info.step}/{info.steps}" if info.steps else "-"
            bar.set_postfix_str(
                f"step {step}, {info.agents} agents, tick {info.tick}/{info.max_ticks}",
                refresh=False,
            )
            bar.refresh()

    try:
        outcome, ticks = loop(built, progress)
        result = summarise(built, outcome, ticks)
    except BaseException as exc:
        if telemetry is not None:
            telemetry.abort(type(exc).__name__)
        raise
    finally:
        if bar is not None:
            bar.close()
    if telemetry is not None:
        telemetry.close(outcome, ticks, deliveries=result.deliveries_total)
    wall = time.perf_counter() - start
    # Results before words: the files exist even if stdout's reader has gone.
    data = result.to_dict()
    data["meta"] = _meta(built, started_utc, wall)
    from pgswarm.results import write_json

    write_json(json_path, data)
    if png_path is not None and result.world_state is not None:
        _draw(
            result.world_state,
            png_path,
            f"{result.scenario} [{result.layout}], {result.world} world: {result.outcome}",
        )
    code = OUTCOME_EXIT[result.outcome]
    if result.outcome == "interrupted":
        print(
            f"pgswarm run: interrupted at tick {result.ticks}; partial result: {json_path}",
            file=sys.stderr,
        )
        return code
    with quiet_stdout_on_broken_pipe():
        print(
            f"{result.scenario} [{result.layout}] world={result.world} "
            f"fidelity={result.fidelity} agents={result.agents_initial} seed={result.seed}: "
            f"{_STATES[result.outcome]}"
        )
        label = "ticks to completion" if result.completed else "ticks run"
        print(f"  {label}: {result.ticks} ({result.ticks * result.dt:.0f} s simulated)")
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
        if png_path is not None and result.world_state is not None:
            print(f"  picture: {png_path}")
        for line in [] if telemetry is None else telemetry.lines():
            print(f"  {line}")
        sys.stdout.flush()
    return code


def _telemetry_request(args: argparse.Namespace, force: bool) -> Any:
    """The --record/--video/--live request (None when none is given), outputs checked."""
    import math

    from pgswarm.results import check_output

    record = getattr(args, "record", None)
    video = getattr(args, "video", None)
    if record is None and video is None and not getattr(args, "live", False):
        return None
    from pgswarm.telemetry.recorder import RecordOptions
    from pgswarm.telemetry.session import TelemetryRequest, parse_size

    options = RecordOptions(
        image_rate=args.image_rate,
        image_format=args.record_images,
        depth=not args.no_record_depth,
        state_rate=args.state_rate,
    )
    options.check()
    if not 0 <= args.live_port <= 65535:
        raise ConfigError(f"must be a port in 0..65535, got {args.live_port}", key="--live-port")
    if not (math.isfinite(args.live_speed) and args.live_speed >= 0):
        raise ConfigError(f"must be >= 0, got {args.live_speed}", key="--live-speed")
    return TelemetryRequest(
        record=None if record is None else check_output(record, "--record", (".mcap",), force),
        live=bool(args.live),
        live_port=args.live_port,
        live_speed=args.live_speed,
        video=None if video is None else check_output(video, "--video", (".mp4",), force),
        options=options,
        video_rate=args.video_rate,
        video_size=parse_size(args.video_size),
        video_camera=args.video_camera,
    )


def _meta(built: Any, started_utc: Any, wall: float) -> dict[str, Any]:
    """The result's ``meta``: provenance plus the noise model / detector a twin run used."""
    from pgswarm.results import file_identity, metadata

    extra: dict[str, Any] = {}
    if built.opts.world in ("twin", "hardware"):
        if built.opts.perception == "oracle":
            from pgswarm.perception.oracle import NOISE_MODEL_PATH

            extra["noise_model"] = file_identity(NOISE_MODEL_PATH)
        if built.opts.perception == "camera":
            from pgswarm.perception.detector.shipped import SHIPPED_WEIGHTS

            extra["detector_weights"] = file_identity(SHIPPED_WEIGHTS)
    return metadata(started_utc, wall, built.scenario.directory, **extra)


def _draw(world: object, path: Path, title: str | None = None) -> None:
    """The final state as a PNG (written atomically) with ``title`` in its header: the flat
    world's drawing, or the twin's overview camera with labels and row close-ups."""
    from pgswarm.results import atomic_path

    with atomic_path(path) as tmp:
        from pgswarm.flat import FlatWorld

        if isinstance(world, FlatWorld):
            from pgswarm.flat.render import draw_world

            draw_world(world, tmp, title=title)
            return
        from pgswarm.commands._twin_picture import twin_picture

        twin_picture(world.scene, tmp, title=title)  # type: ignore[attr-defined]
