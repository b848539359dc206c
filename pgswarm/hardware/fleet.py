"""The fleet file: which robots a lab runs, how they talk, and the numbers that keep them safe.

``hardware/fleet.yaml`` (or a lab's own copy) names the robots (name, ROS 2 namespace, camera
intrinsics file), the scenario and layout they work in, the arena (size [m], tag map file), the
network (DDS domain id, Cyclone DDS configuration file, the swarm's token / e-stop / tick topics,
whether ROS time comes from ``/clock``, the external area sensor's topic or null), the fleet key
file (never inside a repository) and the safety numbers (control period, watchdog, stale-sensor
limits, speed clamps, gripper PWM).
Relative paths are relative to the fleet file's folder; ``~`` is expanded.

:func:`load_fleet` validates everything on load; a :class:`ConfigError` names the file, the
dotted key and, where there is a closed set, the valid choices. No DDS library is imported here.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from pgswarm.errors import ConfigError, choices
from pgswarm.robot import BASE_LIMITS

__all__ = [
    "CameraIntrinsics",
    "Fleet",
    "Network",
    "RobotEntry",
    "Safety",
    "load_camera_intrinsics",
    "load_fleet",
]

_NAME = re.compile(r"^[a-z][a-z0-9_]{0,31}$")
_TOPIC = re.compile(r"^[A-Za-z][A-Za-z0-9_]*(/[A-Za-z][A-Za-z0-9_]*)*$")
_TOP_KEYS = (
    "fleet",
    "scenario",
    "layout",
    "robots",
    "arena",
    "network",
    "key_file",
    "safety",
    "topic_map",
    "topic_variants",
)


@dataclass(frozen=True)
class CameraIntrinsics:
    """A camera's calibration (ROS camera_calibration YAML): width, height [px], K (3, 3) [px],
    distortion model and coefficients."""

    width: int
    height: int
    K: np.ndarray
    distortion_model: str
    distortion: tuple[float, ...]
    source: str

    def scaled(self, width: int, height: int) -> np.ndarray:
        """K (3, 3) for an image of ``width`` x ``height`` [px] (the same field of view)."""
        k = self.K.copy()
        k[0] *= width / self.width
        k[1] *= height / self.height
        return k


@dataclass(frozen=True)
class RobotEntry:
    """One robot: its name (the agent id), ROS 2 namespace, index in the fleet (0-based, seeds
    and round-robin groups) and camera calibration."""

    name: str
    namespace: str
    index: int
    camera: CameraIntrinsics


@dataclass(frozen=True)
class Network:
    """How the fleet talks.

    domain_id: DDS domain (ROS_DOMAIN_ID, 0..232); dds_config: Cyclone DDS XML file;
    token_topic, estop_topic, tick_topic: the swarm's own ROS 2 topics (relative, no namespace:
    shared by the fleet); use_sim_time: take ROS time from ``/clock`` (the twin) instead of the
    wall clock (real robots); area_counts_topic: the external sensor's brick counts
    (``pgswarm_msgs/AreaCounts``; ``twin serve`` publishes the twin's on ``pgswarm/area_counts``),
    None when the arena has no such sensor (then nobody can tell whether a goal holds).
    """

    domain_id: int
    dds_config: Path
    token_topic: str
    estop_topic: str
    tick_topic: str
    use_sim_time: bool
    area_counts_topic: str | None = None


@dataclass(frozen=True)
class Safety:
    """The numbers that keep a robot safe.

    control_period: the agent's tick [s]; watchdog: zero twist when the agent has not ticked
    for this long [s]; stale_after: a sensor (odometry, joint states, camera) whose newest
    message is older than this [s, wall clock] raises a StaleSensorError; startup_timeout:
    how long to wait for the first sensor messages [s]; max_linear, max_angular: base speed
    clamps [m/s, rad/s] (at most the LoCoBot's limits); gripper_pwm: PWM magnitude of the
    gripper's open (+) and close (-) commands (Interbotix PWM mode).
    """

    control_period: float = 0.05
    watchdog: float = 0.5
    stale_after: float = 1.0
    startup_timeout: float = 20.0
    max_linear: float = BASE_LIMITS.linear
    max_angular: float = BASE_LIMITS.angular
    gripper_pwm: float = 250.0


@dataclass(frozen=True)
class Fleet:
    """A validated fleet file (see the module doc)."""

    name: str
    source: Path
    scenario: str
    layout: str
    robots: Mapping[str, RobotEntry]
    arena_size: tuple[float, float]
    tag_map: Path
    key_file: Path
    network: Network
    safety: Safety
    topic_map: Path | None
    topic_variants: tuple[str, ...]

    def robot(self, name: str) -> RobotEntry:
        """The robot ``name``; a :class:`ConfigError` lists the fleet's robots."""
        if name not in self.robots:
            raise ConfigError(
                f"no robot {name!r} in the fleet; robots: {choices(self.robots)}",
                self.source,
                key="robots",
            )
        return self.robots[name]

    def with_key(self, key_file: Path) -> Fleet:
        """The same fleet with another key file (the ``--key`` option)."""
        from dataclasses import replace

        return replace(self, key_file=Path(key_file).expanduser())


def _get(data: Mapping[str, Any], key: str, where: str, src: Path, default: Any = ...) -> Any:
    if key not in data:
        if default is ...:
            raise ConfigError("missing", src, key=where + key)
        return default
    return data[key]


def _number(value: Any, key: str, src: Path, low: float, high: float = math.inf) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ConfigError(f"must be a number, got {value!r}", src, key=key)
    if not low < float(value) <= high:
        raise ConfigError(f"must be in ({low:g}, {high:g}], got {value!r}", src, key=key)
    return float(value)


def _path(value: Any, base: Path, key: str, src: Path) -> Path:
    if not isinstance(value, str) or not value:
        raise ConfigError(f"must be a file path, got {value!r}", src, key=key)
    p = Path(value).expanduser()
    return p if p.is_absolute() else (base / p)


def _repo_root(path: Path) -> Path | None:
    for parent in [path, *path.parents]:
        if (parent / ".git").exists():
            return parent
    return None


def check_perception(level: str, fleet: Fleet, network: Network) -> None:
    """Refuse a perception level the network cannot serve: 'oracle' and 'truth' read the twin's
    ground truth, which only `pgswarm twin serve` publishes (``network.use_sim_time: true``);
    real robots run 'camera'.

    Raises:
        ConfigError: naming the fleet file and ``network.use_sim_time``.
    """
    if level != "camera" and not network.use_sim_time:
        raise ConfigError(
            f"perception {level!r} needs the twin's ground truth (network.use_sim_time: true, "
            "`pgswarm twin serve`); real robots use 'camera'",
            fleet.source,
            key="network.use_sim_time",
        )


def load_camera_intrinsics(
    path: Path, key: str = "camera", src: Path | None = None
) -> CameraIntrinsics:
    """Read a ROS camera_calibration YAML file (image_width, image_height, camera_matrix,
    distortion_model, distortion_coefficients)."""
    where = src or path
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ConfigError(
            f"cannot read the camera file {path}: {exc.strerror}", where, key
        ) from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"not YAML: {exc}", path) from None
    if not isinstance(data, dict):
        raise ConfigError("a camera file must be a mapping", path)
    width = _get(data, "image_width", "", path)
    height = _get(data, "image_height", "", path)
    for k, v in (("image_width", width), ("image_height", height)):
        if isinstance(v, bool) or not isinstance(v, int) or not 0 < v <= 8192:
            raise ConfigError(f"must be an integer 1..8192 [px], got {v!r}", path, key=k)
    matrix = _get(data, "camera_matrix", "", path)
    values = matrix.get("data") if isinstance(matrix, dict) else None
    try:
        k_mat = np.asarray(values, dtype=float).reshape(3, 3)
    except (TypeError, ValueError):
        raise ConfigError(
            "needs data: 9 numbers (row-major K)", path, key="camera_matrix"
        ) from None
    if not (np.all(np.isfinite(k_mat)) and k_mat[0, 0] > 0 and k_mat[1, 1] > 0):
        raise ConfigError("fx and fy must be positive numbers", path, key="camera_matrix.data")
    model = str(data.get("distortion_model", "plumb_bob"))
    models = ("plumb_bob", "rational_polynomial", "equidistant")
    if model not in models:
        raise ConfigError(f"{model!r}; valid: {choices(models)}", path, key="distortion_model")
    dist = data.get("distortion_coefficients", {"data": []})
    coeffs = tuple(float(v) for v in (dist.get("data") or [])) if isinstance(dist, dict) else ()
    return CameraIntrinsics(int(width), int(height), k_mat, model, coeffs, str(path))


def load_fleet(path: str | Path) -> Fleet:
    """Read and validate a fleet file.

    Raises:
        ConfigError: naming the file and key: unknown keys (with the valid ones), missing
            entries, bad names or namespaces, duplicate robots, numbers out of range, a
            referenced file that does not exist, a key file inside a git repository.
    """
    src = Path(path)
    try:
        data = yaml.safe_load(src.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ConfigError(f"cannot read the fleet file: {exc.strerror}", src) from None
    except yaml.YAMLError as exc:
        raise ConfigError(f"not YAML: {exc}", src) from None
    if not isinstance(data, dict):
        raise ConfigError("the fleet file must be a mapping", src)
    unknown = sorted(set(data) - set(_TOP_KEYS))
    if unknown:
        raise ConfigError(f"unknown key; valid: {choices(_TOP_KEYS)}", src, key=unknown[0])
    base = src.resolve().parent
    name = str(_get(data, "fleet", "", src))
    scenario = str(_get(data, "scenario", "", src))
    layout = str(_get(data, "layout", "", src))

    raw_robots = _get(data, "robots", "", src)
    if not isinstance(raw_robots, list) or not raw_robots:
        raise ConfigError("must be a list of robots (name, namespace, camera)", src, key="robots")
    robots: dict[str, RobotEntry] = {}
    namespaces: set[str] = set()
    for i, entry in enumerate(raw_robots):
        where = f"robots[{i}]."
        if not isinstance(entry, dict):
            raise ConfigError("must be a mapping with name, namespace, camera", src, key=where[:-1])
        rname = str(_get(entry, "name", where, src))
        if not _NAME.match(rname):
            raise ConfigError(
                f"{rname!r}: lower-case letters, digits, underscores, 1-32 characters",
                src,
                key=where + "name",
            )
        ns = str(entry.get("namespace", rname)).strip("/")
        if not _TOPIC.match(ns):
            raise ConfigError(f"{ns!r} is not a ROS 2 namespace", src, key=where + "namespace")
        if rname in robots:
            raise ConfigError(f"duplicate robot {rname!r}", src, key=where + "name")
        if ns in namespaces:
            raise ConfigError(f"duplicate namespace {ns!r}", src, key=where + "namespace")
        cam_path = _path(_get(entry, "camera", where, src), base, where + "camera", src)
        camera = load_camera_intrinsics(cam_path, where + "camera", src)
        robots[rname] = RobotEntry(rname, ns, i, camera)
        namespaces.add(ns)

    arena = _get(data, "arena", "", src)
    if not isinstance(arena, dict):
        raise ConfigError("must be a mapping with size and tag_map", src, key="arena")
    size = _get(arena, "size", "arena.", src)
    if not (isinstance(size, list) and len(size) == 2):
        raise ConfigError(f"must be [x, y] in metres, got {size!r}", src, key="arena.size")
    arena_size = (
        _number(size[0], "arena.size", src, 0.0, 100.0),
        _number(size[1], "arena.size", src, 0.0, 100.0),
    )
    tag_map = _path(_get(arena, "tag_map", "arena.", src), base, "arena.tag_map", src)
    if not tag_map.is_file():
        raise ConfigError(f"no such file {tag_map}", src, key="arena.tag_map")

    net = _get(data, "network", "", src)
    if not isinstance(net, dict):
        raise ConfigError("must be a mapping", src, key="network")
    net_keys = (
        "domain_id",
        "dds_config",
        "token_topic",
        "estop_topic",
        "tick_topic",
        "use_sim_time",
        "area_counts_topic",
    )
    unknown = sorted(set(net) - set(net_keys))
    if unknown:
        raise ConfigError(
            f"unknown key; valid: {choices(net_keys)}", src, key="network." + unknown[0]
        )
    domain = _get(net, "domain_id", "network.", src)
    if isinstance(domain, bool) or not isinstance(domain, int) or not 0 <= domain <= 232:
        raise ConfigError(
            f"must be an integer 0..232, got {domain!r}", src, key="network.domain_id"
        )
    dds = _path(_get(net, "dds_config", "network.", src), base, "network.dds_config", src)
    if not dds.is_file():
        raise ConfigError(f"no such file {dds}", src, key="network.dds_config")
    topics = {}
    for k, default in (
        ("token_topic", "pgswarm/tokens"),
        ("estop_topic", "pgswarm/estop"),
        ("tick_topic", "pgswarm/tick"),
    ):
        t = str(net.get(k, default)).strip()
        if not _TOPIC.match(t):
            raise ConfigError(f"{t!r} is not a relative ROS 2 topic name", src, key=f"network.{k}")
        topics[k] = t
    sim_time = net.get("use_sim_time", False)
    if not isinstance(sim_time, bool):
        raise ConfigError(
            f"must be true or false, got {sim_time!r}", src, key="network.use_sim_time"
        )
    counts_raw = net.get("area_counts_topic")
    counts_topic = None if counts_raw is None else str(counts_raw).strip()
    if counts_topic is not None and not _TOPIC.match(counts_topic):
        raise ConfigError(
            f"{counts_topic!r} is not a relative ROS 2 topic name (or null: no area sensor)",
            src,
            key="network.area_counts_topic",
        )
    network = Network(
        int(domain),
        dds,
        topics["token_topic"],
        topics["estop_topic"],
        topics["tick_topic"],
        sim_time,
        counts_topic,
    )

    key_file = _path(_get(data, "key_file", "", src), base, "key_file", src)
    root = _repo_root(key_file.resolve().parent)
    if root is not None:
        raise ConfigError(
            f"the fleet key {key_file} lies inside the git repository {root}; keep it outside "
            "(e.g. ~/.config/pgswarm/fleet.key, mode 600)",
            src,
            key="key_file",
        )

    raw_safety = data.get("safety") or {}
    if not isinstance(raw_safety, dict):
        raise ConfigError("must be a mapping", src, key="safety")
    defaults = Safety()
    fields = tuple(defaults.__dataclass_fields__)
    unknown = sorted(set(raw_safety) - set(fields))
    if unknown:
        raise ConfigError(f"unknown key; valid: {choices(fields)}", src, key="safety." + unknown[0])
    highs = {
        "max_linear": BASE_LIMITS.linear,
        "max_angular": BASE_LIMITS.angular,
        "gripper_pwm": 885.0,
    }
    values = {
        f: _number(
            raw_safety.get(f, getattr(defaults, f)), f"safety.{f}", src, 0.0, highs.get(f, 3600.0)
        )
        for f in fields
    }
    safety = Safety(**values)
    if safety.watchdog < safety.control_period:
        raise ConfigError(
            f"the watchdog ({safety.watchdog} s) must be at least one control period "
            f"({safety.control_period} s)",
            src,
            key="safety.watchdog",
        )

    topic_map_raw = data.get("topic_map")
    topic_map = None if topic_map_raw is None else _path(topic_map_raw, base, "topic_map", src)
    variants = data.get("topic_variants") or []
    if not isinstance(variants, list):
        raise ConfigError("must be a list of variant names", src, key="topic_variants")
    return Fleet(
        name=name,
        source=src,
        scenario=scenario,
        layout=layout,
        robots=robots,
        arena_size=arena_size,
        tag_map=tag_map,
        key_file=key_file,
        network=network,
        safety=safety,
        topic_map=topic_map,
        topic_variants=tuple(str(v) for v in variants),
    )
