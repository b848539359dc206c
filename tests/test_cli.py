"""The pgswarm console command: help, version and the exit code for bad input."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from pgswarm import __version__
from pgswarm.cli import COMMANDS, build_parser, main


def test_version(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"pgswarm {__version__}"


def test_help_lists_every_subcommand(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    for name in COMMANDS:
        assert name in out


def test_every_subcommand_has_help() -> None:
    parser = build_parser()
    for name in COMMANDS:
        with pytest.raises(SystemExit) as info:
            parser.parse_args([name, "--help"])
        assert info.value.code == 0


def test_no_command_prints_help_and_fails(capsys: pytest.CaptureFixture[str]) -> None:
    assert main([]) == 1
    assert "usage" in capsys.readouterr().out


def test_console_entry_point_runs() -> None:
    out = subprocess.run(
        [sys.executable, "-m", "pgswarm.cli", "--version"], capture_output=True, text=True
    )
    assert out.returncode == 0 and __version__ in out.stdout


# Modules the light commands must not import: the detector's torch, the twin's mujoco, and the
# perception and grasp stacks (cv2, pupil_apriltags, mink, dm_control).
HEAVY = ("torch", "mujoco", "cv2", "mink", "dm_control", "pupil_apriltags")

_IMPORTS_SCRIPT = """
import contextlib, io, sys
from pgswarm.cli import main
out = io.StringIO()
with contextlib.redirect_stdout(out), contextlib.redirect_stderr(out):
    code = main(sys.argv[1:-1])
    if code != 0:
        raise SystemExit(f"main{sys.argv[1:-1]} returned {code}: {out.getvalue()}")
    with contextlib.suppress(SystemExit):
        main(["--help"])
heavy = sys.argv[-1].split(",")
print(",".join(sorted(m for m in heavy if m in sys.modules)))
"""


@pytest.mark.parametrize(
    "argv",
    [
        ["plan", "--scenario", "brick_layering"],
        [
            "plan",
            "pgswarm/assets/scenarios/brick_layering/domain.pddl",
            "pgswarm/assets/scenarios/brick_layering/problem.pddl",
        ],
    ],
)
def test_plan_and_help_import_nothing_heavy(argv: list[str]) -> None:
    """A fresh process that imports the CLI, plans and prints help has none of HEAVY loaded."""
    root = Path(__file__).resolve().parents[1]
    out = subprocess.run(
        [sys.executable, "-c", _IMPORTS_SCRIPT, *argv, ",".join(HEAVY)],
        capture_output=True,
        text=True,
        cwd=root,
    )
    assert out.returncode == 0, out.stderr
    loaded = out.stdout.strip()
    assert not loaded, f"`pgswarm {' '.join(argv)}` and --help imported heavy modules: {loaded}"


def test_version_registers_no_subcommand() -> None:
    """``--version`` answers without importing the subcommand modules."""
    script = (
        "import contextlib, sys\n"
        "from pgswarm.cli import main\n"
        "with contextlib.suppress(SystemExit):\n"
        "    main(['--version'])\n"
        "print(sorted(m for m in sys.modules if m.startswith('pgswarm.commands.')))\n"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.splitlines() == [f"pgswarm {__version__}", "[]"]


def test_a_subcommand_imports_only_its_own_module() -> None:
    """``pgswarm plan ...`` registers ``plan`` alone; the other command modules stay unloaded."""
    script = (
        "import contextlib, io, sys\n"
        "from pgswarm.cli import main\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    assert main(['plan', '--scenario', 'brick_layering']) == 0\n"
        "print(sorted(m for m in sys.modules if m.startswith('pgswarm.commands.')\n"
        "             and not m.startswith('pgswarm.commands._')))\n"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "['pgswarm.commands.plan']"  # shared _helpers aside


def test_help_epilog_lists_every_exit_code_and_run_outcome(
    capsys: pytest.CaptureFixture[str],
) -> None:
    from pgswarm.exit_codes import EXIT_CODES, OUTCOME_EXIT

    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    for code, meaning in EXIT_CODES.items():
        assert f"{code:<4} {meaning}" in out
    for outcome in OUTCOME_EXIT:
        assert outcome in out


def test_every_subcommand_help_lists_the_exit_codes(capsys: pytest.CaptureFixture[str]) -> None:
    for args in (["run"], ["plan"], ["view"], ["bench"], ["demo"], ["perception", "fit-noise"]):
        with pytest.raises(SystemExit):
            main([*args, "--help"])
        assert "exit codes:" in capsys.readouterr().out, args


def test_ctrl_c_anywhere_is_one_line_and_exit_130(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    from pgswarm.commands import plan

    def interrupted(_args: object) -> int:
        raise KeyboardInterrupt

    monkeypatch.setattr(plan, "run", interrupted)
    assert main(["plan", "brick_layering"]) == 130
    assert capsys.readouterr().err == "pgswarm plan: interrupted\n"


def test_quiet_and_agents_are_accepted_everywhere() -> None:
    parser = build_parser()
    assert parser.parse_args(["view", "brick_layering", "--agents", "2", "--quiet"]).robots == 2
    assert parser.parse_args(["bench", "grasp", "--quiet"]).quiet
    assert (
        parser.parse_args(["demo", "two_walls", "--quiet", "--agents", "4"]).scenario == "two_walls"
    )
    assert parser.parse_args(["perception", "fit-noise", "--quiet"]).quiet
