"""One DDS participant with ROS 2-named topics: the only place pgswarm opens Cyclone DDS.

:class:`DdsNode` joins a domain with a Cyclone DDS XML configuration (the fleet's file, or
:func:`loopback_config` for one machine), and makes writers and readers by ROS 2 topic name and
message type (``/locobot1/mobile_base/cmd_vel``, ``geometry_msgs/msg/Twist`` -> DDS topic
``rt/locobot1/mobile_base/cmd_vel`` of type ``geometry_msgs::msg::dds_::Twist_``). QoS follows
ROS 2's defaults: reliable, volatile, keep-last ``depth`` (10). ``cyclonedds`` is imported when
a node is made, never at module import.
"""

from __future__ import annotations

import threading
from pathlib import Path
from typing import Any

from pgswarm.errors import ConfigError
from pgswarm.hardware.ros_types import ros_type

__all__ = ["DdsNode", "loopback_config", "take"]

_DOMAINS: dict[int, tuple[str, Any]] = {}
_LOCK = threading.Lock()


def loopback_config() -> str:
    """A Cyclone DDS configuration for one machine: loopback interface, no multicast,
    unicast discovery to 127.0.0.1 (the same as hardware/dds/cyclonedds_loopback.xml)."""
    return (
        '<CycloneDDS xmlns="https://cdds.io/config"><Domain Id="any"><General><Interfaces>'
        '<NetworkInterface address="127.0.0.1"/></Interfaces><AllowMulticast>false'
        "</AllowMulticast></General><Discovery><ParticipantIndex>auto</ParticipantIndex>"
        "<MaxAutoParticipantIndex>40</MaxAutoParticipantIndex><Peers>"
        '<Peer address="127.0.0.1"/></Peers></Discovery></Domain></CycloneDDS>'
    )


def take(reader: Any, n: int = 256) -> list[Any]:
    """Up to ``n`` samples off ``reader``, oldest first, without the "invalid samples" DDS
    hands out when a writer goes away (they carry no data)."""
    from cyclonedds.internal import InvalidSample

    return [s for s in reader.take(N=n) if not isinstance(s, InvalidSample)]


def _domain(domain_id: int, xml: str) -> None:
    """Open domain ``domain_id`` with ``xml`` once per process (a second, different config for
    the same domain is refused: Cyclone keeps the first)."""
    from cyclonedds.domain import Domain

    with _LOCK:
        known = _DOMAINS.get(domain_id)
        if known is None:
            _DOMAINS[domain_id] = (xml, Domain(domain_id, xml))
        elif known[0] != xml:
            raise ConfigError(
                f"DDS domain {domain_id} is already open in this process with another "
                "configuration",
                key="network.dds_config",
            )


class DdsNode:
    """A DDS participant.

    domain_id: the DDS domain (ROS_DOMAIN_ID); config: a Cyclone DDS XML file, the XML text
    itself, or None for :func:`loopback_config`.
    """

    def __init__(self, domain_id: int, config: str | Path | None = None):
        if isinstance(domain_id, bool) or not 0 <= int(domain_id) <= 232:
            raise ConfigError(f"must be 0..232, got {domain_id!r}", key="network.domain_id")
        if config is None:
            xml = loopback_config()
        elif isinstance(config, Path) or not str(config).lstrip().startswith("<"):
            try:
                xml = Path(config).read_text(encoding="utf-8")
            except OSError as exc:
                raise ConfigError(
                    f"cannot read the DDS configuration: {exc.strerror}", Path(config)
                ) from None
        else:
            xml = str(config)
        from cyclonedds.domain import DomainParticipant

        _domain(int(domain_id), xml)
        self.domain_id = int(domain_id)
        self.participant = DomainParticipant(self.domain_id)
        self._topics: dict[str, Any] = {}

    def _topic(self, name: str, ros_name: str) -> Any:
        from cyclonedds.topic import Topic

        if not name.startswith("/"):
            raise ConfigError(f"topic {name!r} must be absolute (start with '/')", key="topic")
        dds_name = "rt" + name
        topic = self._topics.get(dds_name)
        if topic is None:
            topic = self._topics[dds_name] = Topic(self.participant, dds_name, ros_type(ros_name))
        return topic

    def _qos(self, depth: int, reliable: bool) -> Any:
        from cyclonedds.core import Policy, Qos
        from cyclonedds.util import duration

        rel = (
            Policy.Reliability.Reliable(duration(seconds=1))
            if reliable
            else Policy.Reliability.BestEffort
        )
        history = Policy.History.KeepAll if depth <= 0 else Policy.History.KeepLast(depth)
        return Qos(rel, Policy.Durability.Volatile, history)

    def writer(self, name: str, ros_name: str, depth: int = 10, reliable: bool = True) -> Any:
        """A DataWriter of ``ros_name`` on the ROS 2 topic ``name`` (absolute)."""
        from cyclonedds.pub import DataWriter

        return DataWriter(self.participant, self._topic(name, ros_name), self._qos(depth, reliable))

    def reader(
        self, name: str, ros_name: str, depth: int = 10, reliable: bool = True, listener: Any = None
    ) -> Any:
        """A DataReader of ``ros_name`` on the ROS 2 topic ``name``; depth 0: keep all."""
        from cyclonedds.sub import DataReader

        return DataReader(
            self.participant, self._topic(name, ros_name), self._qos(depth, reliable), listener
        )
