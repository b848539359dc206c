"""The built wheel carries the MJCF models and the scenarios (pgswarm/assets), and pgswarm
installed from it alone (``pip install --no-deps --target DIR``, dependencies from this venv)
plans Brick Layering and serves the twin as a ROS 2 LoCoBot.

The first test checks, without building anything, that importlib.resources finds every shipped
model and scenario; the others share one build and install (about 3 s) and a twin start (about
7 s), all in the default suite."""

from __future__ import annotations

import importlib.util
import json
import os
import queue
import shutil
import signal
import subprocess
import sys
import threading
import time
import zipfile
from importlib.resources import files
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ASSETS = ROOT / "pgswarm" / "assets"
ENV = {
    **os.environ,
    "MUJOCO_GL": "egl",
    "OMP_NUM_THREADS": "1",
    "OMP_WAIT_POLICY": "PASSIVE",
    "PIP_NO_INDEX": "1",
    "PIP_DISABLE_PIP_VERSION_CHECK": "1",
}

PIP_INSTALL = (sys.executable, "-m", "pip", "install", "--no-deps", "--no-index")
FROM_TARGET = """
import sys
from pathlib import Path

import pgswarm, pgswarm.models, pgswarm.scenario

target = sys.argv.pop(1)
for p in (pgswarm.__file__, pgswarm.models.MODELS_DIR, pgswarm.scenario.SCENARIOS_DIR):
    if not Path(p).is_relative_to(target):
        sys.exit(f"{p} is not under {target}")
from pgswarm.cli import main

sys.exit(main(sys.argv[1:]))
"""
"""``python -c FROM_TARGET DIR ARGS...``: the CLI, after checking that pgswarm and its assets were
imported from DIR (the venv's editable install of the checkout is on the path too)."""
SERVE = ("twin", "serve", "--agents", "1", "--rate", "1")
"""The twin served in real time (rate 1), one robot, default camera (5 Hz, 320x240)."""


def _asset_files() -> list[str]:
    """Every file of the checkout's pgswarm/assets, as wheel member names (pgswarm/assets/...)."""
    return sorted(
        p.relative_to(ROOT).as_posix()
        for p in ASSETS.rglob("*")
        if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".pyc"
    )


def test_resources_find_every_model_and_scenario() -> None:
    """The public paths resolve through importlib.resources to pgswarm/assets, the model files
    exist there, and every scenario folder there is listed and loads by name."""
    from pgswarm import models
    from pgswarm.assets import asset_dir
    from pgswarm.errors import ConfigError
    from pgswarm.scenario import SCENARIOS_DIR, available_scenarios, load_scenario

    package = Path(str(files("pgswarm")))
    assert models.MODELS_DIR == package / "assets" / "models" == asset_dir("models")
    assert SCENARIOS_DIR == package / "assets" / "scenarios" == asset_dir("scenarios")
    for path in (
        models.ROBOT_XML,
        models.ROBOT_SCENE_XML,
        models.BRICK_XML,
        models.BRICK_SCENE_XML,
    ):
        assert path.is_file(), path
        assert path.is_relative_to(models.MODELS_DIR), path
    folders = sorted(p.name for p in models.MODELS_DIR.iterdir() if p.is_dir())
    assert {"arena", "duplo", "locobot_px100"} <= set(folders), folders
    names = available_scenarios()
    assert {"brick_layering", "two_walls"} <= set(names), names
    on_disk = sorted(p.name for p in SCENARIOS_DIR.iterdir() if (p / "scenario.yaml").is_file())
    assert names == on_disk
    for name in names:
        scenario = load_scenario(name)
        assert scenario.directory == SCENARIOS_DIR / name
        assert scenario.domain_path.is_file() and scenario.problem_path.is_file()
    with pytest.raises(ConfigError, match="'models', 'scenarios'"):
        asset_dir("meshes")


