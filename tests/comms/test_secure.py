"""Authenticated token packets: round trip, every kind of bad packet dropped and counted, a
seeded fuzz of 100,000 random and mutated packets, and a keyless agent that cannot inject."""

from __future__ import annotations

import dataclasses
import os
import struct
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from pgswarm.comms.secure import (
    DROP_REASONS,
    KEY_BYTES,
    TAG_BYTES,
    Limits,
    SecureCodec,
    SecurePort,
    load_key,
    write_key,
)
from pgswarm.comms.sensor import SensorReading
from pgswarm.errors import ConfigError
from pgswarm.executive.epochs import child_epoch, root_epoch
from pgswarm.executive.gossip import Message
from pgswarm.executive.tokens import Token, TokenSet
from pgswarm.planning import Atom

KEY = bytes(range(KEY_BYTES))
OTHER = bytes(range(1, KEY_BYTES + 1))


def _message(sender: str = "locobot1", n_tokens: int = 3) -> Message:
    root = root_epoch(frozenset({Atom("area1-empty", ("red-brick",)), Atom("ready")}))
    child = child_epoch(root, frozenset({Atom("area1-full", ("red-brick",))}), ["(fill a)"], 5, 9)
    tokens = tuple(
        Token(sender, i, child.id, "(fill-area1 red-brick)", i % 2, i == 2, 1)
        for i in range(n_tokens)
    )
    held = TokenSet(tokens)
    reading = SensorReading(12, {("area1", "red"): 3, ("area2", "white"): 0})
    return Message(
        sender, (child, root), held.digest(), tokens, reading, held.version, held.fingerprint
    )


def _same(a: Message, b: Message) -> bool:
    return (
        a.sender == b.sender
        and a.epochs == b.epochs
        and dict(a.digest) == dict(b.digest)
        and a.tokens == b.tokens
        and a.reading == b.reading
        and a.total == b.total
        and a.fingerprint == b.fingerprint
    )


def test_round_trip_keeps_every_field_and_the_pose():
    alice, bob = SecureCodec(KEY, "locobot1"), SecureCodec(KEY, "locobot2")
    msg = _message()
    packet = alice.encode(msg, (1.0, -2.5, 0.3, 17.25))
    got = bob.decode(packet)
    assert got is not None and got.sender == "locobot1"
    assert _same(got.message, msg)
    assert got.pose == (1.0, -2.5, 0.3, 17.25)
    # Gaps in a digest and a message without reading or fingerprint survive too.
    gappy = TokenSet([Token("x", 0, "e", "(a)"), Token("x", 5, "e", "(a)")])
    bare = Message("locobot1", (), gappy.digest(), (), None, 2, None)
    back = bob.decode(alice.encode(bare))
    assert back is not None and _same(back.message, bare) and back.pose is None
    assert dict(back.message.digest) == {"x": (1, frozenset({5}))}
    assert bob.stats["accepted"] == 2
    # A robot's own view of a row keeps its kind (M_pred reads it with viewed()).
    view = dataclasses.replace(msg, reading=SensorReading(30, {("area3", "green"): 3}, True))
    seen = bob.decode(alice.encode(view))
    assert seen is not None and _same(seen.message, view)
    assert seen.message.reading is not None and seen.message.reading.by_robot


