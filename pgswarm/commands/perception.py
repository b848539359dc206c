"""``pgswarm perception``: measure the camera perception in the twin and fit the oracle's noise.

Subcommands:

- ``pgswarm perception fit-noise [--seconds S] [--seed S] [--views N] [--detector PT]
  [--resolution W H] [--out DIR] [--force] [--quiet]``: drive a robot around the Brick Layering
  physical arena for S simulated seconds with the camera pipeline at 5 Hz
  (:func:`measure_localization`), render N views of bricks at 0.4-1.5 m
  (:func:`measure_bricks`), fit :class:`~pgswarm.perception.oracle.NoiseModel` and write it
  with its provenance to ``DIR/noise_model.yaml`` (default ``out/``; the shipped model, with
  ``--out pgswarm/perception``, or any existing file only with ``--force``).
- ``pgswarm perception show [PATH]``: print a noise model file (default: the shipped one).

This module is wiring (like a runner): it builds the twin and feeds its frames through the same
:class:`~pgswarm.perception.pipeline.PerceptionPipeline` a real robot runs. Ground truth is used
only to score the estimates and to steer the scripted route.
"""

from __future__ import annotations

import argparse
import contextlib
import datetime
import math
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pgswarm.commands._common import (
    HelpFormatter,
    add_force,
    add_quiet,
    check_out_dir,
    check_seed,
    exit_epilog,
)
from pgswarm.core.geometry import compose, wrap
from pgswarm.facts import BRICK_REST_Z
from pgswarm.perception.detector.shipped import SHIPPED_WEIGHTS

__all__ = [
    "BrickRecord",
    "LocalizationRecord",
    "measure_bricks",
    "measure_localization",
    "register",
]

NOISE_MODEL_FILE = "noise_model.yaml"
"""The file fit-noise writes into its --out folder."""
DEFAULT_OUT = Path("out")
"""The folder fit-noise writes into by default."""
DEFAULT_OUTPUT = DEFAULT_OUT / NOISE_MODEL_FILE
"""Where fit-noise writes by default (never over the shipped model unless told to)."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add the ``perception`` subcommand and its own subcommands."""
    p = subparsers.add_parser(
        "perception",
        help="measure camera perception in the twin; fit the oracle perception's noise model",
        description=(
            "Measure the camera perception pipeline in the MuJoCo twin (localisation on a "
            "driven route, brick positions from boxes + depth) and fit the noise model that "
            "the oracle perception option uses."
        ),
        epilog=exit_epilog(),
        formatter_class=HelpFormatter,
    )
    sub = p.add_subparsers(dest="perception_command", metavar="SUBCOMMAND")
    fit = sub.add_parser(
        "fit-noise",
        help="measure the camera pipeline in the twin and write the oracle's noise model",
        description=(
            "Drive a robot around the Brick Layering physical arena with the camera pipeline, "
            "render brick views, fit the oracle's noise model and write it to "
            f"DIR/{NOISE_MODEL_FILE}."
        ),
        epilog=exit_epilog(),
        formatter_class=HelpFormatter,
    )
    fit.add_argument("--seconds", type=float, default=120.0, help="simulated drive [s]")
    fit.add_argument("--seed", type=int, default=0, help="seed of the route and brick views")
    fit.add_argument("--views", type=int, default=200, help="rendered brick views")
    fit.add_argument(
        "--detector",
        default="auto",
        help=(
            "brick detector weights (.pt) whose boxes are measured; 'none': ground-truth boxes "
            "from segmentation; 'auto' (default): the shipped weights if present, else 'none'"
        ),
    )
    fit.add_argument(
        "--resolution",
        type=int,
        nargs=2,
        default=(320, 240),
        metavar=("W", "H"),
        help="camera image size [px]",
    )
    fit.add_argument(
        "--out",
        type=Path,
        default=DEFAULT_OUT,
        metavar="DIR",
        help=f"output folder: {NOISE_MODEL_FILE} is written into it (pgswarm/perception, the "
        "shipped model's, only with --force)",
    )
    add_force(fit)
    add_quiet(fit)
    fit.set_defaults(func=_fit_noise)
    show = sub.add_parser(
        "show",
        help="print a noise model file",
        description="Print a noise model file and the command that made it.",
        epilog=exit_epilog(),
        formatter_class=HelpFormatter,
    )
    show.add_argument("path", nargs="?", default=None, help="file (default: the shipped one)")
    add_quiet(show)
    show.set_defaults(func=_show)
    p.set_defaults(func=lambda args: _usage(p))