@pytest.fixture(scope="module")
def installed(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """(wheel, DIR): the wheel built from a copy of the package sources (the checkout is left
    alone: no build/ or dist/ in it) and pgswarm installed from it into DIR with --target."""
    if importlib.util.find_spec("setuptools") is None:
        pytest.skip("setuptools is not installed in this venv (the build backend)")
    work = tmp_path_factory.mktemp("packaging")
    src = work / "src"
    src.mkdir()
    for name in ("pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, src / name)
    shutil.copytree(
        ROOT / "pgswarm", src / "pgswarm", ignore=shutil.ignore_patterns("__pycache__", "*.pyc")
    )
    dist = work / "dist"
    if importlib.util.find_spec("build") is not None:
        cmd = [sys.executable, "-m", "build", "--wheel", "--no-isolation", "--outdir", str(dist)]
        cmd.append(str(src))
    else:
        cmd = [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation"]
        cmd += ["--no-index", "-w", str(dist), str(src)]
    built = subprocess.run(cmd, capture_output=True, text=True, env=ENV, cwd=work, timeout=300)
    assert built.returncode == 0, built.stdout + built.stderr
    (wheel,) = dist.glob("pgswarm-*.whl")
    target = work / "site"
    install = [*PIP_INSTALL, "--target", str(target), str(wheel)]
    done = subprocess.run(install, capture_output=True, text=True, env=ENV, cwd=work, timeout=300)
    assert done.returncode == 0, done.stdout + done.stderr
    return wheel, target


def _run_env(target: Path) -> dict[str, str]:
    return {**ENV, "PYTHONPATH": str(target)}


def test_wheel_carries_models_and_scenarios(installed: tuple[Path, Path]) -> None:
    wheel, _ = installed
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
    expected = _asset_files()
    assert any(n.endswith("locobot_px100/locobot_px100.xml") for n in expected)
    assert any(n.endswith("brick_layering/scenario.yaml") for n in expected)
    missing = [n for n in expected if n not in names]
    assert missing == [], f"not in the wheel (add them to pyproject.toml package-data): {missing}"


def test_installed_wheel_plans_brick_layering(
    installed: tuple[Path, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    """pgswarm, its models and scenarios all come from DIR; its console script plans the same
    Brick Layering plan as the checkout."""
    _, target = installed
    probe = (
        "import pgswarm, pgswarm.models as m, pgswarm.scenario as s; "
        "print(pgswarm.__file__); print(m.ROBOT_XML); print(s.load_scenario('brick_layering')"
        ".domain_path)"
    )
    out = subprocess.run(
        [sys.executable, "-c", probe],
        capture_output=True,
        text=True,
        env=_run_env(target),
        cwd=tmp_path,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    lines = out.stdout.split()
    assert len(lines) == 3, out.stdout
    for line in lines:
        assert Path(line).is_relative_to(target), line
        assert Path(line).is_file(), line

    from pgswarm.cli import main

    assert main(["plan", "--scenario", "brick_layering"]) == 0
    reference = capsys.readouterr().out
    assert reference.count("\n") >= 4
    script = target / "bin" / "pgswarm"
    cmd = [str(script)] if script.is_file() else [sys.executable, "-m", "pgswarm.cli"]
    plan = subprocess.run(
        [*cmd, "plan", "--scenario", "brick_layering"],
        capture_output=True,
        text=True,
        env=_run_env(target),
        cwd=tmp_path,
        timeout=120,
    )
    assert plan.returncode == 0, plan.stderr
    assert plan.stdout == reference


def test_installed_wheel_serves_the_twin(installed: tuple[Path, Path], tmp_path: Path) -> None:
    """``pgswarm twin serve --agents 1`` from the wheel starts serving (its progress lines run),
    serves about a second more, and stops cleanly on SIGTERM with its summary written."""
    _, target = installed
    domain = 100 + (os.getpid() * 13 + 9) % 130
    result = tmp_path / "serve.json"
    cli = (sys.executable, "-c", FROM_TARGET, str(target))
    log = tmp_path / "serve.err"
    lines: queue.Queue[str] = queue.Queue()
    with log.open("w", encoding="utf-8") as err_file:
        server = subprocess.Popen(
            [*cli, *SERVE, "--domain", str(domain), "--result", str(result)],
            stdout=subprocess.PIPE,
            stderr=err_file,
            text=True,
            env=_run_env(target),
            cwd=tmp_path,
        )
        stdout = server.stdout
        assert stdout is not None

        def _read() -> None:
            for line in stdout:
                lines.put(line)

        reader = threading.Thread(target=_read, daemon=True)
        reader.start()
        try:
            first = ""
            deadline = time.monotonic() + 180
            while not first.startswith("tick ") and server.poll() is None:
                assert time.monotonic() < deadline, "no progress line within 180 s"
                try:
                    first = lines.get(timeout=1.0)
                except queue.Empty:
                    continue
            assert first.startswith("tick "), log.read_text(encoding="utf-8")
            time.sleep(1.0)
            assert server.poll() is None, "the server stopped on its own"
            server.send_signal(signal.SIGTERM)
            code = server.wait(timeout=60)
        finally:
            if server.poll() is None:
                server.kill()
                server.wait()
    reader.join(timeout=5)
    err = log.read_text(encoding="utf-8")
    assert code == 0, err
    assert "Traceback" not in err, err
    summary = json.loads(result.read_text(encoding="utf-8"))
    assert summary["stopped"] == "SIGTERM"
    assert summary["ticks"] >= 100  # the first progress line comes at tick 100
