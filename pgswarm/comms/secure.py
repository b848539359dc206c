"""Authenticated token messages: a bounded binary encoding of gossip messages with HMAC-SHA256.

On hardware the executive's :class:`pgswarm.executive.gossip.Message` travels between agent
processes as bytes (a DDS topic; see :mod:`pgswarm.hardware.token_link`). This module turns a
message into a *packet* and back, and decides which packets to believe:

packet = header | body | tag
    header: magic ``b"PGS1"`` (4 B), format version (1 B), sender id (1 B length + UTF-8, at
    most :attr:`Limits.max_id`), counter (uint64, per sender, strictly increasing), body length
    (uint32); body: the message (below); tag: HMAC-SHA256 (32 B) of header + body under the
    fleet key. Little-endian throughout.
body
    optional pose (x [m], y [m], yaw [rad], stamp [s]: the sender's estimate, for neighbours'
    avoidance, as the twin's radio plays it), the epochs (id, depth, parent, the state's atoms,
    inherited actions, sensed_at, created_at), the digest (origin, prefix, gap serials), the
    tokens, the optional sensor reading (a kind byte: 0 none, 1 the external sensor's, 2 a
    robot's own view of a row; then time and counts), the total and the fingerprint. Every count
    and string has a stated bound (:class:`Limits`); a packet is at most
    :attr:`Limits.max_packet` bytes.

A receiver (:class:`SecureCodec.decode`) drops, and counts in :attr:`SecureCodec.stats`:
``oversized`` (over the packet bound), ``truncated`` (shorter than a header and tag, or than the
lengths it states), ``malformed`` (bad magic or version, bad UTF-8, a count beyond its bound,
trailing bytes, an authenticated body that does not parse), ``forged`` (tag mismatch: no key, a
wrong key, or any altered byte), ``replayed`` (counter not above the last one accepted from that
sender), ``rate_limited`` (a sender beyond :attr:`Limits.rate` packets/s, burst
:attr:`Limits.burst`), ``own`` (our own packets echoed back), ``peers_full`` (a new sender when
:attr:`Limits.max_peers` are already tracked). It never raises on any input. The tag is checked
before any body parsing, and per-sender state is made only for authenticated senders, so a
forger can neither crash a decoder nor fill its tables.

The key is the fleet's shared secret (:func:`load_key`, a file named in the fleet config, never
in the repository): it authenticates *membership of the fleet*, not which robot sent a packet
(every member can sign as any id). Counters start at the sender's wall clock in microseconds,
so a restarted agent's packets still count up past its earlier ones.
"""

from __future__ import annotations

import hashlib
import hmac
import math
import os
import struct
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from pgswarm.comms.sensor import SensorReading
from pgswarm.errors import ConfigError
from pgswarm.executive.epochs import EpochRecord
from pgswarm.executive.gossip import Message
from pgswarm.executive.tokens import Token
from pgswarm.planning import Atom

__all__ = [
    "DROP_REASONS",
    "KEY_BYTES",
    "MAGIC",
    "TAG_BYTES",
    "Limits",
    "Packet",
    "SecureCodec",
    "SecurePort",
    "Transport",
    "load_key",
    "write_key",
]

MAGIC = b"PGS1"
VERSION = 1
TAG_BYTES = 32
"""HMAC-SHA256 tag length [B]."""
KEY_BYTES = 32
"""Least fleet key length [B] (256 bits, the hash's block strength)."""
DROP_REASONS = (
    "oversized",
    "truncated",
    "malformed",
    "forged",
    "replayed",
    "rate_limited",
    "own",
    "peers_full",
)
"""Why :meth:`SecureCodec.decode` drops a packet (the keys of ``stats`` besides ``accepted``)."""

_HEAD_MIN = len(MAGIC) + 1 + 1 + 8 + 4  # magic, version, id length, counter, body length


