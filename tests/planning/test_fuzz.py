"""Seeded mutation fuzz of the PDDL reader: every broken file parses or is rejected cleanly.

Mutations of the shipped scenario files and of small classic domains (delete, duplicate, swap
and replace tokens; unbalance parentheses; inject junk characters; truncate; nest deeply;
blow up to the size limit; undecodable bytes). For every case the reader must either parse
or raise a :class:`PgswarmError` whose message is one line naming ``file:line``, within a
time bound (no hang). ~300 cases in the default suite, ~3000 under ``-m slow``; the tally
(parsed / rejected / crashed / hung) is printed (``pytest -s``).
"""

from __future__ import annotations

import random
import re
import signal
import time
from collections import Counter
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from pgswarm.errors import PgswarmError
from pgswarm.planning import load_problem, parse_domain, parse_problem
from pgswarm.planning.sexpr import MAX_DEPTH, MAX_TEXT_CHARS

from .conftest import DATA, SCENARIOS

PAIRS: tuple[tuple[Path, Path], ...] = (
    (SCENARIOS / "brick_layering" / "domain.pddl", SCENARIOS / "brick_layering" / "problem.pddl"),
    (SCENARIOS / "two_walls" / "domain.pddl", SCENARIOS / "two_walls" / "problem.pddl"),
    (DATA / "blocksworld-domain.pddl", DATA / "blocksworld-sussman.pddl"),
    (DATA / "blocksworld-domain.pddl", DATA / "blocksworld-reverse4.pddl"),
    (DATA / "gripper-domain.pddl", DATA / "gripper-4.pddl"),
    (DATA / "logistics-domain.pddl", DATA / "logistics-2cities.pddl"),
    (DATA / "pigeonhole-domain.pddl", DATA / "pigeonhole-3in2.pddl"),
)
"""(domain, problem) pairs that parse unmutated."""

CASE_SECONDS = 20.0
"""Time bound of one case [s]: generous, the largest cases read ~1 MB on a loaded 2-core CPU."""

_TOKENS = re.compile(r"\s+|;[^\n]*|[()]|[^\s();]+")
_JUNK = ("\x00", ",", "#|", "|#", '"', "\u00e9", "\u2603", "\ufeff", "\t", "\r", "\x7f", "{", "`")
_WORDS = ("and", "not", "or", "either", "-", "?x", ":action", ":effect", "=", "define", "object")


class HungError(Exception):
    """A case ran past its time bound."""


