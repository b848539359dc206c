"""Every asset folder under models/ follows the Menagerie layout: <name>.xml, scene.xml that
includes it, README.md, LICENSE, CHANGELOG.md; both XML files compile; 2-space indentation."""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import pytest

from pgswarm.models import MODELS_DIR

FOLDERS = sorted(p for p in MODELS_DIR.iterdir() if p.is_dir() and not p.name.startswith("."))
REQUIRED = ("scene.xml", "README.md", "LICENSE", "CHANGELOG.md")


def test_models_folder_has_assets() -> None:
    names = {p.name for p in FOLDERS}
    assert {"locobot_px100", "duplo"} <= names, names


@pytest.mark.parametrize("folder", FOLDERS, ids=lambda p: p.name)
def test_folder_has_required_files(folder: Path) -> None:
    for name in REQUIRED:
        path = folder / name
        assert path.is_file(), f"{path} is missing"
        assert path.read_text(encoding="utf-8").strip(), f"{path} is empty"
    changelog = (folder / "CHANGELOG.md").read_text(encoding="utf-8")
    assert re.search(r"^## ", changelog, re.MULTILINE), f"{folder}/CHANGELOG.md has no entry"
    assert "Apache" in (folder / "LICENSE").read_text(encoding="utf-8")


def included_models(scene: Path) -> list[Path]:
    root = ET.parse(scene).getroot()
    return [scene.parent / inc.attrib["file"] for inc in root.iter("include")]


@pytest.mark.parametrize("folder", FOLDERS, ids=lambda p: p.name)
def test_scene_includes_a_model_and_both_compile(folder: Path) -> None:
    scene = folder / "scene.xml"
    assert scene.is_file(), f"{scene} is missing"
    models = included_models(scene)
    assert models, f"{scene} includes no model file"
    for model in models:
        assert model.is_file(), f"{scene} includes missing {model}"
        mujoco.MjModel.from_xml_path(str(model))
    m = mujoco.MjModel.from_xml_path(str(scene))
    assert m.nbody > 1
    assert m.opt.timestep == pytest.approx(0.002)
    assert m.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST


@pytest.mark.parametrize("folder", FOLDERS, ids=lambda p: p.name)
def test_xml_is_indented_with_two_spaces(folder: Path) -> None:
    for path in sorted(folder.glob("*.xml")):
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            indent = len(line) - len(line.lstrip(" "))
            assert "\t" not in line[: indent + 1], f"{path}:{number}: tab in indentation"
            assert indent % 2 == 0, f"{path}:{number}: odd indentation"
