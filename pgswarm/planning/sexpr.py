"""A small s-expression reader for PDDL that keeps line numbers for error messages.

Symbols are lower-cased (PDDL is case-insensitive). Comments run from ``;`` to the end of the
line. Every node remembers the 1-based line it starts on, so later checks can point at it.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from pgswarm.planning.errors import PddlError

__all__ = ["SList", "Symbol", "read_sexprs"]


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
        return "(" + " ".join(str(item) for item in self.items) + ")"


def read_sexprs(text: str, path: str | Path | None = None) -> list[SList | Symbol]:
    """Parse every top-level s-expression of ``text``.

    path: the file the text came from, for error messages (None for text given directly).
    Raises PddlError on unbalanced parentheses or unexpected characters.
    """
    stack: list[tuple[list[SList | Symbol], int]] = []
    top: list[SList | Symbol] = []
    line = 1
    i = 0
    n = len(text)
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
            i += 1
        elif c.isspace():
            i += 1
        elif c == ";":
            while i < n and text[i] != "\n":
                i += 1
        elif c == "(":
            stack.append(([], line))
            i += 1
        elif c == ")":
            if not stack:
                raise PddlError("syntax error: unexpected ')' with no matching '('", path, line)
            items, start = stack.pop()
            node = SList(tuple(items), start)
            (stack[-1][0] if stack else top).append(node)
            i += 1
        else:
            j = i
            while j < n and not text[j].isspace() and text[j] not in "();":
                j += 1
            word = text[i:j].lower()
            if any(not (ch.isalnum() or ch in "-_?:=.<>+*/!@#$%&~^[]{}'\"") for ch in word):
                raise PddlError(f"syntax error: unexpected characters in {word!r}", path, line)
            (stack[-1][0] if stack else top).append(Symbol(word, line))
            i = j
    if stack:
        outer = f" (inside the '(' of line {stack[0][1]})" if len(stack) > 1 else ""
        raise PddlError(
            f"syntax error: '(' opened here is never closed{outer}; expected ')'",
            path,
            stack[-1][1],
        )
    return top