def _usage(parser: argparse.ArgumentParser) -> int:
    parser.print_help()
    return 1


# Localisation on a driven route ------------------------------------------------------------


@dataclass
class LocalizationRecord:
    """Per camera frame (5 Hz) of a drive: t [s] (N,); truth, estimate, odometry (N, 3) x, y
    [m], yaw [rad] (odometry mapped into the world through the start pose); fix (N, 3), NaN
    without a fix; accepted (N,) bool; tags (N,) count of known tags seen; fix_range (N,) [m]
    to the nearest tag used (NaN without a fix)."""

    t: np.ndarray
    truth: np.ndarray
    estimate: np.ndarray
    odometry: np.ndarray
    fix: np.ndarray
    accepted: np.ndarray
    tags: np.ndarray
    fix_range: np.ndarray
    meta: dict[str, Any] = field(default_factory=dict)

    def errors(self, which: str = "estimate") -> tuple[np.ndarray, np.ndarray]:
        """Position error (N,) [m] and signed heading error (N,) [rad] of ``estimate``,
        ``odometry`` or ``fix`` against the truth."""
        est = getattr(self, which)
        pos = np.linalg.norm(est[:, :2] - self.truth[:, :2], axis=1)
        yaw = (est[:, 2] - self.truth[:, 2] + np.pi) % (2 * np.pi) - np.pi
        return pos, yaw


def _waypoint(rng: np.random.Generator, half: np.ndarray, margin: float) -> np.ndarray:
    return rng.uniform(-(half - margin), half - margin)


def drive_route(
    robot: Any, target: np.ndarray, rng: np.random.Generator, half: np.ndarray
) -> np.ndarray:
    """One control tick of the localisation route: drive toward ``target`` (x, y) [m] by the
    true pose (the route is the benchmark's, not the robot's decision), a new random waypoint
    0.4 m inside the walls (``half``: the arena's half size [m]) once within 0.15 m of it.
    Returns the target now."""
    pose = robot.oracle_pose()
    offset = target - pose[:2]
    if np.linalg.norm(offset) < 0.15:
        target = _waypoint(rng, half, 0.4)
        offset = target - pose[:2]
    bearing = wrap(math.atan2(offset[1], offset[0]) - pose[2])
    w = float(np.clip(2.0 * bearing, -1.2, 1.2))
    robot.set_base_twist(0.25 * max(0.0, math.cos(bearing)) ** 2, w)
    return target


def _look_at_tag(estimate: np.ndarray, tags: np.ndarray, t: float) -> tuple[float, float]:
    """Pan/tilt [rad] that look at the nearest wall tag within the pan range, as seen from the
    robot's *estimated* pose (what a real robot can do: it knows the tag map and its estimate);
    a slow pan sweep when no tag is within reach (2.2 m, +-1.4 rad)."""
    best: tuple[float, float] | None = None
    for centre in tags:
        dx, dy = centre[0] - estimate[0], centre[1] - estimate[1]
        dist = math.hypot(dx, dy)
        bearing = wrap(math.atan2(dy, dx) - estimate[2])
        if dist < 2.2 and abs(bearing) < 1.4 and (best is None or dist < best[0]):
            best = (dist, bearing)
    if best is None:
        return 0.8 * math.sin(2 * math.pi * t / 6.0), 0.25
    # Tilt down toward the tag centre (0.15 m high) from the camera (~0.49 m high).
    return best[1], float(np.clip(math.atan2(0.34, best[0]), 0.1, 0.6))


