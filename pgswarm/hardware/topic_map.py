"""The LoCoBot's ROS 2 topic map: which topic name and message type each robot I/O uses.

The map is data (``topic_map.yaml`` beside this module, or a lab's own copy): code refers to
topics by key (``"odometry"``, ``"base_twist"`` ...) and asks the map for the full name under a
robot's namespace::

    topics = load_topic_map()
    topics.name("odometry", "locobot2")   # '/locobot2/mobile_base/odom'
    topics.type("odometry")               # 'nav_msgs/msg/Odometry'

``variants`` in the file override names for other bases or driver releases
(``load_topic_map(variants=("kobuki",))``). The recorder (MCAP), the ROS 2 backend and the
twin's ROS 2 server all read this one file, so a recording of the twin and a bag from a real
LoCoBot carry the same names.
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any, Literal

import yaml

from pgswarm.errors import ConfigError, choices

__all__ = ["DEFAULT_TOPIC_MAP", "Topic", "TopicMap", "load_topic_map"]

DEFAULT_TOPIC_MAP = "topic_map.yaml"
"""The shipped map's file name inside the ``pgswarm.hardware`` package."""

Role = Literal["sensor", "command"]
_ROLES: tuple[str, ...] = ("sensor", "command")
_TYPE = re.compile(r"^[a-z][a-z0-9_]*/msg/[A-Z][A-Za-z0-9]*$")
_NAME = re.compile(r"^[A-Za-z][A-Za-z0-9_]*(/[A-Za-z][A-Za-z0-9_]*)*$")


@dataclass(frozen=True)
class Topic:
    """One entry: ``name`` relative to the robot namespace, ROS 2 ``type``, and its ``role``."""

    key: str
    name: str
    type: str
    role: Role


@dataclass(frozen=True)
class TopicMap:
    """A validated topic map.

    Attributes:
        topics: key -> :class:`Topic` (names with the chosen variants applied).
        namespace: the default robot namespace (``locobot`` on a single Interbotix robot).
        release: the driver releases the names match (free text, for recordings and notes).
        source: the file it was read from.
    """

    topics: Mapping[str, Topic]
    namespace: str
    release: str
    source: str

    def topic(self, key: str) -> Topic:
        """The entry ``key``; a :class:`ConfigError` names the valid keys."""
        try:
            return self.topics[key]
        except KeyError:
            raise ConfigError(
                f"no topic {key!r} in the topic map; valid: {choices(self.topics)}", self.source
            ) from None

    def name(self, key: str, namespace: str | None = None) -> str:
        """The absolute topic name of ``key`` under ``namespace`` (default: the map's)."""
        ns = (self.namespace if namespace is None else namespace).strip("/")
        rel = self.topic(key).name
        return f"/{ns}/{rel}" if ns else f"/{rel}"

    def type(self, key: str) -> str:
        """The ROS 2 message type of ``key``, e.g. ``sensor_msgs/msg/Image``."""
        return self.topic(key).type

    def dds_name(self, key: str, namespace: str | None = None) -> str:
        """The DDS topic name ROS 2 uses for ``key``: ``rt`` + the absolute name."""
        return "rt" + self.name(key, namespace)

    def dds_type(self, key: str) -> str:
        """The DDS type name ROS 2 uses: ``pkg::msg::dds_::Name_``."""
        package, _, message = self.type(key).split("/")
        return f"{package}::msg::dds_::{message}_"


def _need(mapping: Mapping[str, Any], key: str, where: str, source: str) -> Any:
    if key not in mapping:
        raise ConfigError("missing", source, key=f"{where}{key}")
    return mapping[key]


def _read(path: Path | None) -> tuple[dict[str, Any], str]:
    if path is None:
        ref = resources.files("pgswarm.hardware").joinpath(DEFAULT_TOPIC_MAP)
        text, source = ref.read_text(encoding="utf-8"), str(ref)
    else:
        try:
            text, source = Path(path).read_text(encoding="utf-8"), str(path)
        except OSError as exc:
            raise ConfigError(f"cannot read the topic map: {exc.strerror}", path) from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise ConfigError(f"not YAML: {exc}", source) from None
    if not isinstance(data, dict):
        raise ConfigError("the topic map must be a mapping", source)
    return data, source


def load_topic_map(path: str | Path | None = None, variants: Sequence[str] = ()) -> TopicMap:
    """Read and validate a topic map (default: the shipped one), applying ``variants`` in order.

    Raises:
        ConfigError: naming the file and key of a missing or bad entry (unknown role, a type
            not of the form ``pkg/msg/Name``, a name with a leading slash or odd characters,
            an unknown variant or a variant key that is not a topic).
    """
    data, source = _read(None if path is None else Path(path))
    raw_topics = _need(data, "topics", "", source)
    if not isinstance(raw_topics, dict) or not raw_topics:
        raise ConfigError("must map topic keys to entries", source, key="topics")
    names: dict[str, str] = {}
    entries: dict[str, tuple[str, Role]] = {}
    for key, entry in raw_topics.items():
        where = f"topics.{key}."
        if not isinstance(entry, dict):
            raise ConfigError("must be a mapping with name, type, role", source, key=where[:-1])
        names[key] = str(_need(entry, "name", where, source))
        type_ = str(_need(entry, "type", where, source))
        role = str(_need(entry, "role", where, source))
        if not _TYPE.match(type_):
            raise ConfigError(
                f"{type_!r} is not a ROS 2 type of the form pkg/msg/Name",
                source,
                key=where + "type",
            )
        if role not in _ROLES:
            raise ConfigError(f"{role!r}; valid: {choices(_ROLES)}", source, key=where + "role")
        entries[key] = (type_, role)  # type: ignore[assignment]
    known_variants = data.get("variants") or {}
    if not isinstance(known_variants, dict):
        raise ConfigError("must map variant names to topic overrides", source, key="variants")
    for variant in variants:
        if variant not in known_variants:
            raise ConfigError(
                f"no variant {variant!r}; valid: {choices(known_variants)}", source, key="variants"
            )
        for key, name in (known_variants[variant] or {}).items():
            if key not in names:
                raise ConfigError(
                    f"{key!r} is not a topic; valid: {choices(names)}",
                    source,
                    key=f"variants.{variant}.{key}",
                )
            names[key] = str(name)
    for key, name in names.items():
        if not _NAME.match(name):
            raise ConfigError(
                f"{name!r} is not a relative ROS 2 topic name (no leading slash; letters, digits, "
                "underscores between slashes)",
                source,
                key=f"topics.{key}.name",
            )
    topics = {k: Topic(k, names[k], entries[k][0], entries[k][1]) for k in names}
    return TopicMap(
        topics=topics,
        namespace=str(data.get("namespace", "locobot")).strip("/"),
        release=str(data.get("release", "")),
        source=source,
    )
