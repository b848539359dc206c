"""Success tokens: a grow-only set whose merge is a union (CRDT), digests and deltas."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from pgswarm.executive.tokens import Token, TokenSet

ACTIONS = ("(fill-area1 red-brick)", "(fill-area2 yellow-brick)")
EPOCHS = ("e0", "e1")

token_st = st.builds(
    lambda a, s, e, x: Token(f"a{a}", s, EPOCHS[e], ACTIONS[x]),
    st.integers(0, 3),
    st.integers(0, 12),
    st.integers(0, 1),
    st.integers(0, 1),
)


def _consistent(tokens: list[Token]) -> list[Token]:
    """One token per (agent, serial), as real agents produce."""
    seen: dict[tuple[str, int], Token] = {}
    for t in tokens:
        seen.setdefault((t.agent, t.serial), t)
    return list(seen.values())


sets_st = st.lists(token_st, max_size=40).map(_consistent)


def _universe(*lists: list[Token]) -> list[list[Token]]:
    """Make several lists agree on the token of each (agent, serial)."""
    canon: dict[tuple[str, int], Token] = {}
    for lst in lists:
        for t in lst:
            canon.setdefault((t.agent, t.serial), t)
    return [[canon[(t.agent, t.serial)] for t in lst] for lst in lists]


@settings(max_examples=60, deadline=None)
@given(sets_st, sets_st, sets_st)
def test_union_is_commutative_associative_idempotent(a, b, c):
    a, b, c = _universe(a, b, c)
    A, B, C = TokenSet(a), TokenSet(b), TokenSet(c)
    assert A.union(B) == B.union(A)
    assert A.union(B).union(C) == A.union(B.union(C))
    assert A.union(A) == A
    assert set(A.union(B)) == set(a) | set(b)


@settings(max_examples=60, deadline=None)
@given(sets_st, st.randoms(use_true_random=False))
def test_counts_are_maintained_incrementally(tokens, rnd):
    order = list(tokens)
    rnd.shuffle(order)
    ts = TokenSet()
    for t in order + order[: len(order) // 2]:  # duplicates must not count twice
        ts.add(t)
    for e in EPOCHS:
        for x in ACTIONS:
            assert ts.count(e, x) == sum(1 for t in tokens if t.epoch == e and t.action == x)
    assert len(ts) == len(tokens)
    assert ts.version == len(tokens)


@settings(max_examples=80, deadline=None)
@given(sets_st, sets_st)
def test_missing_is_exactly_what_the_other_lacks(a, b):
    a, b = _universe(a, b)
    A, B = TokenSet(a), TokenSet(b)
    truth = set(a) - set(b)
    assert set(A.missing(B.digest(), limit=10_000)) == truth
    assert A.lacks_from(B.digest()) == bool(truth)
    # Syncing in bounded batches converges to the union.
    for _ in range(100):
        batch = A.missing(B.digest(), limit=3)
        if not batch:
            break
        assert len(batch) <= 3
        assert B.update(batch)  # every batch brings something new
    assert set(A) <= set(B)


def test_digest_is_a_snapshot_and_tracks_gaps():
    ts = TokenSet([Token("a", 0, "e", "x"), Token("a", 2, "e", "x")])
    d = ts.digest()
    assert d == {"a": (1, frozenset({2}))}
    assert ts.digest() is d  # cached while unchanged
    ts.add(Token("a", 1, "e", "x"))
    assert ts.digest() == {"a": (3, frozenset())}
    assert d == {"a": (1, frozenset({2}))}  # the old snapshot did not change
    assert ts.next_serial("a") == 3 and ts.next_serial("b") == 0


def test_duplicates_are_rejected_and_membership_checks_content():
    ts = TokenSet()
    t = Token("a", 0, "e", "(fill-area1 red-brick)")
    assert ts.add(t) and not ts.add(t)
    assert t in ts
    assert Token("a", 0, "e", "(other)") not in ts
    assert ts.update([t, Token("b", 0, "e", "x")]) == [Token("b", 0, "e", "x")]


@settings(max_examples=60, deadline=None)
@given(sets_st, st.randoms(use_true_random=False))
def test_fingerprint_is_order_free_and_tells_sets_apart(tokens, rnd):
    shuffled = list(tokens)
    rnd.shuffle(shuffled)
    a, b = TokenSet(tokens), TokenSet(shuffled)
    assert a.fingerprint == b.fingerprint
    assert a.digest() == b.digest()
    if tokens:
        smaller = TokenSet(shuffled[1:])
        assert smaller.fingerprint != a.fingerprint
        assert a.missing(smaller.digest(), 100) == [shuffled[0]]
    assert TokenSet().fingerprint == 0


def test_observations_are_floors_not_successes():
    s = TokenSet()
    key = ("e0", "(fill-area1 red-brick)")
    for i in range(3):
        s.add(Token("a", i, *key))
    s.add(Token("b", 0, *key, observed=64))
    s.add(Token("c", 0, *key, observed=10))  # a smaller floor changes nothing
    assert s.count(*key) == 3 and s.floor(*key) == 64
    assert s.floor("e1", key[1]) == 0  # per epoch
    # An observation travels like any token: it is in the digest and in what others lack.
    assert Token("b", 0, *key, observed=64) in s.missing(TokenSet().digest(), 10)
    again = TokenSet(list(s))
    assert again.floor(*key) == 64 and again.count(*key) == 3


@settings(max_examples=40, deadline=None)
@given(st.lists(st.booleans(), min_size=1, max_size=30), st.randoms(use_true_random=False))
def test_removals_take_one_each_in_any_order(kinds: list[bool], rnd) -> None:
    """Successes minus removals, whatever order the tokens arrive in (gossip order)."""
    key = ("e0", "(fill-area3 green-brick)")
    tokens = [Token("a", i, *key, removal=r) for i, r in enumerate(kinds)]
    shuffled = list(tokens)
    rnd.shuffle(shuffled)
    want = sum(-1 if r else 1 for r in kinds)
    assert TokenSet(tokens).count(*key) == want
    assert TokenSet(shuffled).count(*key) == want
    assert TokenSet(shuffled).union(TokenSet(tokens)).count(*key) == want  # idempotent


def test_a_removal_after_an_observation_lowers_its_floor() -> None:
    """A row seen full (floor 4) that then loses a brick counts 3, until someone sees it full
    again with that removal known (seen_removals 1): then 4 again; order-free."""
    key = ("e0", "(fill-area3 green-brick)")
    seen = Token("a", 0, *key, observed=4)
    removed = Token("b", 0, *key, removal=True)
    again = Token("c", 0, *key, observed=4, seen_removals=1)
    s = TokenSet([seen, removed])
    assert s.floor(*key) == 3 and s.removals(*key) == 1 and s.count(*key) == -1
    s.add(again)
    assert s.floor(*key) == 4
    assert TokenSet([again, removed, seen]).floor(*key) == 4
    assert TokenSet([removed]).floor(*key) == 0  # no observation, no floor