def measure_localization(
    seconds: float = 120.0,
    seed: int = 0,
    resolution: tuple[int, int] = (320, 240),
    camera_rate: float = 5.0,
    control_dt: float = 0.02,
    progress: Callable[[float], None] | None = None,
) -> LocalizationRecord:
    """Drive robot r0 around the Brick Layering physical arena for ``seconds`` of simulated time.

    The route wanders between random waypoints (seeded) at up to 0.25 m/s, steered on the true
    pose (the harness, not the robot, knows it). The camera tower alternates like a collecting
    robot's: 3 s looking out (tilt 0.25 rad, pan sweeping +-0.6 rad) to see the wall tags, then
    2 s looking down at the floor (tilt 0.75 rad). The pipeline runs every control tick
    (odometry) and processes each new camera frame (camera_rate [Hz], resolution (W, H) [px]).
    """
    from pgswarm.perception.pipeline import PerceptionPipeline
    from pgswarm.perception.tag_map import TagMap
    from pgswarm.scenario import load_scenario
    from pgswarm.sim.scene import SceneOptions, build_scene
    from pgswarm.sim.twin_robot import TwinRobot, step_robots

    layout = load_scenario("brick_layering").layout("physical")
    scene = build_scene(layout, robots=1, bricks={}, seed=seed, options=SceneOptions(sleep=False))
    robot = TwinRobot(scene, "r0", camera_resolution=resolution, camera_rate=camera_rate)
    rng = np.random.default_rng(seed)
    start = robot.oracle_pose()
    pipeline = PerceptionPipeline(
        TagMap.from_layout(layout), start, initial_std=np.array([0.01, 0.01, 0.02])
    )
    tag_centres = np.array([tag.position for tag in layout.tags], dtype=float)
    half = np.array(layout.arena) / 2
    target = _waypoint(rng, half, 0.4)
    start_pose = (float(start[0]), float(start[1]), float(start[2]))
    rows: dict[str, list[Any]] = {k: [] for k in ("t", "truth", "est", "odom", "fix", "acc")}
    rows.update(tags=[], rng=[])
    steps = round(seconds / control_dt)
    try:
        for i in range(steps):
            t = i * control_dt
            target = drive_route(robot, target, rng, half)
            if t % 5.0 < 3.0:
                robot.set_pan_tilt(*_look_at_tag(pipeline.pose, tag_centres, t))
            else:
                robot.set_pan_tilt(0.0, 0.75)
            step_robots(scene, [robot], control_dt)
            frame = robot.camera()
            tick = pipeline.tick(robot.odometry(), frame)
            if not tick.new_frame:
                continue
            truth = robot.oracle_pose()
            ox, oy, oyaw = robot.odometry().pose
            odom = np.array(compose(start_pose, (ox, oy, oyaw)))
            rows["t"].append(scene.time)
            rows["truth"].append(truth)
            rows["est"].append(tick.pose)
            rows["odom"].append(odom)
            rows["fix"].append(np.full(3, np.nan) if tick.fix is None else tick.fix)
            rows["acc"].append(tick.fix_accepted)
            rows["tags"].append(len(tick.tags))
            if tick.fix is None:
                rows["rng"].append(math.nan)
            else:
                centres = np.array([pipeline.tag_map.corners[k].mean(axis=0) for k in tick.tags])
                rows["rng"].append(
                    float(np.min(np.linalg.norm(centres[:, :2] - truth[:2], axis=1)))
                )
            if progress is not None:
                progress(scene.time)
    finally:
        robot.close()
    return LocalizationRecord(
        t=np.array(rows["t"]),
        truth=np.array(rows["truth"]).reshape(-1, 3),
        estimate=np.array(rows["est"]).reshape(-1, 3),
        odometry=np.array(rows["odom"]).reshape(-1, 3),
        fix=np.array(rows["fix"]).reshape(-1, 3),
        accepted=np.array(rows["acc"], dtype=bool),
        tags=np.array(rows["tags"], dtype=int),
        fix_range=np.array(rows["rng"], dtype=float),
        meta={
            "layout": "brick_layering/physical",
            "seconds": seconds,
            "seed": seed,
            "resolution": list(resolution),
            "camera_rate_hz": camera_rate,
            "filter": {"accepted": pipeline.filter.accepted, "rejected": pipeline.filter.rejected},
        },
    )


# Brick positions from boxes and depth -------------------------------------------------------


@dataclass
class BrickRecord:
    """One row per brick visible in a view (at least ``min_pixels`` in the segmentation):
    view (N,) int; color (N,) str; range_m (N,) camera-to-brick-centre distance [m];
    detected (N,) bool (a box was found for it: always for ground-truth boxes, IoU >= 0.5 with
    the same colour for a detector); error_xy (N,) horizontal position error [m] (NaN when
    missed); error_3d (N,) [m]; source (N,) 'floor'/'depth'/'' (missed or no fix);
    in_view (N,) bool: the brick's centre projects into the image; false_positives: detector
    boxes matching no visible brick; boxes: 'segmentation' or the detector file."""

    view: np.ndarray
    color: np.ndarray
    range_m: np.ndarray
    detected: np.ndarray
    error_xy: np.ndarray
    error_3d: np.ndarray
    source: np.ndarray
    in_view: np.ndarray
    false_positives: int
    boxes: str
    meta: dict[str, Any] = field(default_factory=dict)


