"""Lazy public names for a package ``__init__`` (PEP 562), so importing a package stays cheap.

A package that re-exports names from heavy submodules (torch, mujoco, cv2) lists them once in an
``exports`` map and binds the two functions this module makes::

    _EXPORTS = {"Renderer": "pgswarm.sim.render", ...}
    if not TYPE_CHECKING:
        __getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)

The submodule is imported on the first access of one of its names (``pkg.Name`` or
``from pkg import Name``), and the value is then cached in the package, so later accesses cost
nothing. Keep ``__all__`` and an ``if TYPE_CHECKING:`` block of the same imports beside the map,
so type checkers see the names; ``tests/test_lazy.py`` checks that the three agree.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable, Mapping
from typing import Any

__all__ = ["lazy_exports"]


def lazy_exports(
    package: str, exports: Mapping[str, str]
) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The module-level ``__getattr__`` and ``__dir__`` for ``package``.

    package: the package's ``__name__`` (already in ``sys.modules``); exports: public name ->
    the absolute name of the submodule that defines it.
    """
    namespace = sys.modules[package].__dict__

    def getattr_(name: str) -> Any:
        module = exports.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module), name)
        namespace[name] = value
        return value

    def dir_() -> list[str]:
        return sorted(set(namespace) | set(exports))

    return getattr_, dir_