@dataclass(frozen=True)
class Limits:
    """Bounds of the encoding and of what a receiver accepts."""

    max_packet: int = 32768
    """Largest packet [B] (header + body + tag)."""
    max_id: int = 64
    """Longest agent id / epoch id / name [B of UTF-8]."""
    max_text: int = 256
    """Longest action or atom text part [B]."""
    max_tokens: int = 64
    """Most tokens in one packet (the executive sends at most 32)."""
    max_epochs: int = 32
    """Most epoch records in one packet."""
    max_atoms: int = 1024
    """Most atoms in one epoch's state."""
    max_args: int = 16
    """Most arguments of one atom."""
    max_inherit: int = 256
    """Most inherited actions of one epoch."""
    max_digest: int = 4096
    """Most digest entries (origin agents)."""
    max_gaps: int = 256
    """Most gap serials of one digest entry."""
    max_counts: int = 1024
    """Most (area, colour) counts of a sensor reading."""
    rate: float = 50.0
    """Packets per second accepted from one sender (token bucket refill) [1/s]."""
    burst: float = 100.0
    """Token bucket depth: packets a sender may send at once."""
    max_peers: int = 1024
    """Most senders tracked (replay counters, buckets)."""

    def __post_init__(self) -> None:
        for name in (
            "max_id",
            "max_text",
            "max_tokens",
            "max_epochs",
            "max_atoms",
            "max_args",
            "max_inherit",
            "max_digest",
            "max_gaps",
            "max_counts",
        ):
            if not 0 < getattr(self, name) <= 0xFFFF:
                raise ConfigError("must be in 1..65535 (a 16-bit count)", key=f"limits.{name}")


@dataclass(frozen=True)
class Packet:
    """A decoded, authenticated packet: sender id, its counter, the gossip message, and the
    sender's pose estimate (x [m], y [m], yaw [rad], stamp [s]) or None."""

    sender: str
    counter: int
    message: Message
    pose: tuple[float, float, float, float] | None