def measure_bricks(
    views: int = 150,
    seed: int = 0,
    resolution: tuple[int, int] = (320, 240),
    detector: Any | None = None,
    detector_name: str = "",
    bricks_per_colour: int = 2,
    min_pixels: int = 12,
    progress: Callable[[int], None] | None = None,
) -> BrickRecord:
    """Brick localisation error in rendered twin views of the Brick Layering physical arena.

    Each view poses robot r0 (random place, yaw, pan +-0.3 rad, tilt 0.45-0.9 rad) and scatters
    the bricks (random yaw, >= 8 cm apart) at 0.35-1.6 m in front of the camera; the scene is
    posed kinematically (no physics). Boxes are the ground-truth boxes of each brick's visible
    pixels from a segmentation render, or a detector's (``detector.detect``). The camera pose
    is the twin's true camera pose, so the error is that of box + depth -> world alone
    (:func:`~pgswarm.perception.brick_localization.brick_position`).
    """
    from pgswarm.perception.detector.boxes import Detection, box_iou
    from pgswarm.perception.pipeline import PerceptionPipeline
    from pgswarm.perception.tag_map import TagMap
    from pgswarm.robot import CameraFrame
    from pgswarm.scenario import BRICK_COLORS, load_scenario
    from pgswarm.sim.labelled_views import brick_boxes
    from pgswarm.sim.render import Renderer, camera_matrix
    from pgswarm.sim.scene import SceneOptions, build_scene

    layout = load_scenario("brick_layering").layout("physical")
    counts = dict.fromkeys(BRICK_COLORS, bricks_per_colour)
    scene = build_scene(
        layout, robots=1, bricks=counts, seed=seed, options=SceneOptions(sleep=False)
    )
    model, data = scene.model, scene.data
    r0 = scene.robot("r0")
    names = list(scene.bricks)
    brick_of_geom = np.full(model.ngeom, -1, dtype=int)
    for k, name in enumerate(names):
        brick_of_geom[model.geom_bodyid == scene.bricks[name].body] = k
    colours = [scene.bricks[n].color for n in names]
    width, height = resolution
    renderer = Renderer(model, width, height)
    k_mat = camera_matrix(model, r0.camera, width, height)
    pipeline = PerceptionPipeline(TagMap.from_layout(layout), np.zeros(3))
    rng = np.random.default_rng(seed)
    half = np.array(layout.arena) / 2
    rows: dict[str, list[Any]] = {
        k: [] for k in ("view", "color", "range", "det", "exy", "e3d", "src", "inview")
    }
    false_positives = 0
    try:
        for v in range(views):
            scene.reset()
            pose = np.array([*rng.uniform(-(half - 0.3), half - 0.3), rng.uniform(-np.pi, np.pi)])
            data.qpos[r0.free_qpos : r0.free_qpos + 2] = pose[:2]
            data.qpos[r0.free_qpos + 3 : r0.free_qpos + 7] = [
                math.cos(pose[2] / 2),
                0.0,
                0.0,
                math.sin(pose[2] / 2),
            ]
            pan, tilt = rng.uniform(-0.3, 0.3), rng.uniform(0.45, 0.9)
            data.qpos[r0.joints["pan"]] = pan
            data.qpos[r0.joints["tilt"]] = tilt
            heading = pose[2] + pan
            placed: list[np.ndarray] = []
            for name in names:
                xy = np.array([50.0 + len(placed), 50.0])
                for _ in range(30):
                    dist = rng.uniform(0.35, 1.6)
                    ang = heading + rng.uniform(-0.4, 0.4)
                    cand = pose[:2] + dist * np.array([math.cos(ang), math.sin(ang)])
                    inside = bool(np.all(np.abs(cand) < half - 0.05))
                    if inside and all(np.linalg.norm(cand - p) > 0.08 for p in placed):
                        xy = cand
                        placed.append(cand)
                        break
                yaw = rng.uniform(-np.pi, np.pi)
                scene.set_free_pose(name, float(xy[0]), float(xy[1]), yaw, z=BRICK_REST_Z)
            data.qvel[:] = 0.0
            scene.set_state(scene.state())  # forward kinematics of the posed scene
            rgb = renderer.rgb(data, r0.camera)
            depth = renderer.depth(data, r0.camera)
            truth_boxes = brick_boxes(
                renderer.segmentation(data, r0.camera), brick_of_geom, min_pixels
            )
            r_wc = data.cam_xmat[r0.camera].reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
            p_wc = data.cam_xpos[r0.camera].copy()
            frame = CameraFrame(rgb, depth, k_mat, float(v), float(pan), float(tilt))
            order = sorted(truth_boxes)
            if detector is None:
                assigned = {
                    k: Detection(truth_boxes[k], BRICK_COLORS.index(colours[k]), 1.0) for k in order
                }
            else:
                found = [d for d in detector.detect(rgb[None])[0] if d.score >= 0.5]
                assigned = {}
                if found and order:
                    iou = box_iou(
                        np.array([truth_boxes[k] for k in order]), np.array([d.box for d in found])
                    )
                    used: set[int] = set()
                    for i, k in enumerate(order):
                        for j in np.argsort(-iou[i]):
                            j = int(j)
                            ok = iou[i, j] >= 0.5 and found[j].label == BRICK_COLORS.index(
                                colours[k]
                            )
                            if ok and j not in used:
                                assigned[k] = found[j]
                                used.add(j)
                                break
                    false_positives += len(found) - len(used)
                else:
                    false_positives += len(found)
            for k in order:
                centre = data.xpos[scene.bricks[names[k]].body].copy()
                rows["view"].append(v)
                rows["color"].append(colours[k])
                rows["range"].append(float(np.linalg.norm(centre - p_wc)))
                local = r_wc.T @ (centre - p_wc)
                u, w = (
                    k_mat[0, 0] * local[0] / local[2] + k_mat[0, 2],
                    (k_mat[1, 1] * local[1] / local[2] + k_mat[1, 2]),
                )
                rows["inview"].append(bool(local[2] > 0 and 0 <= u < width and 0 <= w < height))
                obs: tuple[Any, ...] = ()
                if k in assigned:
                    obs = pipeline.bricks(frame, boxes=[assigned[k]], camera_pose=(r_wc, p_wc))
                rows["det"].append(bool(obs))
                if obs:
                    err = obs[0].position - centre
                    rows["exy"].append(float(np.linalg.norm(err[:2])))
                    rows["e3d"].append(float(np.linalg.norm(err)))
                    rows["src"].append(obs[0].source)
                else:
                    rows["exy"].append(math.nan)
                    rows["e3d"].append(math.nan)
                    rows["src"].append("")
            if progress is not None:
                progress(v)
    finally:
        renderer.close()
    return BrickRecord(
        view=np.array(rows["view"], dtype=int),
        color=np.array(rows["color"], dtype=str),
        range_m=np.array(rows["range"], dtype=float),
        detected=np.array(rows["det"], dtype=bool),
        error_xy=np.array(rows["exy"], dtype=float),
        error_3d=np.array(rows["e3d"], dtype=float),
        source=np.array(rows["src"], dtype=str),
        in_view=np.array(rows["inview"], dtype=bool),
        false_positives=false_positives,
        boxes="segmentation" if detector is None else (detector_name or "detector"),
        meta={
            "layout": "brick_layering/physical",
            "views": views,
            "seed": seed,
            "resolution": list(resolution),
            "min_pixels": min_pixels,
        },
    )


