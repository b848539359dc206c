"""Success tokens and the grow-only set that holds them.

A :class:`Token` says "agent A succeeded once at action X while in plan epoch E". It is unique by
(agent, serial): every agent numbers its own tokens 0, 1, 2, ... A :class:`TokenSet` is a
grow-only set (a CRDT): merging two sets is their union, which is idempotent, commutative and
associative, so the order in which gossip arrives never matters. Tokens are never forgotten; the
executive counts only the tokens of the epochs it cares about (see ``pgswarm.executive.epochs``).

For bounded gossip a set summarises itself as a :data:`Digest` (a version vector): for each
origin agent, the length of the contiguous prefix of serials held (0..prefix-1) plus the few
serials held beyond a gap. A neighbour that knows our digest sends only what we lack
(:meth:`TokenSet.missing`), never the whole history. A set also keeps a 64-bit
:attr:`TokenSet.fingerprint` (a sum of per-token hashes, order independent, maintained in O(1)
per token): two sets with equal fingerprints hold the same tokens (barring a 2**-64 collision),
so gossip can skip a neighbour, or a message, that has nothing new without comparing digests.
"""

from __future__ import annotations

import zlib
from collections.abc import Iterable, Iterator, Mapping
from typing import NamedTuple

__all__ = ["Digest", "Token", "TokenSet"]


class Token(NamedTuple):
    """One success event.

    agent: id of the agent that succeeded; serial: its own running number (0, 1, ...);
    epoch: id of the plan epoch it was in; action: the ground action in PDDL text,
    e.g. ``"(fill-area1 red-brick)"``; observed: 0 for a success; N > 0 for an *observation*:
    the robot's own sensing showed the action's target reached as if by N successes (e.g.
    every one of an area's 64 slots seen occupied). An observation is not a success: it
    raises the action's count to at least N in its epoch (a floor), it does not add to it.
    removal: True for a *removal*: a brick that the action had put in place was taken out
    again (e.g. a robot cleared a row in front of its own destination); it takes one from
    the action's count in its epoch. seen_removals: for an observation, the removals of the
    action in its epoch that its maker held when it observed; removals beyond those lower the
    observation's floor (the row it saw full has lost a brick since). All kinds travel, merge
    and are repaired alike.
    """

    agent: str
    serial: int
    epoch: str
    action: str
    observed: int = 0
    removal: bool = False
    seen_removals: int = 0


Digest = Mapping[str, tuple[int, frozenset[int]]]
"""What a token set holds, per origin agent: (contiguous prefix length, serials beyond it).

A digest handed out by :meth:`TokenSet.digest` is a snapshot: it is never mutated afterwards,
so it can be shared by reference in messages and compared by identity.
"""

_EMPTY: frozenset[int] = frozenset()
_MASK = (1 << 64) - 1
_GAPLESS: list[tuple[int, frozenset[int]]] = []
"""Interned gapless digest entries, ``_GAPLESS[p] == (p, frozenset())``, shared by every set in
the process: equal entries of two digests are then usually the same object, and comparing
digests is mostly identity checks (a value cache: it changes no result)."""


def _gapless(prefix: int) -> tuple[int, frozenset[int]]:
    while len(_GAPLESS) <= prefix:
        _GAPLESS.append((len(_GAPLESS), _EMPTY))
    return _GAPLESS[prefix]


def _token_hash(origin: int, serial: int) -> int:
    """A 64-bit hash of (origin agent's CRC-32, serial): splitmix64's finaliser."""
    x = ((origin << 32) ^ serial) & _MASK
    x = ((x ^ (x >> 30)) * 0xBF58476D1CE4E5B9) & _MASK
    x = ((x ^ (x >> 27)) * 0x94D049BB133111EB) & _MASK
    return x ^ (x >> 31)


