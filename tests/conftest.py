"""Test-wide settings: headless rendering and one torch/OpenMP thread, set before any import
picks its backend (MuJoCo chooses its GL backend when first imported)."""

from __future__ import annotations

import importlib.util
import os
import sys
from collections.abc import Callable
from pathlib import Path
from types import ModuleType

import pytest

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", os.environ["MUJOCO_GL"])
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")


@pytest.fixture
def benchmark_module() -> Callable[[str], ModuleType]:
    """Loads ``benchmarks/<name>.py`` as a module (benchmarks are scripts, not a package)."""

    def load(name: str) -> ModuleType:
        path = Path(__file__).resolve().parents[1] / "benchmarks" / f"{name}.py"
        spec = importlib.util.spec_from_file_location(name, path)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = module  # dataclasses look their module up
        try:
            spec.loader.exec_module(module)
        finally:
            sys.modules.pop(spec.name, None)
        return module

    return load


@pytest.fixture
def twin_fleet() -> Callable[..., Path]:
    """``make(tmp_path, domain, **network)``: a copy of hardware/ under ``tmp_path`` whose
    fleet_twin.yaml uses DDS domain ``domain`` (network keys overridden by ``network``) and a
    fresh key outside any repository; returns the fleet file's path."""
    import shutil

    import yaml

    from pgswarm.comms.secure import write_key

    def make(tmp_path: Path, domain: int, **network: object) -> Path:
        hw = tmp_path / "hw"
        shutil.copytree(Path(__file__).resolve().parents[1] / "hardware", hw)
        path = hw / "fleet_twin.yaml"
        data = yaml.safe_load(path.read_text())
        data["key_file"] = str(write_key(tmp_path / "fleet.key"))
        data["network"]["domain_id"] = domain
        data["network"].update(network)
        path.write_text(yaml.safe_dump(data))
        return path

    return make


@pytest.fixture
def serve_twin() -> Callable[..., object]:
    """``start(out, domain, agents, *extra, env=None)``: a ``pgswarm twin serve`` process (one
    brick per area, no camera, quiet) on DDS domain ``domain`` for ``agents`` agents, writing
    ``out/serve.json``; ``extra``: more options; ``env``: its environment (default this one's).
    Returns the ``subprocess.Popen``."""
    import subprocess

    def start(
        out: Path, domain: int, agents: int, *extra: str, env: dict[str, str] | None = None
    ) -> subprocess.Popen[bytes]:
        cmd = [sys.executable, "-m", "pgswarm.cli", "twin", "serve", "--agents", str(agents)]
        cmd += ["--bricks-per-area", "1", "--domain", str(domain), "--camera-rate", "0"]
        cmd += ["--result", str(out / "serve.json"), "--quiet", *extra]
        return subprocess.Popen(cmd, env=env)

    return start
