"""TransmitTokens / ReceiveTokens: bounded messages, deltas, catch-up of a late joiner."""

from __future__ import annotations

import random

from hypothesis import given, settings
from hypothesis import strategies as st

from pgswarm.executive.epochs import root_epoch
from pgswarm.executive.gossip import Gossip, Message
from pgswarm.executive.tokens import Token, TokenSet
from pgswarm.planning import Atom

EPOCHS = (root_epoch(frozenset({Atom("area1-empty")})),)


def _history(n_agents: int, per_agent: int) -> list[Token]:
    return [
        Token(f"a{a}", s, "e0", "(fill-area1 red-brick)")
        for s in range(per_agent)
        for a in range(n_agents)
    ]


def test_message_size_stays_bounded_as_history_grows():
    """Two neighbours that keep making tokens: messages never carry the history."""
    ga, gb = Gossip("a0", TokenSet(), max_tokens=16), Gossip("a1", TokenSet(), max_tokens=16)
    sizes = []
    serial = {"a0": 0, "a1": 0}
    for now in range(3000):
        for g in (ga, gb):
            t = Token(g.agent_id, serial[g.agent_id], "e0", "(fill-area1 red-brick)")
            serial[g.agent_id] += 1
            g.tokens.add(t)
            g.note(t)
        ma, mb = ga.outgoing(EPOCHS, now), gb.outgoing(EPOCHS, now)
        sizes.append(max(ma.size(), mb.size()))
        gb.incoming(ma, now)
        ga.incoming(mb, now)
    assert len(ga.tokens) == len(gb.tokens) == 6000
    assert max(sizes) <= 16 + 2 + 1  # tokens + one digest entry per origin + the epoch
    assert max(sizes[-100:]) <= max(sizes[:100])


def test_late_joiner_catches_up_in_bounded_batches():
    old = Gossip("old", TokenSet(_history(8, 250)), max_tokens=32)  # 2000 tokens
    new = Gossip("new", TokenSet(), max_tokens=32)
    ticks = 0
    for now in range(1, 400):
        m_new = new.outgoing(EPOCHS, now)
        old.incoming(m_new, now)
        m_old = old.outgoing(EPOCHS, now + 1)
        assert len(m_old.tokens) <= 32
        new.incoming(m_old, now + 1)
        ticks = now
        if len(new.tokens) == len(old.tokens):
            break
    assert set(new.tokens) == set(old.tokens)
    assert ticks <= 2000 // 32 * old.repair_every + 8  # one batch per repair period at worst


def test_quiet_messages_are_reused_and_carry_no_tokens():
    g = Gossip("a", TokenSet([Token("a", 0, "e0", "x")]))
    m1 = g.outgoing(EPOCHS, 0)
    assert m1.tokens == ()  # nothing noted, no neighbour lacks anything
    assert g.outgoing(EPOCHS, 1) is m1
    t = Token("a", 1, "e0", "x")
    g.tokens.add(t)
    g.note(t)
    m3 = g.outgoing(EPOCHS, 2)
    assert m3.tokens == (t,) and m3 is not m1
    m4 = g.outgoing(EPOCHS, 3)
    assert m4.tokens == ()  # a message with tokens is never reused


def test_incoming_reports_only_new_tokens():
    g = Gossip("a", TokenSet())
    t = Token("b", 0, "e0", "x")
    msg = Message("b", EPOCHS, {"b": (1, frozenset())}, (t,))
    assert g.incoming(msg, 0) == [t]
    assert g.incoming(msg, 1) == []


@settings(max_examples=25, deadline=None)
@given(
    st.integers(2, 6),
    st.floats(0.0, 0.6),
    st.integers(0, 2**31 - 1),
)
def test_random_lossy_topologies_converge_to_the_union(n, loss, seed):
    """Agents that make tokens while meeting in random pairs over a lossy link all end up
    holding every token (the union), whatever the order of meetings and losses. Tokens are
    made in the first 100 ticks; convergence is eventual (repair reaches a neighbour only when
    the random pairing and the losses let two messages through in a row: at 56 % loss, 5
    agents took 415 ticks), so the bound is generous."""
    rng = random.Random(seed)
    gossips = [Gossip(f"a{i}", TokenSet(), max_tokens=4) for i in range(n)]
    made: set[Token] = set()
    for now in range(2000):
        if now >= 100 and all(set(g.tokens) == made for g in gossips):
            break
        if now < 100 and rng.random() < 0.5:
            g = rng.choice(gossips)
            t = Token(g.agent_id, g.tokens.next_serial(g.agent_id), "e0", "x")
            g.tokens.add(t)
            g.note(t)
            made.add(t)
        msgs = [g.outgoing(EPOCHS, now) for g in gossips]
        for i, j in sorted({tuple(rng.sample(range(n), 2)) for _ in range(n)}):
            for a, b in ((i, j), (j, i)):
                if rng.random() >= loss:
                    gossips[b].incoming(msgs[a], now)
    for g in gossips:
        assert set(g.tokens) == made


def test_a_neighbour_holding_what_we_hold_gets_no_repair(monkeypatch):
    history = _history(4, 20)
    ga, gb = Gossip("a0", TokenSet(history)), Gossip("a1", TokenSet(history))
    calls = []
    original = TokenSet.missing

    def missing(self, digest, limit, start=0):  # type: ignore[no-untyped-def]
        calls.append(1)
        return original(self, digest, limit, start)

    monkeypatch.setattr(TokenSet, "missing", missing)
    for now in range(64):  # several full anti-entropy scans
        ma, mb = ga.outgoing(EPOCHS, now), gb.outgoing(EPOCHS, now)
        assert ma.tokens == () and mb.tokens == ()
        gb.incoming(ma, now)
        ga.incoming(mb, now)
    assert calls == []  # equal fingerprints: no digest was even compared
    # One token more on a0's side: a1 gets it by repair within a few scans.
    t = Token("a3", 20, "e0", "(fill-area1 red-brick)")
    ga.tokens.add(t)
    for now in range(64, 64 + 4 * ga.repair_every):
        ma, mb = ga.outgoing(EPOCHS, now), gb.outgoing(EPOCHS, now)
        gb.incoming(ma, now)
        ga.incoming(mb, now)
    assert t in gb.tokens and calls


def test_a_message_with_our_fingerprint_is_not_decoded(monkeypatch):
    history = _history(3, 5)
    ga, gb = Gossip("a0", TokenSet(history)), Gossip("a1", TokenSet(history))
    same = Message(
        "a1", EPOCHS, gb.tokens.digest(), tuple(history[:4]), None, 15, gb.tokens.fingerprint
    )
    seen = []
    original = TokenSet.update

    def update(self, tokens):  # type: ignore[no-untyped-def]
        seen.append(1)
        return original(self, tokens)

    monkeypatch.setattr(TokenSet, "update", update)
    assert ga.incoming(same, 0) == [] and seen == []
    extra = Token("a1", 99, "e0", "x")
    other = Message("a1", EPOCHS, gb.tokens.digest(), (extra,), None, 16, 12345)
    assert ga.incoming(other, 1) == [extra] and seen == [1]
