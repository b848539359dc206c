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

Cost: every message carries the sender's token-set :attr:`~TokenSet.fingerprint`. A neighbour
whose fingerprint equals ours holds exactly our tokens: it gets no repair, and a received message
whose fingerprint equals ours is not decoded (in a settled swarm that is almost every message).
The neighbours heard in the previous tick are simply that tick's
received messages: no per-peer table is kept.
"""

from __future__ import annotations

import zlib
from collections.abc import Iterable
from dataclasses import dataclass

from pgswarm.comms.sensor import SensorReading
from pgswarm.executive.epochs import EpochRecord, is_newer
from pgswarm.executive.tokens import Digest, Token, TokenSet

__all__ = ["Gossip", "Message"]

_NONE: tuple[int, frozenset[int]] = (0, frozenset())


@dataclass(frozen=True, eq=False, slots=True)
class Message:
    """One broadcast.

    sender: agent id; epochs: the sender's current epoch first, then the ancestors its counts
    inherit from; digest: the sender's token digest (a snapshot); tokens: at most the sender's
    ``max_tokens``; reading: the newest external sensor report the sender knows of (state
    information relayed like tokens, so a report heard by one agent reaches all); total: how
    many tokens the sender holds; fingerprint: the sender's :attr:`TokenSet.fingerprint`
    (None: unknown, never equal to a receiver's).
    """

    sender: str
    epochs: tuple[EpochRecord, ...]
    digest: Digest
    tokens: tuple[Token, ...]
    reading: SensorReading | None = None
    total: int = 0
    fingerprint: int | None = None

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
    peer_timeout: how often the per-neighbour repair times are pruned [ticks]; resend_after:
    the least time between two repairs for one neighbour [ticks]; repair_every: period of the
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
        self._heard: list[object] = []  # the messages received at tick _heard_at
        self._heard_at = -(10**9)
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
        neighbours heard in the previous tick (probably still in range) whose fingerprint
        differs from ours, each at most every ``resend_after`` ticks (a neighbour's digest
        reaches us two ticks after it received what we sent).
        """
        batch = self._fresh
        tokens = self.tokens
        phase = now + self._offset
        repair = phase % self.repair_every == 0 and now - self._heard_at <= 1
        last = self._last
        if not batch and not repair:
            if (
                last is not None
                and not last.tokens
                and last.total == tokens.version  # the same set, so the same digest
                and last.epochs is epochs
                and last.reading is reading
            ):
                return last  # the quiet path: nothing new, no repair due
        else:
            self._fresh = []
            if repair and len(batch) < self.max_tokens:
                self._repair(batch, now, phase)
        digest = tokens.digest()
        if (
            not batch
            and last is not None
            and not last.tokens
            and last.digest is digest
            and last.epochs is epochs
            and last.reading is reading
        ):
            return last
        msg = Message(
            self.agent_id, epochs, digest, tuple(batch), reading, tokens.version, tokens.fingerprint
        )
        self._last = msg
        return msg

    def _repair(self, batch: list[Token], now: int, phase: int) -> None:
        """Anti-entropy: append to ``batch`` what last tick's neighbours lack (their digests)."""
        tokens = self.tokens
        mine = tokens.fingerprint
        version = tokens.version
        me = self.agent_id
        repaired = self._repaired
        if now - self._last_prune > self.peer_timeout:
            self._last_prune = now
            for p in [p for p, t in repaired.items() if now - t > self.resend_after]:
                del repaired[p]
                self._missing_cache.pop(p, None)
        # Every 4th scan compares digests in full; the others skip neighbours that hold all
        # our own tokens and at least as many tokens as we do (cheap, and almost always right).
        full = (phase // self.repair_every) % 4 == 0
        own = -1
        extra: list[Token] = []
        room = self.max_tokens - len(batch)
        for msg in self._heard:
            if not isinstance(msg, Message) or msg.fingerprint == mine or msg.sender == me:
                continue  # holds exactly what we hold
            peer = msg.sender
            digest = msg.digest
            if not full:
                if own < 0:
                    own = tokens.held_by(me)
                if msg.total >= version and digest.get(me, _NONE)[0] >= own:
                    continue
            if now - repaired.get(peer, -self.resend_after) < self.resend_after:
                continue
            cached = self._missing_cache.get(peer)
            if cached is not None and cached[0] is digest and cached[1] == version:
                missing = cached[2]
            else:
                missing = tokens.missing(digest, self.max_tokens, start=phase)
                self._missing_cache[peer] = (digest, version, missing)
            if missing:
                repaired[peer] = now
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

    def incoming(self, msg: Message, now: int) -> list[Token]:
        """Merge a received message's tokens; returns those new to this agent."""
        return self.incoming_all((msg,), now)

    def incoming_all(self, msgs: Iterable[object], now: int) -> list[Token]:
        """Merge every :class:`Message` among ``msgs`` (others are ignored); the new tokens.

        The messages are remembered as this tick's neighbours (for the next repair scan).
        Messages whose fingerprint equals ours are not decoded (their tokens are all ours).
        """
        if now != self._heard_at:
            self._heard = list(msgs)
            self._heard_at = now
        else:
            self._heard.extend(msgs)
        tokens = self.tokens
        new: list[Token] = []
        for msg in msgs:
            if not isinstance(msg, Message) or not msg.tokens:
                continue
            if msg.fingerprint == tokens.fingerprint:
                continue
            fresh = tokens.update(msg.tokens)
            if fresh:
                for t in fresh:
                    self.note(t)
                new.extend(fresh)
        return new

    def receive(
        self, msgs: list[object], now: int, current: EpochRecord, reading_time: int
    ) -> tuple[list[Token], Message | None, SensorReading | None]:
        """:meth:`incoming_all` plus what the agent needs from the same messages, in one pass.

        current: the agent's epoch; reading_time: time [ticks] of the newest report it has
        seen. Returns (the new tokens, the message whose head epoch is the newest of all heard
        and newer than ``current`` (or None), the newest report newer than ``reading_time``
        (or None)).
        """
        if now != self._heard_at:
            self._heard = list(msgs)
            self._heard_at = now
        else:
            self._heard.extend(msgs)
        tokens = self.tokens
        new: list[Token] = []
        best = current
        best_msg: Message | None = None
        newest: SensorReading | None = None
        for msg in msgs:
            if not isinstance(msg, Message):
                continue
            if msg.tokens and msg.fingerprint != tokens.fingerprint:
                fresh = tokens.update(msg.tokens)
                if fresh:
                    for t in fresh:
                        self.note(t)
                    new.extend(fresh)
            reading = msg.reading
            if reading is not None and reading.time > reading_time:
                newest, reading_time = reading, reading.time
            epochs = msg.epochs
            if epochs:
                head = epochs[0]
                if head is not best and head.id != best.id and is_newer(head, best):
                    best, best_msg = head, msg
        return new, best_msg, newest