def test_forged_replayed_truncated_oversized_malformed_are_dropped_and_counted():
    alice, bob = SecureCodec(KEY, "locobot1"), SecureCodec(KEY, "locobot2")
    mallory = SecureCodec(OTHER, "locobot1")
    first = alice.encode(_message())
    assert bob.decode(first) is not None
    assert bob.decode(first) is None and bob.stats["replayed"] == 1  # the same packet again
    older = alice.sign("locobot1", bob.last_counter("locobot1") or 0, b"")
    assert bob.decode(older) is None and bob.stats["replayed"] == 2  # an old counter
    assert bob.decode(mallory.encode(_message())) is None and bob.stats["forged"] == 1
    good = alice.encode(_message())
    flipped = bytearray(good)
    flipped[len(good) // 2] ^= 0x01
    assert bob.decode(bytes(flipped)) is None and bob.stats["forged"] == 2
    assert bob.decode(good[:-1]) is None and bob.stats["truncated"] == 1
    assert bob.decode(good[:10]) is None and bob.stats["truncated"] == 2
    assert bob.decode(b"x" * (Limits().max_packet + 1)) is None and bob.stats["oversized"] == 1
    assert bob.decode(b"XXXX" + good[4:]) is None and bob.stats["malformed"] == 1
    assert bob.decode(good + b"\0") is None and bob.stats["malformed"] == 2
    assert bob.decode("not bytes") is None and bob.stats["malformed"] == 3
    # Authenticated but unparsable body: signed garbage is malformed, not accepted.
    assert bob.decode(alice.sign("locobot1", 2**62, b"\x07garbage")) is None
    assert bob.stats["malformed"] == 4
    # Our own packets echoed back are dropped.
    assert bob.decode(SecureCodec(KEY, "locobot2", counter_start=10**18).encode(_message())) is None
    assert bob.stats["own"] == 1
    assert bob.decode(good) is not None  # the untouched packet still passes
    assert set(bob.stats) == {"accepted", *DROP_REASONS}


def test_rate_and_peer_limits():
    now = [0.0]
    lim = Limits(rate=10.0, burst=5.0, max_peers=2)
    bob = SecureCodec(KEY, "b", limits=lim, clock=lambda: now[0])
    alice = SecureCodec(KEY, "a")
    accepted = sum(bob.decode(alice.encode(_message("a"))) is not None for _ in range(20))
    assert accepted == 5 and bob.stats["rate_limited"] == 15  # a burst of 5, no refill yet
    now[0] = 0.35  # 3.5 packets' worth of refill at 10/s
    accepted = sum(bob.decode(alice.encode(_message("a"))) is not None for _ in range(10))
    assert accepted == 3
    assert bob.decode(SecureCodec(KEY, "c").encode(_message("c"))) is not None
    assert bob.decode(SecureCodec(KEY, "d").encode(_message("d"))) is None
    assert bob.stats["peers_full"] == 1


def test_bounds_are_enforced_when_encoding():
    codec = SecureCodec(KEY, "a", limits=Limits(max_tokens=2))
    with pytest.raises(ConfigError, match="3 tokens exceed the packet bound 2"):
        codec.encode(_message("a", n_tokens=3))
    with pytest.raises(ConfigError, match="at least 32 bytes"):
        SecureCodec(b"short", "a")
    with pytest.raises(ConfigError, match=r"limits\.max_tokens"):
        Limits(max_tokens=70000)


def test_key_file(tmp_path: Path):
    path = write_key(tmp_path / "fleet.key")
    key = load_key(path)
    assert len(key) == KEY_BYTES and key == bytes.fromhex(path.read_text().strip())
    with pytest.raises(FileExistsError):
        write_key(path)
    os.chmod(path, 0o644)
    with pytest.raises(ConfigError, match=r"fleet\.key.*readable by other users"):
        load_key(path)
    short = tmp_path / "short.key"
    short.write_bytes(b"abc")
    os.chmod(short, 0o600)
    with pytest.raises(ConfigError, match="has 3 bytes"):
        load_key(short)
    with pytest.raises(ConfigError, match="cannot read the fleet key"):
        load_key(tmp_path / "absent.key")


def _mutate(rng: np.random.Generator, packet: bytes) -> bytes:
    data = bytearray(packet)
    kind = int(rng.integers(6))
    if kind == 0 and data:  # flip bits
        for _ in range(int(rng.integers(1, 4))):
            data[int(rng.integers(len(data)))] ^= 1 << int(rng.integers(8))
    elif kind == 1:  # truncate
        del data[int(rng.integers(len(data) + 1)) :]
    elif kind == 2:  # insert random bytes
        at = int(rng.integers(len(data) + 1))
        data[at:at] = rng.bytes(int(rng.integers(1, 16)))
    elif kind == 3 and len(data) > 8:  # overwrite a length/count field with a large value
        at = int(rng.integers(len(data) - 4))
        data[at : at + 4] = struct.pack("<I", int(rng.integers(2**32)))
    elif kind == 4:  # pure noise of a plausible length
        data = bytearray(rng.bytes(int(rng.integers(0, 400))))
    else:  # splice two halves
        cut = int(rng.integers(len(data) + 1))
        data = data[cut:] + data[:cut]
    return bytes(data)


def test_fuzz_100k_random_and_mutated_packets_never_raise_and_never_pass():
    """Seeded: 100,000 packets (noise, mutated genuine packets, signed mutated bodies) into one
    decoder. Nothing raises; no unsigned or altered packet is accepted; every replay fails."""
    rng = np.random.default_rng(14)
    alice = SecureCodec(KEY, "locobot1")
    bob = SecureCodec(KEY, "locobot2", limits=Limits(rate=1e9, burst=1e9))
    genuine = [alice.encode(_message(n_tokens=k), (0.1 * k, 0.2, 0.3, 1.0)) for k in range(6)]
    bodies = [p[6 + 8 + 8 + 4 : -TAG_BYTES] for p in genuine]  # the bodies of those packets
    accepted_unsigned = 0
    signed_ok = 0
    start = time.perf_counter()
    for i in range(100_000):
        if i % 10 == 9:
            # An authenticated sender with a mutated body: must parse or be malformed, not crash.
            body = _mutate(rng, bodies[i % len(bodies)])
            got = bob.decode(alice.sign("locobot1", 2**62 + i, body))
            signed_ok += got is not None
            continue
        data = _mutate(rng, genuine[i % len(genuine)])
        got = bob.decode(data)
        if got is not None:
            accepted_unsigned += data not in genuine
    elapsed = time.perf_counter() - start
    assert accepted_unsigned == 0
    total = sum(bob.stats.values())
    assert total == 100_000
    assert bob.stats["forged"] > 20_000 and bob.stats["malformed"] > 1_000
    assert signed_ok < 10_000  # most mutated bodies do not parse
    # Replays of every genuine packet after the fuzz: all rejected.
    before = bob.stats["replayed"]
    for packet in genuine:
        assert bob.decode(packet) is None
    assert bob.stats["replayed"] == before + len(genuine)
    assert elapsed < 30.0


class _Air:
    """An in-memory broadcast medium: every transport hears every packet (its own too)."""

    def __init__(self) -> None:
        self.inboxes: list[list[bytes]] = []

    def transport(self) -> _Link:
        box: list[bytes] = []
        self.inboxes.append(box)
        return _Link(self, box)


class _Link:
    def __init__(self, air: _Air, box: list[bytes]):
        self.air, self.box = air, box

    def publish(self, data: bytes) -> None:
        for box in self.air.inboxes:
            box.append(data)

    def poll(self) -> list[bytes]:
        out, self.box[:] = list(self.box), []
        return out


def test_an_agent_without_the_key_cannot_inject_a_token():
    air = _Air()
    victim = SecurePort(SecureCodec(KEY, "locobot1"), air.transport())
    friend = SecurePort(SecureCodec(KEY, "locobot2"), air.transport(), pose=lambda: (1, 2, 0, 3))
    intruder = SecurePort(SecureCodec(OTHER, "locobot2"), air.transport())
    held = TokenSet()
    intruder.send(_message("locobot2", n_tokens=5))
    # A captured genuine packet replayed by the intruder does not pass either.
    friend.send(_message("locobot2", n_tokens=1))
    captured = air.inboxes[2][-1]
    for msg in victim.receive():
        held.update(msg.tokens)
    assert len(held) == 1 and victim.poses["locobot2"] == (1, 2, 0, 3)
    air.transport().publish(captured)
    intruder.transport.publish(captured)
    assert victim.receive() == []
    assert victim.codec.stats["forged"] == 1 and victim.codec.stats["replayed"] == 2
    assert victim.codec.stats["own"] == 0 and friend.sent == 1


_SAME_BYTES = """
import hashlib
from pgswarm.comms.secure import SecureCodec
from pgswarm.executive.epochs import child_epoch, root_epoch
from pgswarm.executive.gossip import Message
from pgswarm.executive.tokens import Token, TokenSet
from pgswarm.planning import Atom

state = frozenset(Atom(f"area{i % 4}-contains", (f"brick{i}",)) for i in range(40))
root = root_epoch(state)
inherit = [f"(fill-area{i} red-brick)" for i in range(12)]
child = child_epoch(root, frozenset(sorted(state)[:25]), inherit, 5, 9)
tokens = tuple(Token(f"locobot{i % 3}", i, child.id, inherit[i % 12]) for i in range(0, 30, 2))
held = TokenSet(tokens)
msg = Message("locobot1", (child, root), held.digest(), tokens[:8], None, held.version,
              held.fingerprint)
key = bytes(range(32))
packet = SecureCodec(key, "locobot1", counter_start=7).encode(msg, (0.5, -0.25, 1.0, 3.0))
got = SecureCodec(key, "locobot2").decode(packet)
again = SecureCodec(key, "locobot1", counter_start=7).encode(got.message, got.pose)
print(hashlib.sha256(packet).hexdigest(), again == packet)
"""


def test_packets_are_the_same_bytes_whatever_the_hash_seed():
    """Agent processes get different PYTHONHASHSEEDs, so a frozenset of atoms or action texts
    iterates in a different order in each: the encoding must sort them (and a decoded message,
    re-encoded, must give the same bytes), or a receiver's view would depend on the seeds."""
    outputs = set()
    for seed in ("1", "2"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        out = subprocess.run(
            [sys.executable, "-c", _SAME_BYTES], env=env, capture_output=True, text=True
        )
        assert out.returncode == 0, out.stderr
        outputs.add(out.stdout.strip())
    assert len(outputs) == 1, outputs
    assert outputs.pop().endswith(" True")  # the round trip re-encodes to the same bytes
