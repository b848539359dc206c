"""TransmitTokens / ReceiveTokens: what an agent broadcasts and how it merges what it hears.

A :class:`Message` carries the sender's current epoch (with the parent records its counts
inherit from), its token :data:`~pgswarm.executive.tokens.Digest`, and at most ``max_tokens``
tokens:

1. *push*: tokens the sender learned (or made) since its previous message, so news spreads one
   hop per tick;
2. *anti-entropy*: if room is left, tokens that a recently heard neighbour lacks according to
   that neighbour's last digest (a late joiner, a neighbour that lost a message).

So a message's size is bounded by ``max_tokens`` plus the digest (one entry per origin agent
ever heard of) plus the epoch records, whatever the length of the history. Nothing is resent
once the neighbours' digests show they hold it. A message with nothing new reuses the previous
message object (no allocation on the quiet path).
"""

from __future__ import annotations

import zlib
from collections.abc import Iterable
from dataclasses import dataclass

from pgswarm.comms.sensor import SensorReading
from pgswarm.executive.epochs import EpochRecord
from pgswarm.executive.tokens import Digest, Token, TokenSet

__all__ = ["Gossip", "Message"]

_NONE: tuple[int, frozenset[int]] = (0, frozenset())


@dataclass(frozen=True, eq=False)
class Message:
    """One broadcast.

    sender: agent id; epochs: the sender's current epoch first, then the ancestors its counts
    inherit from; digest: the sender's token digest (a snapshot); tokens: at most the sender's
    ``max_tokens``; reading: the newest external sensor report the sender knows of (state
    information relayed like tokens, so a report heard by one agent reaches all); total: how
    many tokens the sender holds.
    """

    sender: str
    epochs: tuple[EpochRecord, ...]
    digest: Digest
    tokens: tuple[Token, ...]
    reading: SensorReading | None = None
    total: int = 0

    def size(self) -> int:
        """Entries carried: tokens + digest entries (+ gap serials) + epochs + sensor counts."""
        return (
            len(self.tokens)
            + sum(1 + len(extra) for _, extra in self.digest.values())
            + len(self.epochs)
            + (0 if self.reading is None else len(self.reading.counts))
        )


class Gossip:
    """The token-exchange state of one agent.

    tokens: the agent's token set (shared with the agent); max_tokens: tokens per message;
    peer_timeout: a neighbour not heard for this long is forgotten [ticks]; resend_after: the
    least time between two repairs for one neighbour [ticks]; repair_every: period of the
    anti-entropy scan [ticks].
    """

    def __init__(
        self,
        agent_id: str,
        tokens: TokenSet,
        max_tokens: int = 32,
        peer_timeout: int = 20,
        resend_after: int = 3,
        repair_every: int = 4,
    ) -> None:
        self.agent_id = agent_id
        self.tokens = tokens
        self.max_tokens = max_tokens
        self.peer_timeout = peer_timeout
        self.resend_after = resend_after
        self.repair_every = repair_every
        self._fresh: list[Token] = []
        self._peers: dict[str, tuple[Digest, int, int]] = {}
        self._missing_cache: dict[str, tuple[Digest, int, list[Token]]] = {}
        self._repaired: dict[str, int] = {}
        self._last: Message | None = None
        self._last_prune = 0
        self._offset = zlib.crc32(agent_id.encode())

    def note(self, token: Token) -> None:
        """A token new to this agent (its own or heard): push it in the next message."""
        if len(self._fresh) < self.max_tokens:
            self._fresh.append(token)

    def outgoing(
        self, epochs: tuple[EpochRecord, ...], now: int, reading: SensorReading | None = None
    ) -> Message:
        """The message to broadcast this tick.

        epochs: the current epoch record first, then the ancestors its counts inherit from;
        reading: the newest sensor report known (or None).
        Anti-entropy runs every ``repair_every`` ticks (staggered between agents) for the
        neighbours heard in the previous tick (probably still in range), each at most every
        ``resend_after`` ticks (a neighbour's digest reaches us two ticks after it received
        what we sent).
        """
        batch = self._fresh
        self._fresh = []
        if now - self._last_prune > self.peer_timeout:
            self._last_prune = now
            for p in [
                p for p, (_, heard, _) in self._peers.items() if now - heard > self.peer_timeout
            ]:
                del self._peers[p]
                self._missing_cache.pop(p, None)
                self._repaired.pop(p, None)
        version = self.tokens.version
        phase = now + self._offset
        due = phase % self.repair_every == 0
        # Every 4th scan compares digests in full; the others skip neighbours that hold all
        # our own tokens and at least as many tokens as we do (cheap, and almost always right).
        full = due and (phase // self.repair_every) % 4 == 0
        if due and len(batch) < self.max_tokens and self._peers:
            me = self.agent_id
            own = self.tokens.held_by(me)
            extra: list[Token] = []
            room = self.max_tokens - len(batch)
            for peer, (digest, heard, total) in self._peers.items():
                if now - heard > 1:
                    continue  # not heard last tick: probably out of range now
                if not full and total >= version and digest.get(me, _NONE)[0] >= own:
                    continue
                if now - self._repaired.get(peer, -self.resend_after) < self.resend_after:
                    continue
                cached = self._missing_cache.get(peer)
                if cached is not None and cached[0] is digest and cached[1] == version:
                    missing = cached[2]
                else:
                    missing = self.tokens.missing(digest, self.max_tokens, start=now + self._offset)
                    self._missing_cache[peer] = (digest, version, missing)
                if missing:
                    self._repaired[peer] = now
                    extra.extend(missing)
                    if len(extra) >= room:
                        break
            if extra:
                seen = set(batch)
                for t in extra:
                    if t not in seen:
                        seen.add(t)
                        batch.append(t)
                        if len(batch) >= self.max_tokens:
                            break
        digest = self.tokens.digest()
        last = self._last
        if (
            not batch
            and last is not None
            and not last.tokens
            and last.digest is digest
            and last.epochs is epochs
            and last.reading is reading
        ):
            return last
        msg = Message(self.agent_id, epochs, digest, tuple(batch), reading, version)
        self._last = msg
        return msg

    def incoming(self, msg: Message, now: int) -> list[Token]:
        """Merge a received message's tokens; returns those new to this agent."""
        return self.incoming_all((msg,), now)

    def incoming_all(self, msgs: Iterable[object], now: int) -> list[Token]:
        """Merge every :class:`Message` among ``msgs`` (others are ignored); the new tokens."""
        peers = self._peers
        me = self.agent_id
        new: list[Token] = []
        for msg in msgs:
            if not isinstance(msg, Message):
                continue
            sender = msg.sender
            if sender != me:
                peers[sender] = (msg.digest, now, msg.total)
            if msg.tokens:
                fresh = self.tokens.update(msg.tokens)
                if fresh:
                    for t in fresh:
                        self.note(t)
                    new.extend(fresh)
        return new