class TokenSet:
    """A grow-only set of tokens with incremental per-(epoch, action) counts and floors.

    Success tokens add one to :meth:`count` and removal tokens take one from it (successes
    minus removals: still independent of the order tokens arrive in); observation tokens
    (``observed > 0``) set :meth:`floor`: the largest ``observed + seen_removals`` minus the
    removals held, so a removal made after an observation lowers its floor (a max and a count:
    merging stays idempotent and order-free).

    Counting is O(1); adding is O(1) amortised. ``version`` increases by one for every token
    that was new, so callers can cache anything derived from the set.
    """

    __slots__ = (
        "_by_agent",
        "_counts",
        "_crc",
        "_digest",
        "_digest_version",
        "_entries",
        "_floors",
        "_prefix",
        "_removals",
        "fingerprint",
        "version",
    )

    def __init__(self, tokens: Iterable[Token] = ()) -> None:
        self._by_agent: dict[str, dict[int, Token]] = {}
        self._prefix: dict[str, int] = {}
        self._entries: dict[str, tuple[int, frozenset[int]]] = {}  # the live digest
        self._crc: dict[str, int] = {}
        self._counts: dict[tuple[str, str], int] = {}
        self._floors: dict[tuple[str, str], int] = {}  # max of observed + seen_removals
        self._removals: dict[tuple[str, str], int] = {}
        self._digest: Digest = {}
        self._digest_version = -1
        self.version = 0
        self.fingerprint = 0
        """Order-independent 64-bit hash of the (agent, serial) pairs held (0 when empty)."""
        self.update(tokens)

    def add(self, token: Token) -> bool:
        """Add one token; True when it was new."""
        agent = token.agent
        own = self._by_agent.get(agent)
        if own is None:
            own = self._by_agent[agent] = {}
            self._prefix[agent] = 0
            self._crc[agent] = zlib.crc32(agent.encode())
        serial = token.serial
        if serial in own:
            return False
        own[serial] = token
        prefix = self._prefix[agent]
        while prefix in own:
            prefix += 1
        self._prefix[agent] = prefix
        if len(own) == prefix:
            self._entries[agent] = _gapless(prefix)
        else:
            self._entries[agent] = (prefix, frozenset(s for s in own if s > prefix))
        key = (token.epoch, token.action)
        if token.observed > 0:
            level = token.observed + token.seen_removals
            self._floors[key] = max(self._floors.get(key, 0), level)
        elif token.removal:
            self._counts[key] = self._counts.get(key, 0) - 1
            self._removals[key] = self._removals.get(key, 0) + 1
        else:
            self._counts[key] = self._counts.get(key, 0) + 1
        self.fingerprint = (self.fingerprint + _token_hash(self._crc[agent], serial)) & _MASK
        self.version += 1
        return True

    def update(self, tokens: Iterable[Token]) -> list[Token]:
        """Add many tokens; returns those that were new, in the order given."""
        new: list[Token] = []
        by_agent = self._by_agent
        for t in tokens:
            own = by_agent.get(t.agent)
            if own is not None and t.serial in own:
                continue  # fast path: a duplicate (most gossip is)
            if self.add(t):
                new.append(t)
        return new

    def union(self, other: TokenSet) -> TokenSet:
        """A new set holding the tokens of both (the merge of the CRDT)."""
        out = TokenSet(self)
        out.update(other)
        return out

    def count(self, epoch: str, action: str) -> int:
        """Successes minus removals of ``action`` (PDDL text) produced in ``epoch``."""
        return self._counts.get((epoch, action), 0)

    def floor(self, epoch: str, action: str) -> int:
        """The floor the observations of ``action`` in ``epoch`` set: the largest ``observed``
        less the removals made since (those held beyond its ``seen_removals``); 0: none."""
        key = (epoch, action)
        level = self._floors.get(key)
        return 0 if level is None else max(0, level - self._removals.get(key, 0))

    def removals(self, epoch: str, action: str) -> int:
        """Removal tokens of ``action`` produced in ``epoch``."""
        return self._removals.get((epoch, action), 0)

    def counts(self) -> dict[tuple[str, str], int]:
        """A copy of every (epoch, action) -> count."""
        return dict(self._counts)

    def held_by(self, agent: str) -> int:
        """Number of tokens of origin ``agent`` held."""
        own = self._by_agent.get(agent)
        return 0 if own is None else len(own)

    def own(self, agent: str) -> list[Token]:
        """The tokens of origin ``agent`` held, in serial order."""
        own = self._by_agent.get(agent)
        return [] if own is None else [own[s] for s in sorted(own)]

    def next_serial(self, agent: str) -> int:
        """The serial that ``agent``'s next own token gets (one past the highest held)."""
        own = self._by_agent.get(agent)
        return 0 if not own else max(own) + 1

    def digest(self) -> Digest:
        """A snapshot of what this set holds (see :data:`Digest`); cached until the set grows."""
        if self._digest_version != self.version:
            self._digest = dict(self._entries)  # entries are kept current by add()
            self._digest_version = self.version
        return self._digest

    def missing(self, digest: Digest, limit: int, start: int = 0) -> list[Token]:
        """Up to ``limit`` tokens held here that a set with ``digest`` lacks.

        start: rotates the order in which origin agents are visited (callers pass a tick
        number so that several neighbours do not all send the same tokens). Within an origin,
        tokens come in serial order, so a receiver's contiguous prefix grows.
        """
        out: list[Token] = []
        if limit <= 0:
            return out
        # Only origins whose digest entries differ can hold something the other lacks (equal
        # entries are mostly the same interned object: an identity check, then a comparison).
        get = digest.get
        agents = [
            a for a, entry in self._entries.items() if (e := get(a)) is not entry and e != entry
        ]
        n = len(agents)
        for i in range(n):
            agent = agents[(start + i) % n]
            own = self._by_agent[agent]
            prefix, extra = digest.get(agent, (0, _EMPTY))
            mine = self._prefix[agent]
            if len(own) == mine:  # no gaps here: we hold exactly 0..mine-1
                candidates: Iterable[int] = range(prefix, mine)
            else:
                candidates = sorted(s for s in own if s >= prefix)
            for serial in candidates:
                if serial in extra:
                    continue
                out.append(own[serial])
                if len(out) >= limit:
                    return out
        return out

    def lacks_from(self, digest: Digest) -> bool:
        """Whether a set with ``digest`` lacks at least one token held here."""
        for agent, own in self._by_agent.items():
            prefix, extra = digest.get(agent, (0, _EMPTY))
            mine = self._prefix[agent]
            if len(own) == mine:  # no gaps here: we hold exactly 0..mine-1
                if mine <= prefix:
                    continue
                if mine - prefix > len(extra) or any(s not in extra for s in range(prefix, mine)):
                    return True
            elif any(s >= prefix and s not in extra for s in own):
                return True
        return False

    def __contains__(self, token: object) -> bool:
        if not isinstance(token, Token):
            return False
        own = self._by_agent.get(token.agent)
        return own is not None and own.get(token.serial) == token

    def __iter__(self) -> Iterator[Token]:
        for own in self._by_agent.values():
            yield from own.values()

    def __len__(self) -> int:
        return sum(len(own) for own in self._by_agent.values())

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, TokenSet):
            return NotImplemented
        return len(self) == len(other) and all(t in other for t in self)

    __hash__ = None  # type: ignore[assignment]
