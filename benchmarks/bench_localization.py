"""Localisation in the twin: the camera pipeline at 5 Hz on robot r0 of the Brick Layering
physical arena; position and heading errors of the estimate against the truth, next to the
odometry-only drift, and the wheel-slip detections.

Scenarios:

- ``route`` (default): the robot wanders between seeded waypoints at up to 0.25 m/s; the camera
  tower alternates 3 s looking at the nearest wall tag (aimed from the robot's own estimate)
  and 2 s looking down at the floor, as a collecting robot does
  (pgswarm.commands.perception.measure_localization, here with the gyro and bumper passed).
- ``wall``: the robot drives 1.5 s from 0.35 m off the west wall into it, 40-52 deg oblique,
  then keeps commanding 0.3 m/s forward for ``--seconds`` (the wheels turn, the base does not
  move: the folded gripper touches the wall first, then the base), the camera aimed from the
  estimate at tag 0 on the north wall (pan near -pi/2, the one tag in a frontal view there);
  then 3 s reversing away.

``--no-imu`` runs the pipeline without gyro and bumper (odometry + tags only: the filter as it
was before issue #16). Goals (issue #16, not asserted): position RMSE <= 1 cm, heading RMSE
<= 1 deg, no excursion over 10 cm.

    .venv/bin/python benchmarks/bench_localization.py [--scenario route|wall] [--no-imu]
        [--seconds 120] [--seeds 0 1 2] [--resolution 320 240]
"""

from __future__ import annotations

import argparse
import math
import os
import time
from dataclasses import dataclass

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

from pgswarm.core.geometry import wrap


@dataclass
class Run:
    """Per camera frame: truth, estimate, odometry (world frame) (N, 3) [m, m, rad]; fix (N, 3)
    (NaN without); accepted (N,); slip (N,) flag at that tick; slip_count, slip_seconds."""

    truth: np.ndarray
    estimate: np.ndarray
    odometry: np.ndarray
    fix: np.ndarray
    accepted: np.ndarray
    slip: np.ndarray
    slip_count: int
    slip_seconds: float

    def errors(self, what: str = "estimate") -> tuple[np.ndarray, np.ndarray]:
        """(position error [m], heading error [rad]) of ``estimate``/``odometry``/``fix``."""
        other = {"estimate": self.estimate, "odometry": self.odometry, "fix": self.fix}[what]
        d = other - self.truth
        return np.hypot(d[:, 0], d[:, 1]), np.array([wrap(a) for a in d[:, 2]])


def run(
    scenario: str,
    seconds: float,
    seed: int,
    resolution: tuple[int, int],
    use_imu: bool = True,
    camera_rate: float = 5.0,
    control_dt: float = 0.02,
) -> Run:
    """One drive of ``scenario`` ('route' or 'wall'), ``seconds`` of simulated time (the wall
    scenario's push time; it adds 1.5 s approach and 3 s reversing)."""
    import mujoco

    from pgswarm.commands.perception import _look_at_tag, _waypoint, drive_route
    from pgswarm.core.geometry import compose
    from pgswarm.perception.pipeline import PerceptionPipeline
    from pgswarm.perception.tag_map import TagMap
    from pgswarm.scenario import load_scenario
    from pgswarm.sim.scene import SceneOptions, build_scene
    from pgswarm.sim.twin_robot import TwinRobot, step_robots

    layout = load_scenario("brick_layering").layout("physical")
    scene = build_scene(layout, robots=1, bricks={}, seed=seed, options=SceneOptions(sleep=False))
    half = np.array(layout.arena) / 2
    rng = np.random.default_rng(seed)
    if scenario == "wall":
        y0 = float(rng.uniform(0.3, 0.45))
        scene.set_free_pose("r0", -half[0] + 0.35, y0, math.pi - float(rng.uniform(0.7, 0.9)))
        mujoco.mj_forward(scene.model, scene.data)
    robot = TwinRobot(scene, "r0", camera_resolution=resolution, camera_rate=camera_rate)
    start = robot.oracle_pose()
    pipeline = PerceptionPipeline(
        TagMap.from_layout(layout), start, initial_std=np.array([0.01, 0.01, 0.02])
    )
    tag_centres = np.array([tag.position for tag in layout.tags], dtype=float)
    tag_facing = np.array([tag.facing for tag in layout.tags], dtype=float)
    target = _waypoint(rng, half, 0.4)
    start_pose = (float(start[0]), float(start[1]), float(start[2]))
    rows: dict[str, list[np.ndarray]] = {k: [] for k in ("truth", "est", "odom", "fix")}
    acc: list[bool] = []
    slip: list[bool] = []
    total = seconds + 4.5 if scenario == "wall" else seconds
    try:
        for i in range(round(total / control_dt)):
            t = i * control_dt
            if scenario == "wall":
                v = 0.3 if t < total - 3.0 else -0.15
                robot.set_base_twist(v, 0.0)
            else:
                target = drive_route(robot, target, rng, half)
            if scenario == "wall":
                robot.set_pan_tilt(*_aim(pipeline.pose, tag_centres[:1], tag_facing[:1]))
            elif t % 5.0 < 3.0:
                robot.set_pan_tilt(*_look_at_tag(pipeline.pose, tag_centres, t))
            else:
                robot.set_pan_tilt(0.0, 0.75)
            step_robots(scene, [robot], control_dt)
            frame = robot.camera()
            if use_imu:
                tick = pipeline.tick(
                    robot.odometry(), frame, imu=robot.imu(), bumper=robot.bumper()
                )
            else:
                tick = pipeline.tick(robot.odometry(), frame)
            if not tick.new_frame:
                continue
            rows["truth"].append(robot.oracle_pose())
            rows["est"].append(tick.pose)
            rows["odom"].append(np.array(compose(start_pose, robot.odometry().pose)))
            rows["fix"].append(np.full(3, np.nan) if tick.fix is None else tick.fix)
            acc.append(tick.fix_accepted)
            slip.append(tick.slip)
    finally:
        robot.close()
    return Run(
        truth=np.array(rows["truth"]),
        estimate=np.array(rows["est"]),
        odometry=np.array(rows["odom"]),
        fix=np.array(rows["fix"]),
        accepted=np.array(acc, dtype=bool),
        slip=np.array(slip, dtype=bool),
        slip_count=pipeline.slip_count,
        slip_seconds=pipeline.slip_detector.seconds,
    )


