"""``pgswarm view SCENARIO``: render the composed twin headless, from above and from robot r0.

Writes ``--png out.png`` (the overview camera) and ``out_r0.png`` next to it (robot r0's D435
colour camera, 640 x 480, tilted down by ``--tilt`` while the scene settles), and with
``--tag-map`` the arena's tag map as YAML.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from pgswarm.commands._common import (
    HelpFormatter,
    add_force,
    add_quiet,
    add_scenario,
    check_seed,
    exit_epilog,
)

__all__ = ["register", "run"]


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``view`` subcommand."""
    p = subparsers.add_parser(
        "view",
        help="render the MuJoCo twin of a scenario to PNG (overview and robot r0's camera)",
        description=(
            "Compose the scenario's arena with N robots and its bricks, step it briefly so that "
            "everything settles, and render the overview camera and robot r0's camera headless "
            "(MUJOCO_GL=egl)."
        ),
        epilog=exit_epilog(),
        formatter_class=HelpFormatter,
    )
    add_scenario(p)
    p.add_argument(
        "--agents",
        "--robots",
        dest="robots",
        type=int,
        default=None,
        help="robot count (default: the layout's)",
    )
    p.add_argument("--layout", default=None, help="layout name (default: the scenario's default)")
    p.add_argument("--seed", type=int, default=0, help="placement seed")
    p.add_argument(
        "--png",
        type=Path,
        default=Path("out.png"),
        metavar="PATH",
        help="overview image (robot r0's view goes next to it as <stem>_r0.png)",
    )
    p.add_argument("--width", type=int, default=960, help="overview width [px]")
    p.add_argument("--height", type=int, default=720, help="overview height [px]")
    p.add_argument("--settle", type=float, default=0.5, help="simulated seconds before rendering")
    p.add_argument(
        "--tilt",
        type=float,
        default=0.5,
        help="r0's camera tilt target while settling [rad], positive looks down",
    )
    p.add_argument(
        "--tag-map", type=Path, default=None, metavar="PATH", help="also write the tag map YAML"
    )
    add_force(p)
    add_quiet(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Build, settle, render; prints the written paths. Returns the exit code."""
    from pgswarm.results import IMAGE_SUFFIXES, check_output

    png = check_output(args.png, "--png", IMAGE_SUFFIXES, args.force)
    robot_png = png.with_name(f"{png.stem}_r0{png.suffix}")
    check_output(robot_png, "--png (robot r0's view)", IMAGE_SUFFIXES, args.force)
    if args.tag_map is not None:
        check_output(args.tag_map, "--tag-map", (".yaml", ".yml"), args.force)
    check_seed(args.seed)
    os.environ.setdefault("MUJOCO_GL", "egl")
    from PIL import Image

    from pgswarm.commands._twin_picture import twin_picture
    from pgswarm.errors import ConfigError
    from pgswarm.results import atomic_path
    from pgswarm.scenario import load_scenario
    from pgswarm.sim.render import Renderer
    from pgswarm.sim.scene import build_scene
    from pgswarm.sim.tags import write_tag_map

    if not (16 <= args.width <= 1280 and 16 <= args.height <= 960):
        raise ConfigError(
            f"--width/--height must be 16..1280 x 16..960, got {args.width} x {args.height}"
        )
    if args.settle < 0:
        raise ConfigError(f"--settle must be >= 0, got {args.settle}")
    scenario = load_scenario(args.scenario)
    layout = scenario.layout(args.layout)
    try:
        scene = build_scene(layout, robots=args.robots, seed=args.seed)
    except ConfigError as exc:
        if exc.path is not None:
            raise
        # Layout-level errors carry the dotted key; name the file they came from too.
        raise ConfigError(exc.detail, scenario.directory / "scenario.yaml") from exc
    if "r0" in scene.robots:
        scene.set_control("r0", "tilt", args.tilt)
    scene.step(round(args.settle / scene.dt))
    written = []
    with atomic_path(png) as tmp:
        title = f"{scenario.name} [{layout.name}], MuJoCo twin, seed {args.seed}"
        twin_picture(scene, tmp, title=title, width=args.width, height=args.height)
    written.append(png)
    if "r0" in scene.robots:
        with Renderer(scene.model, 640, 480) as renderer, atomic_path(robot_png) as tmp:
            Image.fromarray(renderer.rgb(scene.data, scene.robots["r0"].camera)).save(tmp)
        written.append(robot_png)
    if args.tag_map is not None:
        written.append(write_tag_map(layout, args.tag_map))
    print(
        f"{scenario.name}/{layout.name}: {len(scene.robots)} robots, {len(scene.bricks)} bricks, "
        f"seed {args.seed}"
    )
    for path in written:
        print(f"wrote {path}")
    return 0
