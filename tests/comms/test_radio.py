"""The simulated radio: range, loss, delay, removal, seeded determinism."""

from __future__ import annotations

import pytest

from pgswarm.comms.radio import Radio
from pgswarm.errors import ConfigError


def _pair(radio: Radio, distance: float) -> tuple[dict[str, tuple[float, float]], str, str]:
    return {"a": (0.0, 0.0), "b": (distance, 0.0)}, "a", "b"


def test_range():
    radio = Radio(range_m=1.0)
    a, b, c = radio.port("a"), radio.port("b"), radio.port("c")
    pos = {"a": (0.0, 0.0), "b": (0.6, 0.8), "c": (1.5, 0.0)}  # b at exactly 1.0 m
    a.send("hi")
    radio.deliver(pos, 0)
    assert b.receive() == ["hi"]
    assert c.receive() == []
    assert a.receive() == []  # no echo to the sender
    assert b.receive() == []  # receive drains


def test_no_position_no_radio():
    radio = Radio(range_m=5.0)
    a, b = radio.port("a"), radio.port("b")
    a.send(1)
    radio.deliver({"b": (0.0, 0.0)}, 0)  # a is off the air this tick
    a.send(2)
    radio.deliver({"a": (0.0, 0.0), "b": (0.0, 0.0)}, 1)
    assert b.receive() == [2]


@pytest.mark.parametrize("delay", [0, 1, 3])
def test_delay(delay):
    radio = Radio(range_m=1.0, delay_ticks=delay)
    a, b = radio.port("a"), radio.port("b")
    pos = {"a": (0.0, 0.0), "b": (0.5, 0.0)}
    a.send("m")
    radio.deliver(pos, 0)
    got_at = None
    for now in range(1, 10):
        if b.receive():
            got_at = now
            break
        radio.deliver(pos, now)
    assert got_at == 1 + delay


def test_loss_rate_and_seeded_determinism():
    def run(seed: int, loss: float) -> list[int]:
        radio = Radio(range_m=1.0, loss=loss, seed=seed)
        a, b = radio.port("a"), radio.port("b")
        got = []
        for now in range(2000):
            a.send(now)
            radio.deliver({"a": (0.0, 0.0), "b": (0.1, 0.0)}, now)
            got.extend(b.receive())
        return got

    half = run(1, 0.5)
    assert 900 < len(half) < 1100
    assert run(1, 0.5) == half
    assert run(2, 0.5) != half
    assert run(1, 0.0) == list(range(2000))
    assert run(1, 1.0) == []


def test_remove_drops_in_flight_and_silences():
    radio = Radio(range_m=1.0, delay_ticks=2)
    a, b = radio.port("a"), radio.port("b")
    pos = {"a": (0.0, 0.0), "b": (0.5, 0.0)}
    a.send("x")
    radio.deliver(pos, 0)
    radio.remove("b")
    for now in range(1, 5):
        radio.deliver(pos, now)
    assert b.receive() == []
    b.send("ghost")
    radio.deliver(pos, 5)
    assert a.receive() == []


def test_many_agents_vectorised_neighbourhoods():
    radio = Radio(range_m=1.0)
    ports = [radio.port(f"r{i}") for i in range(64)]
    pos = {f"r{i}": (float(i % 8), float(i // 8)) for i in range(64)}  # 1 m grid
    for p in ports:
        p.send(p.agent_id)
    radio.deliver(pos, 0)
    corner = sorted(ports[0].receive())
    middle = sorted(ports[9].receive())
    assert corner == ["r1", "r8"]
    assert middle == ["r1", "r10", "r17", "r8"]


@pytest.mark.parametrize(
    ("kw", "key"),
    [
        ({"range_m": 0.0}, "radio.range_m"),
        ({"loss": 1.5}, "radio.loss"),
        ({"delay_ticks": -1}, "radio.delay_ticks"),
    ],
)
def test_bad_settings_name_the_key(kw, key):
    with pytest.raises(ConfigError) as info:
        Radio(**kw)
    assert info.value.key == key


@pytest.mark.parametrize("extra", [False, True])
def test_each_inbox_gets_its_neighbours_messages_in_port_order(extra: bool) -> None:
    """One broadcast per sender (the fast path) or one sender with two (the general path):
    every receiver gets exactly the messages of the senders within range, in the order the
    ports were made, and the copies are counted."""
    import random

    rng = random.Random(2)
    radio = Radio(range_m=1.0)
    ids = [f"a{i}" for i in range(30)]
    pos = {a: (rng.uniform(0, 4), rng.uniform(0, 3)) for a in ids}
    ports = [radio.port(a) for a in ids]
    sent: dict[str, list[str]] = {}
    for i, (a, p) in enumerate(zip(ids, ports, strict=True)):
        if i % 3 == 2:
            continue  # a silent port still receives
        sent[a] = [f"{a}:0"] + ([f"{a}:1"] if extra and i == 4 else [])
        for m in sent[a]:
            p.send(m)
    radio.deliver(pos, now=0)

    def near(a: str, b: str) -> bool:
        (ax, ay), (bx, by) = pos[a], pos[b]
        return a != b and (ax - bx) ** 2 + (ay - by) ** 2 <= 1.0

    total = 0
    for a, p in zip(ids, ports, strict=True):
        want = [m for b in ids if b in sent and near(b, a) for m in sent[b]]
        assert p.receive() == want
        total += len(want)
    assert radio.sent == total > 0


@pytest.mark.parametrize("n", [3, 12, 13, 40])
def test_plain_python_and_vectorised_delivery_agree(
    n: int, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Few ports go through the plain-Python path, many through numpy: both give every inbox
    the same messages in the same order and count the same copies, over several ticks with
    every port sending or some silent, a port sending twice and a port off the air."""
    import random

    import pgswarm.comms.radio as radio_mod

    def run(small: int) -> tuple[list[list[list[str]]], int]:
        monkeypatch.setattr(radio_mod, "_SMALL", small)
        rng = random.Random(n)
        radio = Radio(range_m=1.2)
        ids = [f"a{i}" for i in range(n)]
        ports = [radio.port(a) for a in ids]
        got = []
        for tick in range(6):
            pos = {a: (rng.uniform(0, 3), rng.uniform(0, 2)) for a in ids[1:]}  # a0: off air
            for i, p in enumerate(ports):
                if tick == 0 or (i + tick) % 4 != 3:  # at tick 0 every port sends
                    p.send(f"{i}@{tick}")
                if i == 2 and tick % 2:
                    p.send(f"{i}@{tick}+")
            radio.deliver(pos, now=tick)
            got.append([p.receive() for p in ports])
        return got, radio.sent

    python, vectorised = run(10**6), run(0)
    assert python == vectorised
    assert python[1] > 0