# The command -----------------------------------------------------------------------------------


def fit_from_measurements(
    loc: LocalizationRecord, bricks: BrickRecord, provenance: dict[str, Any]
) -> Any:
    """The :class:`~pgswarm.perception.oracle.NoiseModel` of two measurements (bricks whose
    centre is in view only), with ``provenance`` and the measured summary added to it."""
    from pgswarm.perception.oracle import fit_noise_model

    pos_err = loc.estimate[:, :2] - loc.truth[:, :2]
    _, yaw_err = loc.errors()
    period = float(np.median(np.diff(loc.t))) if len(loc.t) > 1 else 0.2
    m = bricks.in_view
    p, y = loc.errors()
    po, _ = loc.errors("odometry")
    summary = {
        "localization_rmse_m": round(float(np.sqrt(np.mean(p**2))), 4),
        "localization_heading_rmse_deg": round(float(np.degrees(np.sqrt(np.mean(y**2)))), 3),
        "odometry_only_rmse_m": round(float(np.sqrt(np.mean(po**2))), 4),
        "odometry_only_final_error_m": round(float(po[-1]), 4) if len(po) else None,
        "frames": len(loc.t),
        "frames_with_fix": int(np.isfinite(loc.fix[:, 0]).sum()),
        "bricks_in_view": int(m.sum()),
        "brick_false_positives": int(bricks.false_positives),
    }
    prov = {**provenance, "measured": summary}
    return fit_noise_model(
        pos_err,
        yaw_err,
        period,
        bricks.range_m[m],
        bricks.detected[m],
        bricks.error_xy[m],
        provenance=prov,
    )


