"""A small s-expression reader for PDDL that keeps line numbers for error messages.

Symbols are lower-cased (PDDL is case-insensitive). Comments run from ``;`` to the end of the
line. Every node remembers the 1-based line it starts on, so later checks can point at it.

A variable written against the name before it without a space, ``(aircraft?a)``, is read as two
symbols (``aircraft ?a``), as other planners' readers do (``?`` cannot occur inside a PDDL
name); with ``strict=True`` it is an error naming the line.

Limits (stated in the errors that enforce them): a text of at most :data:`MAX_TEXT_CHARS`
characters, lists nested at most :data:`MAX_DEPTH` deep, symbols of at most
:data:`MAX_SYMBOL_CHARS` characters. Real PDDL stays far inside them; they keep a hostile or
broken file from exhausting the stack or memory.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from pgswarm.planning.errors import PddlError

__all__ = ["MAX_DEPTH", "MAX_SYMBOL_CHARS", "MAX_TEXT_CHARS", "SList", "Symbol", "read_sexprs"]

MAX_TEXT_CHARS = 1_000_000
"""Largest PDDL text the reader accepts [characters] (about 1 MB; the shipped files are 2 kB)."""
MAX_DEPTH = 100
"""Deepest nesting of parentheses the reader accepts (real PDDL nests under 10)."""
MAX_SYMBOL_CHARS = 1_000
"""Longest symbol (name, variable, keyword) the reader accepts [characters]."""
_SHOW_CHARS = 120
"""Longest text of a node shown in an error message [characters]."""


_TOKENS = re.compile(r"\s+|;[^\n]*|[()]|[^\s();]+")
"""One token: whitespace, a comment (to the end of the line), a parenthesis or a symbol."""
_SYMBOL_PUNCTUATION = "-_?:=.<>+*/!@#$%&~^[]{}'\""
"""Characters a symbol may hold besides letters and digits."""
_PLAIN = re.compile(r"[a-z0-9\-_?:=.<>+*/!@#$%&~^\[\]{}'\"]*")
"""A symbol of ASCII letters, digits and the allowed punctuation (the fast path)."""


def _clip(text: str) -> str:
    """Shorten ``text`` for an error message."""
    return text if len(text) <= _SHOW_CHARS else text[: _SHOW_CHARS - 3] + "..."


@dataclass(frozen=True)
class Symbol:
    """An atom of the text: a name, variable (``?x``), keyword (``:action``) or number."""

    text: str
    line: int

    def __str__(self) -> str:
        return self.text


@dataclass(frozen=True)
class SList:
    """A parenthesised list; ``line`` is where its opening parenthesis is."""

    items: tuple[SList | Symbol, ...]
    line: int

    def __len__(self) -> int:
        return len(self.items)

    def __str__(self) -> str:
        """The list as text, shortened to about 120 characters with '...' (error messages)."""
        parts: list[str] = []
        size = 0
        for item in self.items:
            text = str(item)
            parts.append(text)
            size += len(text) + 1
            if size > _SHOW_CHARS:
                break
        return _clip("(" + " ".join(parts) + ")")


def read_sexprs(
    text: str, path: str | Path | None = None, *, strict: bool = False
) -> list[SList | Symbol]:
    """Parse every top-level s-expression of ``text``.

    path: the file the text came from, for error messages (None for text given directly).
    strict: refuse a ``?`` inside a symbol (``aircraft?a``) instead of splitting it there.
    Raises PddlError on unbalanced parentheses, unexpected characters, or a text beyond the
    limits (:data:`MAX_TEXT_CHARS`, :data:`MAX_DEPTH`, :data:`MAX_SYMBOL_CHARS`).
    """
    if len(text) > MAX_TEXT_CHARS:
        raise PddlError(
            f"file too large: {len(text):,} characters; the PDDL reader's limit is "
            f"{MAX_TEXT_CHARS:,}",
            path,
            1,
        )
    stack: list[tuple[list[SList | Symbol], int]] = []
    top: list[SList | Symbol] = []
    line = 1
    for match in _TOKENS.finditer(text):
        tok = match.group()
        c = tok[0]
        if c == "(":
            if len(stack) >= MAX_DEPTH:
                raise PddlError(
                    f"syntax error: parentheses nested deeper than {MAX_DEPTH} levels (the PDDL "
                    f"reader's nesting limit; the outermost '(' is on line {stack[0][1]})",
                    path,
                    line,
                )
            stack.append(([], line))
        elif c == ")":
            if not stack:
                raise PddlError("syntax error: unexpected ')' with no matching '('", path, line)
            items, start = stack.pop()
            node = SList(tuple(items), start)
            (stack[-1][0] if stack else top).append(node)
        elif c == ";":
            continue
        elif c.isspace():
            line += tok.count("\n")
        else:
            word = tok.lower()
            if len(tok) > MAX_SYMBOL_CHARS:
                raise PddlError(
                    f"syntax error: symbol {_clip(word)!r} is {len(tok):,} characters long; the "
                    f"PDDL reader's limit is {MAX_SYMBOL_CHARS:,}",
                    path,
                    line,
                )
            if _PLAIN.fullmatch(word) is None and any(
                not (ch.isalnum() or ch in _SYMBOL_PUNCTUATION) for ch in word
            ):
                raise PddlError(
                    f"syntax error: unexpected characters in {_clip(word)!r}", path, line
                )
            into = stack[-1][0] if stack else top
            cut = word.find("?", 1)
            if cut < 0:
                into.append(Symbol(word, line))
                continue
            if strict:
                raise PddlError(
                    f"syntax error: '?' inside the symbol {_clip(word)!r}; write a space before "
                    f"the variable ('{word[:cut]} {word[cut:]}')",
                    path,
                    line,
                )
            start = 0
            while cut >= 0:
                into.append(Symbol(word[start:cut], line))
                start, cut = cut, word.find("?", cut + 1)
            into.append(Symbol(word[start:], line))
    if stack:
        outer = f" (inside the '(' of line {stack[0][1]})" if len(stack) > 1 else ""
        raise PddlError(
            f"syntax error: '(' opened here is never closed{outer}; expected ')'",
            path,
            stack[-1][1],
        )
    return top
