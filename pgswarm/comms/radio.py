"""A simulated short-range radio: neighbours within range hear each other's broadcasts.

Each tick an agent may :meth:`RadioPort.send` messages (broadcast) and :meth:`RadioPort.receive`
what reached it. The runner calls :meth:`Radio.deliver` once per tick, after every agent ticked,
with the positions of that tick: a message sent at tick ``t`` by an agent at ``p`` reaches every
other port within ``range_m`` of ``p`` (positions of tick ``t``), each copy independently lost
with probability ``loss``, and becomes receivable from tick ``t + 1 + delay_ticks`` on (the
receiver's next tick when ``delay_ticks`` is 0). A message in flight to a port that is removed is
dropped. Neighbour search is one vectorised (senders x ports) distance computation, or for a
few ports without loss or delay a plain-Python loop with the same arithmetic (numpy's per-call
cost dominates there). Seeded: the same sends, positions and seed give the same deliveries.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from pgswarm.errors import ConfigError

__all__ = ["Radio", "RadioPort"]

_SMALL = 12
"""Up to this many ports on the air, :meth:`Radio.deliver` runs in plain Python."""


class RadioPort:
    """One agent's radio. Made by :meth:`Radio.port`."""

    __slots__ = ("_inbox", "_outbox", "agent_id", "removed")

    def __init__(self, agent_id: str) -> None:
        self.agent_id = agent_id
        self._outbox: list[Any] = []
        self._inbox: list[Any] = []
        self.removed = False

    def send(self, msg: Any) -> None:
        """Broadcast ``msg`` to the neighbours at the next :meth:`Radio.deliver`."""
        if not self.removed:
            self._outbox.append(msg)

    def receive(self) -> list[Any]:
        """The messages that reached this port since the last call (oldest first)."""
        if not self._inbox:
            return []
        out, self._inbox = self._inbox, []
        return out