def _aim(estimate: np.ndarray, tags: np.ndarray, facing: np.ndarray) -> tuple[float, float]:
    """Pan/tilt [rad] toward the nearest tag within 2 m, seen within 60 deg of its normal
    (tags (N, 3) centres, facing (N, 2) unit normals), whose bearing from the *estimated* pose
    the tower can reach (pan clamped to +-pi/2; the image is +-27 deg wide)."""
    best: tuple[float, float] | None = None
    for centre, normal in zip(tags, facing, strict=True):
        dx, dy = centre[0] - estimate[0], centre[1] - estimate[1]
        dist = math.hypot(dx, dy)
        bearing = wrap(math.atan2(dy, dx) - estimate[2])
        frontal = -(dx * normal[0] + dy * normal[1]) > 0.5 * dist
        reachable = frontal and 0.3 < dist < 2.0 and abs(bearing) < math.pi / 2 + 0.35
        if reachable and (best is None or dist < best[0]):
            best = (dist, bearing)
    if best is None:
        return 0.0, 0.25
    pan = float(np.clip(best[1], -math.pi / 2, math.pi / 2))
    return pan, float(np.clip(math.atan2(0.34, best[0]), 0.1, 0.6))


def _rmse(x: np.ndarray) -> float:
    return math.sqrt(float(np.mean(np.asarray(x) ** 2))) if len(x) else math.nan


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", choices=("route", "wall"), default="route")
    parser.add_argument("--no-imu", action="store_true", help="odometry + tags only (before)")
    parser.add_argument("--seconds", type=float, default=None, help="route 120, wall 20")
    parser.add_argument("--seeds", type=int, nargs="*", default=[0, 1, 2])
    parser.add_argument("--resolution", type=int, nargs=2, default=[320, 240])
    args = parser.parse_args(argv)
    seconds = args.seconds or (20.0 if args.scenario == "wall" else 120.0)
    res = (args.resolution[0], args.resolution[1])
    print(
        f"{args.scenario} {seconds:g} s, camera {res[0]}x{res[1]} at 5 Hz, "
        f"{'odometry + tags' if args.no_imu else 'odometry + gyro + bumper + tags'}; "
        "errors: RMSE (max) [cm, deg]"
    )
    print(
        f"{'seed':>4} {'pos_cm':>14} {'head_deg':>14} {'fix_cm':>7} {'fix_deg':>7} "
        f"{'fixes':>9} {'rej':>4} {'odo_pos_cm':>15} {'odo_head_deg':>14} {'slips':>5} "
        f"{'slip_s':>6} {'wall_s':>7}"
    )
    totals: dict[str, list[np.ndarray]] = {"p": [], "y": [], "op": [], "oy": []}
    for seed in args.seeds:
        begin = time.perf_counter()
        rec = run(args.scenario, seconds, seed, res, use_imu=not args.no_imu)
        wall = time.perf_counter() - begin
        p, y = rec.errors()
        op, oy = rec.errors("odometry")
        has = np.isfinite(rec.fix[:, 0])
        fp, fy = rec.errors("fix")
        for k, v in (("p", p), ("y", y), ("op", op), ("oy", oy)):
            totals[k].append(v)
        print(
            f"{seed:>4} {100 * _rmse(p):6.2f} ({100 * p.max():5.2f}) "
            f"{math.degrees(_rmse(y)):6.2f} ({math.degrees(np.abs(y).max()):5.2f}) "
            f"{100 * _rmse(fp[has]):7.2f} {math.degrees(_rmse(fy[has])):7.2f} "
            f"{int(has.sum()):>4}/{len(has):<4} {int(has.sum() - rec.accepted.sum()):>4} "
            f"{100 * _rmse(op):6.2f} ({100 * op.max():6.2f}) "
            f"{math.degrees(_rmse(oy)):5.2f} ({math.degrees(np.abs(oy).max()):5.2f}) "
            f"{rec.slip_count:>5} {rec.slip_seconds:6.1f} {wall:7.1f}"
        )
    p, y = np.concatenate(totals["p"]), np.concatenate(totals["y"])
    op, oy = np.concatenate(totals["op"]), np.concatenate(totals["oy"])
    print(
        f"all: position RMSE {100 * _rmse(p):.2f} cm (goal <= 1), max {100 * p.max():.2f} cm "
        f"(goal <= 10); heading RMSE {math.degrees(_rmse(y)):.2f} deg (goal <= 1), max "
        f"{math.degrees(np.abs(y).max()):.2f} deg; odometry only: {100 * _rmse(op):.2f} cm, "
        f"{math.degrees(_rmse(oy)):.2f} deg"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
