"""Feed a recording's camera, depth and odometry through the perception pipeline again.

Two kinds of recording:

**A twin recording at perception ``camera``** (``pgswarm run --world twin --perception camera
--record RUN.mcap``) holds, per robot, the pipeline's settings and start state
(``/<ns>/pgswarm/perception_config``), every pipeline tick (``/<ns>/pgswarm/perception``:
the odometry pose it was given, the frame's stamp and pan/tilt, any outside change of the
filter, the estimate) and every frame the pipeline processed, losslessly (``rgb8`` colour,
``32FC1`` depth, ``CameraInfo``). :func:`replay_twin` rebuilds each robot's
:class:`~pgswarm.perception.pipeline.PerceptionPipeline` (the arena's tag map from the run's
scenario and layout), runs the shipped brick detector on each frame and ticks the pipeline with
the same inputs in the same order; the replayed estimates (pose, std, tag fix, detector boxes,
brick positions) must equal the recorded ones exactly (compared as the JSON values
:func:`pgswarm.telemetry.perception_tap.tick_dict` gives, floats bit for bit) for the same code,
settings and torch thread count.

**A foreign bag** (rosbag2-style MCAP from a real LoCoBot, topic names from the hardware topic
map: odometry, joint_states, colour ``Image`` or ``CompressedImage``, aligned depth ``16UC1``
[mm] or ``32FC1`` [m], camera_info, and the base's ``Imu`` when there is one):
:func:`replay_bag` finds the robot namespaces, runs the same pipeline over the messages in
log-time order (odometry each message, with the newest gyro sample; a frame every
``frame_period`` [s], paired with the depth nearest in time and the newest camera info and
pan/tilt) and writes the estimates to an MCAP beside it. A twin recording at perception
``oracle`` or ``truth`` (JPEG or raw colour, 16UC1 depth) is replayed the same way, with the
run's own arena.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from pgswarm.errors import InputError
from pgswarm.perception.detector.boxes import Detection
from pgswarm.perception.pipeline import PerceptionPipeline, PipelineConfig
from pgswarm.robot import CameraFrame, Imu, Odometry
from pgswarm.telemetry import ros
from pgswarm.telemetry.perception_tap import detections_list, imu_list, tick_dict
from pgswarm.telemetry.reader import Record, Scan, read_messages
from pgswarm.telemetry.writer import TelemetryWriter

__all__ = [
    "BagReplay",
    "RobotReplay",
    "TwinReplay",
    "default_output",
    "replay_bag",
    "replay_twin",
    "twin_recording",
]

PERCEPTION_TOPIC = "pgswarm/perception"
CONFIG_TOPIC = "pgswarm/perception_config"


class _Detector:
    """The shipped brick detector, loaded once (torch)."""

    def __init__(self, detector: Any = None):
        self._detector = detector

    def __call__(self, rgb: np.ndarray) -> list[Detection]:
        if self._detector is None:
            from pgswarm.perception.detector.shipped import load_detector

            self._detector = load_detector()
        return list(self._detector.detect(rgb[None])[0])


def _pipeline(config: Mapping[str, Any], tag_map: Any) -> PerceptionPipeline:
    """A pipeline in the recorded start state (mean, covariance, pending fixes, settings)."""
    from pgswarm.perception.localization import LocalizationConfig

    raw = dict(config["pipeline"])
    raw["fix_std_per_m"] = tuple(raw["fix_std_per_m"])
    pipeline = PerceptionPipeline(
        tag_map,
        np.asarray(config["mean"], float),
        config=PipelineConfig(**raw),
        localization=LocalizationConfig(**config["localization"]),
    )
    pipeline.filter.restore(
        np.asarray(config["mean"], float),
        np.asarray(config["cov"], float),
        [np.asarray(p, float) for p in config.get("pending", [])],
    )
    last_odom = config.get("last_odom")
    pipeline.restore_state(
        None if last_odom is None else np.asarray(last_odom, float), config.get("frame_stamp")
    )
    return pipeline


def _layout(run: Mapping[str, Any], scenario: str | None, layout: str | None) -> Any:
    """The layout the run used (its options: scenario, layout, bricks per area), or the one
    named."""
    from pgswarm.runner import prepare_scenario
    from pgswarm.scenario import load_scenario

    opts = run.get("options", {}) if run else {}
    name = scenario or opts.get("scenario") or "brick_layering"
    base = load_scenario(name)
    lay = layout or run.get("layout") or opts.get("layout") or base.default_layout
    prepared = prepare_scenario(base, lay, opts.get("bricks_per_area") if run else None)
    return prepared.layout(lay)


def _run_info(info: Scan) -> dict[str, Any]:
    """The ``pgswarm.run`` metadata of a scanned recording (values JSON-decoded), or {}."""
    run: dict[str, Any] = {}
    for k, v in info.metadata.get("pgswarm.run", {}).items():
        try:
            run[k] = json.loads(v)
        except ValueError:
            run[k] = v
    return run


def default_output(path: str | Path) -> Path:
    """``RUN.mcap`` -> ``RUN.estimates.mcap`` beside it."""
    p = Path(path)
    return p.with_name(p.stem + ".estimates.mcap")


def _write_tick(w: TelemetryWriter, ns: str, robot: str, record: Mapping[str, Any]) -> None:
    stamp = float(record["stamp"])
    w.json(f"/{ns}/{PERCEPTION_TOPIC}", "pgswarm.PerceptionTick", {"robot": robot, **record}, stamp)
    est = record["estimate"]
    pose, std = est["pose"], est["std"]
    w.ros2(
        f"/{ns}/perception/pose",
        "geometry_msgs/msg/PoseWithCovarianceStamped",
        {
            "header": ros.header(stamp, "map"),
            "pose": {"pose": ros.pose_msg(*pose), "covariance": ros.cov36(std)},
        },
        stamp,
    )
    if est["bricks"]:
        w.json(
            f"/{ns}/perception/bricks",
            "pgswarm.Bricks",
            {"tick": -1, "stamp": stamp, "bricks": est["bricks"]},
            stamp,
        )


# ------------------------------------------------------------------------- twin recordings


@dataclass
class RobotReplay:
    """One robot's replay: ticks replayed, frames processed, ticks whose estimate or detector
    boxes differ from the recording, the first difference (text), fixes accepted."""

    namespace: str
    ticks: int = 0
    frames: int = 0
    mismatches: int = 0
    first_mismatch: str | None = None
    fixes: int = 0
    bricks: int = 0
    final_pose: list[float] = field(default_factory=list)


@dataclass
class TwinReplay:
    """The replay of a twin recording: per robot, and whether every estimate matched."""

    robots: dict[str, RobotReplay]
    output: Path | None

    @property
    def identical(self) -> bool:
        """Every replayed tick equals the recorded one (and at least one tick was replayed)."""
        return bool(self.robots) and all(
            r.mismatches == 0 and r.ticks > 0 for r in self.robots.values()
        )


def twin_recording(path: str | Path) -> bool:
    """Whether ``path`` holds pipeline ticks of a twin run (perception ``camera``)."""
    info = Scan()
    for _ in read_messages(path, decode=False, scan_info=info):
        pass
    return any(t.endswith("/" + PERCEPTION_TOPIC) for t in info.channels)


def _first_diff(a: Any, b: Any, where: str = "") -> str:
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            if a.get(k) != b.get(k):
                return _first_diff(a.get(k), b.get(k), f"{where}.{k}")
    if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            if x != y:
                return _first_diff(x, y, f"{where}[{i}]")
    return f"{where.lstrip('.')}: recorded {b!r}, replayed {a!r}"


def replay_twin(
    path: str | Path,
    output: str | Path | None = None,
    detector: Any = None,
    scenario: str | None = None,
    layout: str | None = None,
) -> TwinReplay:
    """Replay a twin recording's pipeline ticks (see the module doc) and compare.

    output: write the replayed estimates there (None: nowhere); detector: a brick detector
    (None: the shipped one); scenario, layout: override the run's (for the tag map).

    Raises:
        InputError: the file holds no pipeline ticks, or a tick's frame is missing.
    """
    from pgswarm.perception.tag_map import TagMap

    info = Scan()
    records = read_messages(path, scan_info=info)
    first = next(records, None)
    run = _run_info(info)
    tag_map = TagMap.from_layout(_layout(run, scenario, layout))
    detect = _Detector(detector)
    pipelines: dict[str, PerceptionPipeline] = {}
    results: dict[str, RobotReplay] = {}
    frames: dict[tuple[str, str], tuple[int, Any]] = {}  # (ns, kind) -> (stamp ns, message)
    writer = None if output is None else TelemetryWriter(output, info={"replay_of": str(path)})

    def records_all() -> Iterable[Record]:
        if first is not None:
            yield first
        yield from records

    try:
        for rec in records_all():
            topic = rec.topic
            ns = topic.split("/")[1] if topic.count("/") >= 2 else ""
            if topic.endswith("/" + CONFIG_TOPIC):
                pipelines[ns] = _pipeline(rec.value, tag_map)
                results[ns] = RobotReplay(ns)
            elif topic.endswith("/camera/color/image_raw"):
                frames[(ns, "rgb")] = (rec.log_time, rec.value)
            elif topic.endswith("/camera/aligned_depth_to_color/image_raw"):
                frames[(ns, "depth")] = (rec.log_time, rec.value)
            elif topic.endswith("/camera/color/camera_info"):
                frames[(ns, "info")] = (rec.log_time, rec.value)
            elif topic.endswith("/" + PERCEPTION_TOPIC):
                if ns not in pipelines:
                    raise InputError(f"pipeline tick on {topic} before its configuration", path)
                result = results[ns]
                replayed = _replay_tick(pipelines[ns], rec.value, frames, ns, detect, path)
                result.ticks += 1
                recorded = {k: rec.value.get(k) for k in ("detections", "estimate")}
                if replayed != recorded:
                    result.mismatches += 1
                    if result.first_mismatch is None:
                        result.first_mismatch = f"tick at {rec.value['stamp']} s: " + _first_diff(
                            replayed, recorded
                        )
                est = replayed["estimate"]
                if est["new_frame"]:
                    result.frames += 1
                result.fixes += int(est["fix_accepted"])
                result.bricks += len(est["bricks"])
                result.final_pose = est["pose"]
                if writer is not None:
                    out = {k: v for k, v in rec.value.items() if k != "robot"}
                    out.update(replayed)
                    _write_tick(writer, ns, str(rec.value.get("robot", ns)), out)
    finally:
        if writer is not None:
            writer.finish()
    if not pipelines:
        raise InputError(
            "no pipeline ticks in the recording (record a twin run with --perception camera)",
            path,
        )
    return TwinReplay(results, None if output is None else Path(output))


def _replay_tick(
    pipeline: PerceptionPipeline,
    record: Mapping[str, Any],
    frames: Mapping[tuple[str, str], tuple[int, Any]],
    ns: str,
    detect: _Detector,
    path: str | Path,
) -> dict[str, Any]:
    if record.get("adjust") is not None:
        pipeline.filter.mean = np.asarray(record["adjust"]["mean"], float)
        pipeline.filter.cov = np.asarray(record["adjust"]["cov"], float)
    odom = Odometry(pose=tuple(record["odom"]), twist=(0.0, 0.0), stamp=float(record["stamp"]))
    frame = None
    boxes = None
    if record.get("frame") is not None:
        want = ros.to_ns(float(record["frame"]))
        parts = {k: frames.get((ns, k)) for k in ("rgb", "depth", "info")}
        if parts["rgb"] is None or parts["rgb"][0] != want or parts["info"] is None:
            raise InputError(f"the frame at {record['frame']} s of /{ns} is not in the file", path)
        depth = None
        if parts["depth"] is not None and parts["depth"][0] == want:
            depth = ros.image_array(parts["depth"][1])
        frame = CameraFrame(
            rgb=ros.image_array(parts["rgb"][1]),
            depth=depth,
            intrinsics=np.asarray(parts["info"][1].k, float).reshape(3, 3),
            stamp=float(record["frame"]),
            pan=float(record["pan"]),
            tilt=float(record["tilt"]),
        )
        boxes = detect(frame.rgb)
    imu = record.get("imu")
    gyro = None if imu is None else Imu(float(imu[0]), float(imu[1]), imu[2])
    bumper = record.get("bumper")
    out = pipeline.tick(odom, frame, boxes, imu=gyro, bumper=bumper)
    return {
        "detections": detections_list(boxes) if out.new_frame else None,
        "estimate": tick_dict(out),
    }


# ---------------------------------------------------------------------------- foreign bags


@dataclass
class BagReplay:
    """The replay of a foreign bag: per namespace, and the estimates file written."""

    robots: dict[str, RobotReplay]
    output: Path


def _namespaces(channels: Mapping[str, tuple[str, str]], topics: Any) -> list[str]:
    """Namespaces with an odometry topic and a colour topic of the topic map."""
    odom_rel = "/" + topics.topic("odometry").name
    out = []
    for topic in channels:
        if topic.endswith(odom_rel):
            ns = topic[: -len(odom_rel)].strip("/")
            colour = {topics.name("color_image", ns), topics.name("color_compressed", ns)}
            if colour & set(channels):
                out.append(ns)
    return sorted(out)


def _decode_compressed(msg: Any) -> np.ndarray:
    import io

    from PIL import Image as PILImage

    with PILImage.open(io.BytesIO(bytes(msg.data))) as img:
        return np.array(img.convert("RGB"))  # a writable copy (torch takes it as it is)


def replay_bag(
    path: str | Path,
    output: str | Path | None = None,
    scenario: str | None = None,
    layout: str | None = None,
    namespaces: Sequence[str] | None = None,
    initial_pose: Sequence[float] | None = None,
    frame_period: float = 0.2,
    topic_map: str | None = None,
    variants: Sequence[str] = (),
    detector: Any = None,
) -> BagReplay:
    """Run the perception pipeline over a foreign bag (see the module doc).

    output: the estimates file (None: :func:`default_output`); scenario, layout: the arena (its
    tag map; default: the brick_layering scenario's default layout); namespaces: the robots
    (None: every namespace with odometry and colour topics); initial_pose: (x, y, yaw) where
    the robots start (None: the field centre with a wide prior, as the camera perception
    starts, found from the tags); frame_period: least time between processed frames [s];
    topic_map, variants: the hardware topic map and its variants.

    Raises:
        InputError: no robot namespace with odometry and colour in the bag.
    """
    from pgswarm.hardware.topic_map import load_topic_map
    from pgswarm.perception.tag_map import TagMap

    topics = load_topic_map(topic_map, variants)
    info = Scan()
    records = list(read_messages(path, scan_info=info))
    records.sort(key=lambda r: r.log_time)
    found = _namespaces(info.channels, topics)
    ns_list = list(namespaces) if namespaces else found
    if not ns_list:
        raise InputError(
            f"no robot in the bag: no namespace with {topics.topic('odometry').name} and a "
            f"colour topic ({topics.topic('color_image').name} or "
            f"{topics.topic('color_compressed').name}); topics: {sorted(info.channels)}",
            path,
        )
    run = _run_info(info)  # a twin recording at the oracle level is replayed like a bag
    lay = _layout(run, scenario, layout)
    tag_map = TagMap.from_layout(lay)
    if initial_pose is not None:
        start, std = np.asarray(initial_pose, float), np.array([0.005, 0.005, 0.01])
    else:
        start = np.array([*lay.field.center, 0.0], float)
        half = np.asarray(lay.arena, float) / 2
        std = np.array([half[0], half[1], np.pi])
    detect = _Detector(detector)
    out_path = Path(output) if output is not None else default_output(path)
    writer = TelemetryWriter(out_path, info={"replay_of": str(path), "namespaces": ns_list})
    by_topic: dict[str, tuple[str, str]] = {}
    for ns in ns_list:
        for key in (
            "odometry",
            "imu",
            "joint_states",
            "color_image",
            "color_compressed",
            "depth_image",
            "color_info",
        ):
            by_topic[topics.name(key, ns)] = (ns, key)
    results = {ns: RobotReplay(ns) for ns in ns_list}
    state: dict[str, dict[str, Any]] = {
        ns: {
            "pipeline": PerceptionPipeline(tag_map, start.copy(), std.copy()),
            "odom": None,
            "imu": None,
            "pan": 0.0,
            "tilt": 0.0,
            "info": None,
            "depths": [],
            "last_frame": -np.inf,
        }
        for ns in ns_list
    }
    depth_rel = topics.topic("depth_image").name
    depth_topics = {topics.name("depth_image", ns): ns for ns in ns_list}
    for rec in records:  # depth images first, so a frame can pair with the nearest one
        if rec.topic in depth_topics:
            state[depth_topics[rec.topic]]["depths"].append(rec)
    try:
        for rec in records:
            hit = by_topic.get(rec.topic)
            if hit is None or rec.topic.endswith(depth_rel):
                continue
            ns, key = hit
            st = state[ns]
            msg = rec.value
            if key == "odometry":
                p = msg.pose.pose
                odom = Odometry(
                    pose=(float(p.position.x), float(p.position.y), ros.quat_yaw(p.orientation)),
                    twist=(float(msg.twist.twist.linear.x), float(msg.twist.twist.angular.z)),
                    stamp=ros.stamp_of(msg.header.stamp),
                )
                st["odom"] = odom
                _bag_tick(writer, ns, results[ns], st, odom, None, None)
            elif key == "imu":  # the gyro, fused at the next tick (as a robot's newest sample)
                unknown = float(msg.orientation_covariance[0]) == -1.0
                st["imu"] = Imu(
                    yaw_rate=float(msg.angular_velocity.z),
                    stamp=ros.stamp_of(msg.header.stamp),
                    yaw=None if unknown else ros.quat_yaw(msg.orientation),
                )
            elif key == "joint_states":
                names = list(msg.name)
                for joint in ("pan", "tilt"):
                    if joint in names:
                        st[joint] = float(msg.position[names.index(joint)])
            elif key == "color_info":
                st["info"] = msg
            elif key in ("color_image", "color_compressed"):
                stamp = ros.stamp_of(msg.header.stamp)
                if st["odom"] is None or st["info"] is None:
                    continue
                if stamp - st["last_frame"] < frame_period - 1e-9:
                    continue
                st["last_frame"] = stamp
                rgb = ros.image_array(msg) if key == "color_image" else _decode_compressed(msg)
                depth = None
                if st["depths"]:
                    near = min(st["depths"], key=lambda r: abs(r.log_time - rec.log_time))
                    if abs(near.log_time - rec.log_time) <= 50_000_000:
                        depth = ros.image_array(near.value)
                frame = CameraFrame(
                    rgb=rgb,
                    depth=depth,
                    intrinsics=np.asarray(st["info"].k, float).reshape(3, 3),
                    stamp=stamp,
                    pan=st["pan"],
                    tilt=st["tilt"],
                )
                boxes = detect(rgb)
                odom = Odometry(st["odom"].pose, st["odom"].twist, stamp)
                _bag_tick(writer, ns, results[ns], st, odom, frame, boxes)
    finally:
        writer.finish()
    return BagReplay(results, out_path)


def _bag_tick(
    writer: TelemetryWriter,
    ns: str,
    result: RobotReplay,
    st: dict[str, Any],
    odom: Odometry,
    frame: CameraFrame | None,
    boxes: list[Detection] | None,
) -> None:
    imu = st["imu"]
    out = st["pipeline"].tick(odom, frame, boxes, imu=imu)
    est = tick_dict(out)
    result.ticks += 1
    result.frames += int(out.new_frame)
    result.fixes += int(out.fix_accepted)
    result.bricks += len(out.bricks)
    result.final_pose = est["pose"]
    record = {
        "stamp": float(odom.stamp),
        "odom": [float(v) for v in odom.pose],
        "frame": None if frame is None or not out.new_frame else float(frame.stamp),
        "pan": None if frame is None else float(frame.pan),
        "tilt": None if frame is None else float(frame.tilt),
        "adjust": None,
        "detections": detections_list(boxes) if out.new_frame else None,
        "imu": None if imu is None else imu_list(imu),
        "estimate": est,
    }
    _write_tick(writer, ns, ns, record)
