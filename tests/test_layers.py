"""The import graph points down the layers (DESIGN.md): every ``import pgswarm...`` in the
package, at module level or inside a function, is read with ast and checked against the rules."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "pgswarm"

# layer -> packages it must never import (prefixes of absolute module names)
_P = "pgswarm."
ABOVE_WORLDS = tuple(_P + m for m in ("behaviors", "executive", "runner", "commands"))
"""What no world, skill, perception or shared module may import: the layers that use them."""
BACKENDS = tuple(_P + m for m in ("flat", "sim"))
ROBOT_SIDE = tuple(_P + m for m in ("skills", "grasp", "perception"))
FORBIDDEN: dict[str, tuple[str, ...]] = {
    "core": ABOVE_WORLDS + BACKENDS + ROBOT_SIDE,
    "planning": (*ABOVE_WORLDS, *BACKENDS, *ROBOT_SIDE, _P + "robot"),
    "executive": (*BACKENDS, *ROBOT_SIDE, _P + "runner"),
    "behaviors": (*BACKENDS, _P + "skills", _P + "grasp", _P + "runner"),
    "skills": ABOVE_WORLDS + BACKENDS,
    "grasp": (*ABOVE_WORLDS, *BACKENDS, _P + "skills"),
    "flat": (*ABOVE_WORLDS, _P + "sim", *ROBOT_SIDE),
    "sim": (*ABOVE_WORLDS, _P + "flat"),
    "perception": (*ABOVE_WORLDS, *BACKENDS, _P + "skills"),
    "comms": (*ABOVE_WORLDS[:1], *BACKENDS, _P + "skills", _P + "runner"),
    "hardware": ABOVE_WORLDS + BACKENDS + ROBOT_SIDE,
    # telemetry hooks into the runner and reads worlds by their attributes; it renders the
    # twin only through pgswarm.sim.render (video), never a behaviour, skill or the flat world
    "telemetry": (_P + "commands", _P + "behaviors", _P + "skills", _P + "grasp", _P + "flat"),
}
ALLOWED: dict[str, tuple[str, ...]] = {
    # the hardware world backend (a world, like the twin): the robots' skills and perception,
    # and of the twin only its ground-truth perception levels (served over DDS)
    "hardware/dds_world.py": (_P + "skills", _P + "perception", _P + "sim.oracle_sources"),
    # the fleet's measured tag map, read as perception reads tag maps
    "hardware/arena_map.py": (_P + "perception.tag_map",),
}
"""Per-module exceptions to FORBIDDEN (path under pgswarm/ -> prefixes it may import)."""


def _imports(path: Path) -> list[tuple[int, str]]:
    """(line, module) for every absolute pgswarm import in a file."""
    tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [(node.lineno, a.name) for a in node.names if a.name.startswith("pgswarm")]
        elif (
            isinstance(node, ast.ImportFrom)
            and node.level == 0
            and (node.module or "").startswith("pgswarm")
        ):
            out.append((node.lineno, str(node.module)))
    return out


def _violations(layer: str) -> list[str]:
    forbidden = FORBIDDEN[layer]
    bad = []
    for path in sorted((PACKAGE / layer).rglob("*.py")):
        allowed = ALLOWED.get(path.relative_to(PACKAGE).as_posix(), ())
        for line, module in _imports(path):
            if any(module == a or module.startswith(a + ".") for a in allowed):
                continue
            if any(module == f or module.startswith(f + ".") for f in forbidden):
                bad.append(f"{path.relative_to(PACKAGE.parent)}:{line} imports {module}")
    return bad


@pytest.mark.parametrize("layer", sorted(FORBIDDEN))
def test_layer_imports_point_down(layer: str) -> None:
    assert (PACKAGE / layer).is_dir(), f"no layer {layer}"
    assert _violations(layer) == []


def test_the_checker_sees_lazy_imports(tmp_path: Path) -> None:
    """A function-level import is found (the checker cannot pass by missing them)."""
    f = tmp_path / "m.py"
    f.write_text("def f():\n    from pgswarm.behaviors.base import Status\n    return Status\n")
    assert _imports(f) == [(2, "pgswarm.behaviors.base")]


def _importers_of(module: str, allowed: tuple[str, ...]) -> list[str]:
    """``file:line`` of every import of ``module`` (or a submodule) in the package outside the
    top-level parts ``allowed`` (folders or modules of pgswarm)."""
    bad = []
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE)
        if rel.parts[0] in allowed:
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            if any(n == module or n.startswith(module + ".") for n in names):
                bad.append(f"{rel}:{node.lineno}")
    return bad


def test_only_the_twin_and_the_arm_model_import_mujoco() -> None:
    """MuJoCo for the world is the twin's (pgswarm/sim); the arm's IK (mink) loads the model."""
    assert _importers_of("mujoco", ("sim", "grasp", "commands", "models.py")) == []


def test_only_the_hardware_package_imports_cyclonedds() -> None:
    """DDS is the hardware backend's (pgswarm/hardware); commands reach it through that package."""
    assert _importers_of("cyclonedds", ("hardware",)) == []


@pytest.mark.parametrize("neutral", ["facts.py", "core/geometry.py"])
def test_neutral_modules_import_only_the_standard_library(neutral: str) -> None:
    """pgswarm/facts.py and pgswarm/core/geometry.py sit below every layer: no pgswarm import, no
    third-party one (numpy, mujoco)."""
    import sys

    tree = ast.parse((PACKAGE / neutral).read_text(encoding="utf-8"))
    bad = []
    for node in ast.walk(tree):
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names = [node.module]
        elif isinstance(node, ast.ImportFrom):
            names = ["pgswarm (relative)"]
        bad += [n for n in names if n.split(".")[0] not in sys.stdlib_module_names]
    assert bad == []