class Radio:
    """Broadcast radio over a shared medium.

    range_m: neighbour range [m]; loss: probability in [0, 1] that one copy of a message is lost;
    delay_ticks: extra latency [ticks] beyond the one-tick send/receive cycle; seed: of the loss
    draws.
    """

    def __init__(
        self, range_m: float = 1.0, loss: float = 0.0, delay_ticks: int = 0, seed: int = 0
    ) -> None:
        if not range_m > 0:
            raise ConfigError(f"radio range must be > 0 m, got {range_m!r}", key="radio.range_m")
        if not 0.0 <= loss <= 1.0:
            raise ConfigError(f"radio loss must be in [0, 1], got {loss!r}", key="radio.loss")
        if isinstance(delay_ticks, bool) or not isinstance(delay_ticks, int) or delay_ticks < 0:
            raise ConfigError(
                f"radio delay must be a non-negative integer of ticks, got {delay_ticks!r}",
                key="radio.delay_ticks",
            )
        self.range_m = float(range_m)
        self.loss = float(loss)
        self.delay_ticks = delay_ticks
        self._rng = np.random.default_rng(seed)
        self._ports: dict[str, RadioPort] = {}
        self._pending: dict[int, list[tuple[RadioPort, Any]]] = {}
        self.sent = 0
        """Copies handed to receivers' queues so far (after loss)."""
        self.lost = 0
        """Copies lost so far."""

    def port(self, agent_id: str) -> RadioPort:
        """The port of ``agent_id`` (made on first use; a removed id gets a fresh port)."""
        port = self._ports.get(agent_id)
        if port is None:
            port = self._ports[agent_id] = RadioPort(agent_id)
        return port

    def remove(self, agent_id: str) -> None:
        """Take an agent off the air: its queued and in-flight messages are dropped."""
        port = self._ports.pop(agent_id, None)
        if port is not None:
            port.removed = True
            port._outbox.clear()
            port._inbox.clear()

    def deliver(self, positions: Mapping[str, tuple[float, float]], now: int) -> None:
        """Move this tick's broadcasts to the neighbours' queues.

        positions: agent id -> (x, y) [m] for the agents on the air this tick; a port without a
        position neither sends (its outbox is discarded) nor receives. now: the tick [ticks].
        """
        ports = [p for p in self._ports.values() if p.agent_id in positions]
        senders: list[int] = []
        for i, p in enumerate(ports):
            if p._outbox:
                senders.append(i)
        if len(ports) != len(self._ports):
            for p in self._ports.values():
                if p.agent_id not in positions:
                    p._outbox.clear()
        if senders and len(ports) <= _SMALL and self.loss == 0.0 and self.delay_ticks == 0:
            self._deliver_small(ports, senders, positions)
        elif senders:
            xy = np.array([positions[p.agent_id] for p in ports], dtype=float).reshape(-1, 2)
            src = xy[senders]
            dx = src[:, None, 0] - xy[None, :, 0]
            dy = src[:, None, 1] - xy[None, :, 1]
            near = dx * dx + dy * dy <= self.range_m * self.range_m
            near[np.arange(len(senders)), senders] = False
            due = now + 1 + self.delay_ticks
            queue: list[tuple[RadioPort, Any]] = []
            if self.loss > 0.0:
                # One draw per message copy, in (sender, receiver, message) order.
                rows, cols = np.nonzero(near)
                sizes = np.array([len(ports[s]._outbox) for s in senders])[rows]
                keep = (self._rng.random(int(sizes.sum())) >= self.loss).tolist()
                k = 0
                for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
                    target = ports[c]
                    for msg in ports[senders[r]]._outbox:
                        if keep[k]:
                            queue.append((target, msg))
                        else:
                            self.lost += 1
                        k += 1
            elif self.delay_ticks == 0:
                # The common case: straight into the inboxes (same order as via the queue).
                outboxes = [ports[s]._outbox for s in senders]
                inboxes = [p._inbox for p in ports]
                if all(len(box) == 1 for box in outboxes):
                    # One message per sender (an agent's one broadcast a tick): per receiver,
                    # its senders' messages in sender order, as the loop below delivers them.
                    msgs = [box[0] for box in outboxes]
                    # receiver-major, senders ascending; when every port sends, near is
                    # symmetric (exactly: the squared offsets are the same both ways), so
                    # its own (contiguous) nonzero gives the same pairs.
                    got, heard = np.nonzero(near if len(senders) == len(ports) else near.T)
                    per = np.bincount(got, minlength=len(ports)).tolist()
                    order = heard.tolist()
                    k = 0
                    for c, m in enumerate(per):
                        if m:
                            inboxes[c].extend([msgs[r] for r in order[k : k + m]])
                            k += m
                    self.sent += k
                else:
                    rows, cols = np.nonzero(near)
                    n = 0
                    for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
                        box = outboxes[r]
                        inboxes[c].extend(box)
                        n += len(box)
                    self.sent += n
            else:
                rows, cols = np.nonzero(near)
                outboxes = [ports[s]._outbox for s in senders]
                for r, c in zip(rows.tolist(), cols.tolist(), strict=True):
                    target = ports[c]
                    for msg in outboxes[r]:
                        queue.append((target, msg))
            for i in senders:
                ports[i]._outbox = []
            if queue:
                self._pending.setdefault(due, []).extend(queue)
        if self._pending:
            ready = [t for t in self._pending if t <= now + 1]
            for tick in sorted(ready):
                for target, msg in self._pending.pop(tick):
                    if not target.removed:
                        target._inbox.append(msg)
                        self.sent += 1

    def _deliver_small(
        self,
        ports: list[RadioPort],
        senders: list[int],
        positions: Mapping[str, tuple[float, float]],
    ) -> None:
        """:meth:`deliver` without loss or delay for a few ports, in plain Python (numpy's
        per-call cost dominates there): per receiver in port order, the messages of the
        senders within range in sender order, oldest first; the same squared-distance test
        as the vectorised path, so the same deliveries."""
        r2 = self.range_m * self.range_m
        xy = [positions[p.agent_id] for p in ports]
        boxes = [(i, xy[i][0], xy[i][1], ports[i]._outbox) for i in senders]
        n = 0
        for c, port in enumerate(ports):
            x, y = xy[c]
            inbox = port._inbox
            for i, sx, sy, box in boxes:
                if i != c:
                    dx = sx - x
                    dy = sy - y
                    if dx * dx + dy * dy <= r2:
                        inbox.extend(box)
                        n += len(box)
        self.sent += n
        for i in senders:
            ports[i]._outbox = []
