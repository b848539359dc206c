"""The swarm's token topic: authenticated packets (:mod:`pgswarm.comms.secure`) over DDS.

Every agent of a fleet publishes its packets on the fleet's ``network.token_topic`` as
``std_msgs/msg/UInt8MultiArray`` (the packet in ``data``; a ROS 2 node can record or relay them
but, without the fleet key, cannot forge one) and reads everyone's. :class:`DdsTransport` is the
:class:`pgswarm.comms.secure.Transport` a :class:`~pgswarm.comms.secure.SecurePort` sends
through. Reliable, keep-last 64 per writer: a burst of a tick's packets is not lost, and an
agent that falls behind loses the oldest packets first (gossip repairs what is lost).
"""

from __future__ import annotations

from pgswarm.comms.secure import Limits
from pgswarm.hardware.dds import DdsNode, take
from pgswarm.hardware.ros_types import ros_types

__all__ = ["TOKEN_TYPE", "DdsTransport"]

TOKEN_TYPE = "std_msgs/msg/UInt8MultiArray"


class DdsTransport:
    """Packets on the ROS 2 topic ``/<topic>`` of ``node``; bytes over ``limits.max_packet``
    are neither sent nor handed on (they count in :attr:`dropped_oversized`)."""

    def __init__(self, node: DdsNode, topic: str, limits: Limits | None = None, depth: int = 64):
        name = "/" + topic.strip("/")
        self.limits = limits or Limits()
        self._writer = node.writer(name, TOKEN_TYPE, depth=depth)
        self._reader = node.reader(name, TOKEN_TYPE, depth=depth)
        self._T = ros_types()
        self.dropped_oversized = 0

    def publish(self, data: bytes) -> None:
        """Send one packet."""
        if len(data) > self.limits.max_packet:
            self.dropped_oversized += 1
            return
        self._writer.write(self._T.UInt8MultiArray(data=bytes(data)))

    def poll(self) -> list[bytes]:
        """Packets that arrived since the last call (oldest first; our own included: the
        codec drops those)."""
        out: list[bytes] = []
        while True:
            batch = take(self._reader, 256)
            if not batch:
                return out
            for msg in batch:
                data = getattr(msg, "data", None)
                if data is not None and len(data) <= self.limits.max_packet:
                    out.append(bytes(data))
                else:
                    self.dropped_oversized += 1