def _fit_noise(args: argparse.Namespace) -> int:
    from pgswarm import __version__
    from pgswarm.errors import InputError
    from pgswarm.perception.oracle import NOISE_MODEL_PATH
    from pgswarm.results import atomic_path

    if not (math.isfinite(args.seconds) and 1.0 <= args.seconds <= 24 * 3600):
        raise InputError(f"--seconds must be 1..86400 [s], got {args.seconds}")
    if not 1 <= args.views <= 100_000:
        raise InputError(f"--views must be 1..100000, got {args.views}")
    check_seed(args.seed)
    if not (16 <= args.resolution[0] <= 1920 and 16 <= args.resolution[1] <= 1080):
        raise InputError(f"--resolution must be 16..1920 x 16..1080, got {args.resolution}")
    force = bool(getattr(args, "force", False))
    target = Path(args.out) / NOISE_MODEL_FILE
    if target.resolve() == NOISE_MODEL_PATH.resolve() and not force:
        raise InputError(
            "--out: this folder holds the shipped noise model; pass --force to replace it",
            target,
        )
    out = check_out_dir(args.out, (NOISE_MODEL_FILE,), force)[NOISE_MODEL_FILE]
    quiet = bool(getattr(args, "quiet", False))
    weights: Path | None = None
    if args.detector == "auto":
        weights = SHIPPED_WEIGHTS if SHIPPED_WEIGHTS.is_file() else None
    elif args.detector != "none":
        weights = Path(args.detector)
    shown = "none" if weights is None else str(weights)
    if weights is not None:
        # Provenance names the weights relative to the repository when they are in it.
        with contextlib.suppress(ValueError):
            shown = str(weights.resolve().relative_to(Path(__file__).resolve().parents[2]))
    detector = None
    if weights is not None:
        from pgswarm.commands._common import load_detector

        detector = load_detector(weights, "--detector")
    resolution = (int(args.resolution[0]), int(args.resolution[1]))
    if not quiet:
        print(f"localisation: driving {args.seconds:g} s in the twin ...", file=sys.stderr)
    loc = measure_localization(args.seconds, args.seed, resolution)
    if not quiet:
        print(f"bricks: {args.views} views ...", file=sys.stderr)
    bricks = measure_bricks(args.views, args.seed, resolution, detector, detector_name=shown)
    provenance = {
        "command": (
            f"pgswarm perception fit-noise --seconds {args.seconds:g} --seed {args.seed} "
            f"--views {args.views} --resolution {resolution[0]} {resolution[1]}"
            + f" --detector {shown}"
        ),
        "pgswarm": __version__,
        "created_utc": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%SZ"),
        "twin": "brick_layering/physical, 1 robot, camera 5 Hz",
        "resolution": list(resolution),
        "seconds": args.seconds,
        "seed": args.seed,
        "views": args.views,
        "brick_boxes": bricks.boxes,
        "brick_range": "camera centre to brick centre [m]",
    }
    from pgswarm.results import git_commit

    provenance["commit"] = git_commit()
    provenance["argv"] = list(sys.argv)
    if weights is not None:
        from pgswarm.results import file_identity

        provenance["detector_weights"] = file_identity(weights)
    model = fit_from_measurements(loc, bricks, provenance)
    with atomic_path(out) as tmp:
        model.save(tmp)
    print(_format(model))
    print(f"wrote {out}", file=sys.stderr)
    return 0


def _format(model: Any) -> str:
    loc = model.localization
    lines = [
        f"localisation: position std {100 * loc.position_std:.2f} cm/axis, heading std "
        f"{math.degrees(loc.yaw_std):.2f} deg, correlation {loc.correlation_time:.2f} s",
        "bricks: range [m]   std [cm/axis]  miss rate  samples",
    ]
    for b in model.bricks:
        lines.append(
            f"        {b.low:.1f}-{b.high:.1f}     {100 * b.position_std:6.2f}       "
            f"{b.miss_rate:6.3f}   {b.samples:5d}"
        )
    measured = model.provenance.get("measured")
    if measured:
        lines.append(f"measured: {measured}")
    return "\n".join(lines)


def _show(args: argparse.Namespace) -> int:
    from pgswarm.perception.oracle import NoiseModel

    model = NoiseModel.load(args.path)
    print(_format(model))
    prov = model.provenance
    if prov.get("command"):
        print(f"made by: {prov['command']} ({prov.get('created_utc', '?')})")
    return 0
