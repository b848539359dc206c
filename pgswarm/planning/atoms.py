"""Ground atoms and ground actions: the names every layer above planning sees.

Both print in PDDL's textual form, ``(area1-contains red-brick)`` and ``(fill-area1 red-brick)``,
and sort by (name, arguments), the canonical order used for tie-breaking everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass

from pgswarm.planning.errors import PddlError
from pgswarm.planning.sexpr import SList, Symbol, read_sexprs

__all__ = ["Action", "Atom", "parse_action", "parse_atom"]


@dataclass(frozen=True, order=True)
class Atom:
    """A ground atom: lower-case predicate and object names."""

    predicate: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return "(" + " ".join((self.predicate, *self.args)) + ")"


@dataclass(frozen=True, order=True)
class Action:
    """A ground action of a plan: lower-case schema name and object names."""

    name: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        return "(" + " ".join((self.name, *self.args)) + ")"


def _parse_ground(text: str, what: str) -> tuple[str, tuple[str, ...]]:
    nodes = read_sexprs(text)
    if len(nodes) != 1 or not isinstance(nodes[0], SList) or len(nodes[0]) == 0:
        raise PddlError(f"expected one {what} like '(name obj1 obj2)', got {text!r}")
    words: list[str] = []
    for item in nodes[0].items:
        if not isinstance(item, Symbol) or item.text.startswith(("?", ":")):
            raise PddlError(f"expected object names in {what} {text!r}, got {str(item)!r}")
        words.append(item.text)
    if words[0] in ("not", "and", "="):
        raise PddlError(f"expected one ground {what}, got the formula {text!r}")
    return words[0], tuple(words[1:])


def parse_atom(text: str) -> Atom:
    """Parse ``"(area1-contains red-brick)"`` (any case) into an Atom. Raises PddlError."""
    name, args = _parse_ground(text, "atom")
    return Atom(name, args)


def parse_action(text: str) -> Action:
    """Parse ``"(fill-area1 red-brick)"`` (any case) into an Action. Raises PddlError."""
    name, args = _parse_ground(text, "action")
    return Action(name, args)
