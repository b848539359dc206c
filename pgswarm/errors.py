"""The one exception root of pgswarm and the error kinds every layer shares.

Every error pgswarm raises on purpose is a :class:`PgswarmError`. Messages name the bad value,
where it came from (file, line, key) and, where there is a closed set, the valid choices.
Layers add their own subclasses next to the code that raises them (for example
``pgswarm.planning.errors``), always deriving from one of the classes here.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

__all__ = [
    "ConfigError",
    "InputError",
    "PgswarmError",
    "choices",
]


class PgswarmError(Exception):
    """Root of every error pgswarm raises on purpose."""


class InputError(PgswarmError):
    """Bad input from a file: names the file and, where known, the line.

    Attributes:
        path: the offending file, or None for text given directly.
        line: 1-based line number, or None when unknown.
        detail: what was wrong and what was expected.
    """

    def __init__(self, detail: str, path: str | Path | None = None, line: int | None = None):
        self.path = None if path is None else Path(path)
        self.line = line
        self.detail = detail
        if self.path is None and line is None:
            # A command-line value (no file): the detail names the flag.
            super().__init__(detail)
            return
        where = "<text>" if self.path is None else str(self.path)
        if line is not None:
            where += f":{line}"
        super().__init__(f"{where}: {detail}")


class ConfigError(InputError):
    """A configuration file (scenario YAML, model options) has a bad or missing key.

    Attributes:
        key: dotted path of the offending key, e.g. ``layouts.physical.areas.area1.capacity``.
    """

    def __init__(self, detail: str, path: str | Path | None = None, key: str | None = None):
        self.key = key
        super().__init__(detail if key is None else f"key '{key}': {detail}", path)


def choices(values: Iterable[str]) -> str:
    """Format valid choices for an error message: ``'a', 'b', 'c'``."""
    return ", ".join(repr(v) for v in sorted(values))