class _DropError(Exception):
    """Internal: the reason a packet is dropped."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


def load_key(path: str | Path) -> bytes:
    """The fleet key: the bytes of file ``path`` (surrounding whitespace stripped; a hex text
    of 64+ digits is decoded). Raises :class:`ConfigError` naming the file when it cannot be
    read, is shorter than :data:`KEY_BYTES`, or is readable by other users."""
    p = Path(path)
    try:
        raw = p.read_bytes()
        mode = p.stat().st_mode
    except OSError as exc:
        raise ConfigError(f"cannot read the fleet key: {exc.strerror}", p) from None
    if mode & 0o077:
        raise ConfigError(
            f"the fleet key is readable by other users (mode {mode & 0o777:o}); chmod 600 it", p
        )
    text = raw.strip()
    try:
        if len(text) >= 2 * KEY_BYTES and all(chr(c) in "0123456789abcdefABCDEF" for c in text):
            text = bytes.fromhex(text.decode())
    except ValueError:
        pass
    if len(text) < KEY_BYTES:
        raise ConfigError(f"the fleet key has {len(text)} bytes, needs at least {KEY_BYTES}", p)
    return bytes(text)


def write_key(path: str | Path) -> Path:
    """Make a fresh random fleet key file (hex, mode 600) at ``path`` (its folder made, mode
    700); refuses to overwrite (FileExistsError)."""
    p = Path(path)
    p.parent.mkdir(mode=0o700, parents=True, exist_ok=True)
    fd = os.open(p, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    with os.fdopen(fd, "w") as f:
        f.write(os.urandom(KEY_BYTES).hex() + "\n")
    return p


# ------------------------------------------------------------------------------ writing


class _Writer:
    __slots__ = ("limits", "parts")

    def __init__(self, limits: Limits):
        self.parts: list[bytes] = []
        self.limits = limits

    def u8(self, v: int) -> None:
        self.parts.append(struct.pack("<B", v))

    def u16(self, v: int) -> None:
        self.parts.append(struct.pack("<H", v))

    def u32(self, v: int) -> None:
        self.parts.append(struct.pack("<I", v))

    def i64(self, v: int) -> None:
        self.parts.append(struct.pack("<q", v))

    def u64(self, v: int) -> None:
        self.parts.append(struct.pack("<Q", v))

    def f64(self, v: float) -> None:
        self.parts.append(struct.pack("<d", v))

    def text(self, s: str, bound: int) -> None:
        b = s.encode("utf-8")
        if len(b) > bound or len(b) > 0xFFFF:
            raise ConfigError(f"text {s[:40]!r} is longer than {bound} bytes", key="secure")
        self.u16(len(b))
        self.parts.append(b)

    def count(self, n: int, bound: int, what: str) -> None:
        if n > bound:
            raise ConfigError(f"{n} {what} exceed the packet bound {bound}", key="secure")
        self.u16(n)


def _encode_body(
    msg: Message, pose: tuple[float, float, float, float] | None, lim: Limits
) -> bytes:
    w = _Writer(lim)
    if pose is None:
        w.u8(0)
    else:
        w.u8(1)
        for v in pose:
            w.f64(float(v))
    w.count(len(msg.epochs), lim.max_epochs, "epochs")
    for e in msg.epochs:
        w.text(e.id, lim.max_id)
        w.u32(e.depth)
        w.u8(0 if e.parent is None else 1)
        if e.parent is not None:
            w.text(e.parent, lim.max_id)
        w.count(len(e.state), lim.max_atoms, "atoms")
        for atom in sorted(e.state):
            w.text(atom.predicate, lim.max_text)
            w.count(len(atom.args), lim.max_args, "atom arguments")
            for a in atom.args:
                w.text(a, lim.max_text)
        w.count(len(e.inherit), lim.max_inherit, "inherited actions")
        for a in sorted(e.inherit):
            w.text(a, lim.max_text)
        w.i64(e.sensed_at)
        w.i64(e.created_at)
    w.count(len(msg.digest), lim.max_digest, "digest entries")
    for origin, (prefix, gaps) in msg.digest.items():
        w.text(origin, lim.max_id)
        w.u32(prefix)
        w.count(len(gaps), lim.max_gaps, "gap serials")
        for s in sorted(gaps):
            w.u32(s)
    w.count(len(msg.tokens), lim.max_tokens, "tokens")
    for t in msg.tokens:
        w.text(t.agent, lim.max_id)
        w.u32(t.serial)
        w.text(t.epoch, lim.max_id)
        w.text(t.action, lim.max_text)
        w.u32(t.observed)
        w.u8(1 if t.removal else 0)
        w.u32(t.seen_removals)
    if msg.reading is None:
        w.u8(0)
    else:
        w.u8(2 if msg.reading.by_robot else 1)  # 2: a robot's own view (SensorReading.by_robot)
        w.i64(msg.reading.time)
        w.count(len(msg.reading.counts), lim.max_counts, "sensor counts")
        for (area, colour), n in sorted(msg.reading.counts.items()):
            w.text(area, lim.max_id)
            w.text(colour, lim.max_id)
            w.i64(int(n))
    w.u64(msg.total)
    if msg.fingerprint is None:
        w.u8(0)
    else:
        w.u8(1)
        w.u64(msg.fingerprint)
    return b"".join(w.parts)


# ------------------------------------------------------------------------------ reading


class _Reader:
    __slots__ = ("data", "limits", "pos")

    def __init__(self, data: bytes, limits: Limits):
        self.data = data
        self.pos = 0
        self.limits = limits

    def take(self, n: int) -> bytes:
        end = self.pos + n
        if end > len(self.data):
            raise _DropError("malformed")  # inside an authenticated body: lengths that lie
        out = self.data[self.pos : end]
        self.pos = end
        return out

    def u8(self) -> int:
        return int(self.take(1)[0])

    def u16(self) -> int:
        return int(struct.unpack("<H", self.take(2))[0])

    def u32(self) -> int:
        return int(struct.unpack("<I", self.take(4))[0])

    def i64(self) -> int:
        return int(struct.unpack("<q", self.take(8))[0])

    def u64(self) -> int:
        return int(struct.unpack("<Q", self.take(8))[0])

    def f64(self) -> float:
        v = float(struct.unpack("<d", self.take(8))[0])
        if not math.isfinite(v):
            raise _DropError("malformed")
        return v

    def flag(self) -> bool:
        v = self.u8()
        if v > 1:
            raise _DropError("malformed")
        return v == 1

    def text(self, bound: int) -> str:
        n = self.u16()
        if n > bound:
            raise _DropError("malformed")
        try:
            return self.take(n).decode("utf-8")
        except UnicodeDecodeError:
            raise _DropError("malformed") from None

    def count(self, bound: int) -> int:
        n = self.u16()
        if n > bound:
            raise _DropError("malformed")
        return n


def _decode_body(
    sender: str, body: bytes, lim: Limits
) -> tuple[Message, tuple[float, float, float, float] | None]:
    r = _Reader(body, lim)
    pose = (r.f64(), r.f64(), r.f64(), r.f64()) if r.flag() else None
    epochs: list[EpochRecord] = []
    for _ in range(r.count(lim.max_epochs)):
        eid = r.text(lim.max_id)
        depth = r.u32()
        parent = r.text(lim.max_id) if r.flag() else None
        atoms = []
        for _ in range(r.count(lim.max_atoms)):
            pred = r.text(lim.max_text)
            args = tuple(r.text(lim.max_text) for _ in range(r.count(lim.max_args)))
            atoms.append(Atom(pred, args))
        inherit = frozenset(r.text(lim.max_text) for _ in range(r.count(lim.max_inherit)))
        sensed, created = r.i64(), r.i64()
        epochs.append(EpochRecord(eid, depth, parent, frozenset(atoms), inherit, sensed, created))
    digest: dict[str, tuple[int, frozenset[int]]] = {}
    for _ in range(r.count(lim.max_digest)):
        origin = r.text(lim.max_id)
        prefix = r.u32()
        gaps = frozenset(r.u32() for _ in range(r.count(lim.max_gaps)))
        digest[origin] = (prefix, gaps)
    tokens = []
    for _ in range(r.count(lim.max_tokens)):
        agent = r.text(lim.max_id)
        serial = r.u32()
        epoch = r.text(lim.max_id)
        action = r.text(lim.max_text)
        observed = r.u32()
        removal = r.flag()
        seen = r.u32()
        tokens.append(Token(agent, serial, epoch, action, observed, removal, seen))
    reading = None
    kind = r.u8()
    if kind > 2:
        raise _DropError("malformed")
    if kind:
        when = r.i64()
        counts: dict[tuple[str, str], int] = {}
        for _ in range(r.count(lim.max_counts)):
            area = r.text(lim.max_id)
            colour = r.text(lim.max_id)
            counts[(area, colour)] = r.i64()
        reading = SensorReading(when, counts, by_robot=kind == 2)
    total = r.u64()
    fingerprint = r.u64() if r.flag() else None
    if r.pos != len(body):
        raise _DropError("malformed")
    msg = Message(sender, tuple(epochs), digest, tuple(tokens), reading, total, fingerprint)
    return msg, pose


@dataclass
class _Peer:
    counter: int
    bucket: float
    refilled: float


@dataclass
class SecureCodec:
    """Encode this agent's messages and authenticate everyone's.

    key: the fleet key (:func:`load_key`); agent_id: this agent's id (its packets' sender);
    limits: the bounds; clock: monotonic time [s] for the rate limit; counter_start: this
    sender's first counter (None: the wall clock in microseconds, so restarts count up).
    """

    key: bytes
    agent_id: str
    limits: Limits = field(default_factory=Limits)
    clock: Callable[[], float] = time.monotonic
    counter_start: int | None = None
    stats: dict[str, int] = field(init=False)
    """``accepted`` and every :data:`DROP_REASONS` -> packets so far."""

    def __post_init__(self) -> None:
        if len(self.key) < KEY_BYTES:
            raise ConfigError(f"the fleet key needs at least {KEY_BYTES} bytes", key="key")
        if not 0 < len(self.agent_id.encode()) <= self.limits.max_id:
            raise ConfigError(
                f"agent id {self.agent_id!r} must have 1..{self.limits.max_id} bytes", key="id"
            )
        self.stats = dict.fromkeys(("accepted", *DROP_REASONS), 0)
        self._counter = (
            time.time_ns() // 1000 if self.counter_start is None else self.counter_start
        ) - 1
        self._peers: dict[str, _Peer] = {}
        self._mac = hmac.new(self.key, digestmod=hashlib.sha256)

    # -- sending
    def encode(self, msg: Message, pose: tuple[float, float, float, float] | None = None) -> bytes:
        """The packet of ``msg`` (and this robot's pose estimate) with the next counter.

        Raises:
            ConfigError: the message exceeds a bound of :class:`Limits` (the executive's
                messages are far inside them).
        """
        body = _encode_body(msg, pose, self.limits)
        self._counter += 1
        return self.sign(self.agent_id, self._counter, body)

    def sign(self, sender: str, counter: int, body: bytes) -> bytes:
        """A packet of raw ``body`` bytes from ``sender`` with ``counter`` (tests, tools)."""
        sid = sender.encode("utf-8")
        head = (
            MAGIC
            + struct.pack("<BB", VERSION, len(sid))
            + sid
            + struct.pack("<QI", counter, len(body))
        )
        mac = self._mac.copy()
        mac.update(head)
        mac.update(body)
        packet = head + body + mac.digest()
        if len(packet) > self.limits.max_packet:
            raise ConfigError(
                f"packet of {len(packet)} bytes exceeds {self.limits.max_packet}", key="secure"
            )
        return packet

    # -- receiving
    def decode(self, data: object) -> Packet | None:
        """The authenticated packet in ``data``, or None (dropped and counted in ``stats``).
        Never raises, whatever ``data`` is."""
        try:
            packet = self._decode(data)
        except _DropError as bad:
            self.stats[bad.reason] += 1
            return None
        except Exception:  # the contract: nothing escapes
            self.stats["malformed"] += 1
            return None
        self.stats["accepted"] += 1
        return packet

    def _decode(self, data: object) -> Packet:
        if not isinstance(data, (bytes, bytearray, memoryview)):
            raise _DropError("malformed")
        data = bytes(data)
        lim = self.limits
        if len(data) > lim.max_packet:
            raise _DropError("oversized")
        if len(data) < _HEAD_MIN + TAG_BYTES:
            raise _DropError("truncated")
        if data[:4] != MAGIC or data[4] != VERSION:
            raise _DropError("malformed")
        n_id = data[5]
        if n_id == 0 or n_id > lim.max_id:
            raise _DropError("malformed")
        head_len = _HEAD_MIN + n_id
        if len(data) < head_len + TAG_BYTES:
            raise _DropError("truncated")
        counter, body_len = struct.unpack_from("<QI", data, 6 + n_id)
        end = head_len + body_len
        if len(data) < end + TAG_BYTES:
            raise _DropError("truncated")
        if len(data) > end + TAG_BYTES:
            raise _DropError("malformed")
        mac = self._mac.copy()
        mac.update(data[:end])
        if not hmac.compare_digest(mac.digest(), data[end:]):
            raise _DropError("forged")
        try:
            sender = data[6 : 6 + n_id].decode("utf-8")
        except UnicodeDecodeError:
            raise _DropError("malformed") from None
        if sender == self.agent_id:
            raise _DropError("own")
        peer = self._peers.get(sender)
        now = self.clock()
        if peer is None:
            if len(self._peers) >= lim.max_peers:
                raise _DropError("peers_full")
        elif counter <= peer.counter:
            raise _DropError("replayed")
        else:
            peer.bucket = min(lim.burst, peer.bucket + (now - peer.refilled) * lim.rate)
            peer.refilled = now
            if peer.bucket < 1.0:
                raise _DropError("rate_limited")
        msg, pose = _decode_body(sender, data[head_len:end], lim)
        if peer is None:
            peer = self._peers[sender] = _Peer(counter, lim.burst, now)
        peer.counter = counter
        peer.bucket -= 1.0
        return Packet(sender, counter, msg, pose)

    def last_counter(self, sender: str) -> int | None:
        """The newest counter accepted from ``sender`` (None: none yet)."""
        peer = self._peers.get(sender)
        return None if peer is None else peer.counter


class Transport(Protocol):
    """Moves packets: ``publish`` one to every listener, ``poll`` what arrived since."""

    def publish(self, data: bytes) -> None: ...

    def poll(self) -> list[bytes]: ...


class SecurePort:
    """A radio port (``send``/``receive`` of gossip messages, as :class:`pgswarm.comms.Radio`
    gives the executive) over a packet transport, through a :class:`SecureCodec`.

    pose: a function giving this robot's pose estimate (x, y, yaw, stamp) to attach, or None.
    :attr:`poses` keeps the newest pose heard from each sender (its neighbours).
    """

    def __init__(
        self,
        codec: SecureCodec,
        transport: Transport,
        pose: Callable[[], tuple[float, float, float, float]] | None = None,
    ):
        self.codec = codec
        self.agent_id = codec.agent_id
        self.transport = transport
        self.pose = pose
        self.poses: dict[str, tuple[float, float, float, float]] = {}
        self.accept: Callable[[Packet], bool] | None = None
        """A filter of authenticated packets (e.g. a radio's range); None: all pass."""
        self.sent_bytes = 0
        self.sent = 0
        self.largest = 0

    def send(self, msg: Message) -> None:
        """Encode, sign and publish ``msg``."""
        packet = self.codec.encode(msg, None if self.pose is None else self.pose())
        self.sent += 1
        self.sent_bytes += len(packet)
        self.largest = max(self.largest, len(packet))
        self.transport.publish(packet)

    def receive(self) -> list[Message]:
        """The authenticated messages that arrived since the last call (others dropped)."""
        return [p.message for p in self.receive_packets()]

    def receive_packets(self) -> list[Packet]:
        """The authenticated packets that arrived since the last call and pass :attr:`accept`
        (every authenticated packet's pose is kept in :attr:`poses`)."""
        out = []
        for data in self.transport.poll():
            packet = self.codec.decode(data)
            if packet is None:
                continue
            if packet.pose is not None:
                self.poses[packet.sender] = packet.pose
            if self.accept is not None and not self.accept(packet):
                continue
            out.append(packet)
        return out