@contextmanager
def _time_bound(seconds: float) -> Iterator[None]:
    def alarm(signum: int, frame: object) -> None:
        raise HungError(f"case ran longer than {seconds} s")

    old = signal.signal(signal.SIGALRM, alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


def _tokens(text: str) -> list[str]:
    return [m.group() for m in _TOKENS.finditer(text)]


def _mutate(text: str, rng: random.Random, kind: str | None = None) -> tuple[str, str]:
    """One random mutation of ``text`` (of the given kind, or a random one): (kind, new text)."""
    toks = _tokens(text)
    n = len(toks)
    if n < 2:
        return "empty", ""
    kind = kind or rng.choice(
        (
            "delete",
            "duplicate",
            "swap",
            "replace",
            "paren",
            "junk",
            "truncate",
            "nest",
            "word",
            "several",
            "huge",
        )
    )
    if kind == "huge" and rng.random() > 0.02:  # keep the slow ~1 MB cases rare
        kind = "nest"
    if kind == "forced-huge":
        kind = "huge"
    if kind == "delete":
        i = rng.randrange(n)
        toks[i : i + rng.randint(1, 3)] = []
    elif kind == "duplicate":
        i = rng.randrange(n)
        toks.insert(i, toks[i] if rng.random() < 0.7 else " ".join(toks[i : i + 5]))
    elif kind == "swap":
        i, j = rng.randrange(n), rng.randrange(n)
        toks[i], toks[j] = toks[j], toks[i]
    elif kind == "replace":
        toks[rng.randrange(n)] = rng.choice(toks)
    elif kind == "paren":
        i = rng.randrange(n)
        parens = [k for k, t in enumerate(toks) if t in "()"]
        if rng.random() < 0.5 or not parens:
            toks.insert(i, rng.choice("()"))
        else:
            del toks[rng.choice(parens)]
    elif kind == "junk":
        toks.insert(rng.randrange(n), "".join(rng.choice(_JUNK) for _ in range(rng.randint(1, 4))))
    elif kind == "truncate":
        return kind, text[: rng.randrange(len(text))]
    elif kind == "nest":
        depth = rng.choice((MAX_DEPTH - 5, MAX_DEPTH, MAX_DEPTH + 1, 1_000, 100_000))
        head = rng.choice(("(", "(and ", "(not ", "(p ?x "))
        close = ")" * (depth if rng.random() < 0.8 else rng.randrange(depth))
        toks.insert(rng.randrange(n), head * depth + close)
    elif kind == "word":
        toks.insert(rng.randrange(n), f" {rng.choice(_WORDS)} ")
    elif kind == "several":
        for _ in range(rng.randint(2, 6)):
            text = _mutate(text, rng)[1]
        return kind, text
    else:  # huge: pad with balanced filler to just under or just over the size limit
        filler = rng.choice(("; padding\n", "(on a b)\n", " x", "(" + " ".join(toks[:8]) + ")\n"))
        room = MAX_TEXT_CHARS - len(text) + rng.choice((-len(filler), 10))
        i = rng.randrange(n)
        toks.insert(i, filler * (room // len(filler) + (room > 0 and room % len(filler) > 0)))
    return kind, "".join(toks)


def _check(run: Callable[[], object], where: str) -> str:
    """Run one case: 'parsed' or 'rejected'; raises AssertionError on an unclean outcome."""
    try:
        with _time_bound(CASE_SECONDS):
            run()
    except HungError:
        raise
    except PgswarmError as exc:
        msg = str(exc)
        assert "\n" not in msg, f"{where}: message of more than one line: {msg[:300]!r}"
        assert len(msg) < 1_000, f"{where}: message of {len(msg)} characters: {msg[:300]!r}"
        assert re.search(r"\.pddl:\d+: ", msg), f"{where}: no file:line in {msg!r}"
        return "rejected"
    return "parsed"


def _fuzz(cases: int, seed: int, tmp_path: Path) -> Counter[str]:
    rng = random.Random(seed)
    tally: Counter[str] = Counter()
    failures: list[str] = []
    for case in range(cases):
        dpath, ppath = rng.choice(PAIRS)
        dtext, ptext = dpath.read_text(), ppath.read_text()
        target = rng.choice(("domain", "problem"))
        force = "forced-huge" if case in (cases // 3, 2 * cases // 3) else None
        if target == "domain":
            kind, dtext = _mutate(dtext, rng, force)
        else:
            kind, ptext = _mutate(ptext, rng, force)
        where = f"case {case} (seed {seed}, {kind} of {target} {ppath.stem})"

        def run(dtext: str = dtext, ptext: str = ptext, d: Path = dpath, p: Path = ppath) -> None:
            parse_problem(ptext, parse_domain(dtext, d), p)

        start = time.perf_counter()
        try:
            tally[_check(run, where)] += 1
        except HungError:
            tally["hung"] += 1
            failures.append(f"{where}: hung (over {CASE_SECONDS} s)")
        except AssertionError as exc:
            tally["unclean"] += 1
            failures.append(str(exc))
        except Exception as exc:
            tally["crashed"] += 1
            failures.append(f"{where}: crashed with {type(exc).__name__}: {str(exc)[:200]}")
        tally["max_ms"] = max(tally["max_ms"], round(1000 * (time.perf_counter() - start)))
    # A few cases through the file reader: undecodable bytes and the size check on disk.
    for case, data in enumerate(_byte_cases(rng)):
        d = tmp_path / f"fuzz-{case}-domain.pddl"
        d.write_bytes(data)
        try:
            tally[_check(lambda d=d: load_problem(d, PAIRS[0][1]), f"bytes case {case}")] += 1
        except AssertionError as exc:
            tally["unclean"] += 1
            failures.append(str(exc))
        except Exception as exc:
            tally["crashed"] += 1
            failures.append(f"bytes case {case}: crashed with {type(exc).__name__}: {exc}")
    counts = {k: tally[k] for k in ("parsed", "rejected", "crashed", "unclean", "hung")}
    print(f"\nPDDL fuzz seed {seed}: {cases + 4} cases: {counts}; slowest {tally['max_ms']} ms")
    assert not failures, "\n".join(failures[:20])
    return tally


def _byte_cases(rng: random.Random) -> list[bytes]:
    base = PAIRS[0][0].read_bytes()
    i = rng.randrange(len(base))
    return [
        base[:i] + b"\xff\xfe" + base[i:],
        base[:i] + b"\xc3" + base[i:],
        base.replace(b"\n", b"\r\n"),
        b"(" * (4 * MAX_TEXT_CHARS + 1),
    ]


def test_mutated_pddl_parses_or_fails_cleanly(tmp_path: Path) -> None:
    tally = _fuzz(300, seed=0, tmp_path=tmp_path)
    assert tally["parsed"] + tally["rejected"] == 304
    assert tally["rejected"] > 150  # the mutations do break most files


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_mutated_pddl_parses_or_fails_cleanly_many(seed: int, tmp_path: Path) -> None:
    tally = _fuzz(1_000, seed=seed, tmp_path=tmp_path)
    assert tally["parsed"] + tally["rejected"] == 1_004


@pytest.mark.parametrize(
    ("section", "inner"),
    [(":predicates", "("), (":predicates", "(p "), (":action a :effect", "(and ")],
)
def test_deep_nesting_is_a_one_line_error_with_the_limit(section: str, inner: str) -> None:
    """The bug: 100k parentheses deep in :predicates raised RecursionError."""
    depth = 100_000
    text = f"(define (domain d)\n  (:predicates (p))\n  ({section}\n{inner * depth}{')' * depth}))"
    with pytest.raises(PgswarmError) as info:
        parse_domain(text, "deep.pddl")
    msg = str(info.value)
    assert msg.startswith("deep.pddl:4: syntax error: parentheses nested deeper than 100 levels")
    assert "\n" not in msg


def test_size_and_symbol_limits_are_stated() -> None:
    with pytest.raises(PgswarmError, match=r"big\.pddl:1: file too large: .* limit is 1,000,000"):
        parse_domain(" " * (MAX_TEXT_CHARS + 1), "big.pddl")
    with pytest.raises(PgswarmError, match=r"long\.pddl:2: syntax error: symbol .* limit is 1,000"):
        parse_domain("(define\n" + "x" * 5_000 + ")", "long.pddl")
