"""Lazy package exports (PEP 562): the same public API as eager imports, loaded on first use."""

from __future__ import annotations

import ast
import importlib
import subprocess
import sys
from pathlib import Path

import pytest

from pgswarm._lazy import lazy_exports

LAZY_PACKAGES = (
    "pgswarm.perception",
    "pgswarm.perception.detector",
    "pgswarm.sim",
    "pgswarm.grasp",
)


def _type_checking_imports(package: str) -> dict[str, str]:
    """Name -> module of the ``from M import N`` lines under ``if TYPE_CHECKING:``."""
    module = importlib.import_module(package)
    assert module.__file__ is not None
    tree = ast.parse(Path(module.__file__).read_text())
    found: dict[str, str] = {}
    for node in tree.body:
        if isinstance(node, ast.If) and ast.unparse(node.test) == "TYPE_CHECKING":
            for stmt in node.body:
                assert isinstance(stmt, ast.ImportFrom) and stmt.module is not None
                found.update({alias.name: stmt.module for alias in stmt.names})
    return found


@pytest.mark.parametrize("package", LAZY_PACKAGES)
def test_all_exports_and_type_checking_imports_agree(package: str) -> None:
    module = importlib.import_module(package)
    assert sorted(module.__all__) == sorted(module._EXPORTS)
    assert _type_checking_imports(package) == module._EXPORTS


@pytest.mark.parametrize("package", LAZY_PACKAGES)
def test_every_public_name_resolves_from_its_module(package: str) -> None:
    module = importlib.import_module(package)
    for name, source in module._EXPORTS.items():
        assert getattr(module, name) is getattr(importlib.import_module(source), name)
    assert set(module.__all__) <= set(dir(module))


def test_unknown_name_raises_attribute_error() -> None:
    import pgswarm.sim

    with pytest.raises(AttributeError, match=r"'pgswarm\.sim' has no attribute 'Nope'"):
        pgswarm.sim.Nope  # noqa: B018
    assert not hasattr(pgswarm.sim, "Nope")


def test_importing_a_package_imports_no_submodule() -> None:
    """Importing the packages (and the detector's weights path) loads neither torch nor mujoco."""
    script = (
        "import sys\n"
        f"for name in {LAZY_PACKAGES!r}: __import__(name)\n"
        "from pgswarm.perception.detector import SHIPPED_WEIGHTS\n"
        "print(sorted(m for m in ('torch', 'mujoco', 'cv2', 'mink') if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "[]"


def test_lazy_exports_caches_the_value() -> None:
    module = type(sys)("pgswarm_lazy_probe")
    sys.modules[module.__name__] = module
    try:
        getattr_, dir_ = lazy_exports(module.__name__, {"sqrt": "math"})
        import math

        assert getattr_("sqrt") is math.sqrt
        assert module.__dict__["sqrt"] is math.sqrt
        assert "sqrt" in dir_()
    finally:
        del sys.modules[module.__name__]
