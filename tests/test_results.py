"""Result files: output paths checked up front, atomic writes, self-describing metadata."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pgswarm.errors import InputError
from pgswarm.results import (
    atomic_path,
    atomic_write_text,
    check_output,
    metadata,
    scenario_identity,
    utc_now,
    write_json,
)


def test_check_output_accepts_new_files_and_missing_folders(tmp_path: Path) -> None:
    assert check_output(tmp_path / "a.json", "--json") == tmp_path / "a.json"
    assert check_output(tmp_path / "new" / "deeper" / "a.png", "--png", (".png",))


@pytest.mark.parametrize(
    ("name", "suffixes", "message"),
    [
        ("", None, "expected a file path"),
        (".", None, "expected a file path"),
        ("dir", None, "is a folder"),
        ("x.gif", (".png",), "unknown extension '.gif'; extensions: '.png'"),
        ("x", (".png",), "unknown extension '(none)'"),
        ("file/x.json", None, "is not a folder"),
        ("exists.json", None, "file exists; pass --force to replace it"),
    ],
)
def test_check_output_refuses(
    tmp_path: Path, name: str, suffixes: tuple[str, ...] | None, message: str
) -> None:
    (tmp_path / "dir").mkdir()
    (tmp_path / "file").write_text("")
    (tmp_path / "exists.json").write_text("{}")
    path = name if name in ("", ".") else tmp_path / name
    with pytest.raises(InputError, match=message.replace("(", r"\(").replace(")", r"\)")):
        check_output(path, "--json", suffixes)


def test_check_output_force_allows_an_existing_file(tmp_path: Path) -> None:
    (tmp_path / "r.json").write_text("{}")
    assert check_output(tmp_path / "r.json", "--json", force=True)


def test_unwritable_folder(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="not writable"):
        check_output("/proc/pgswarm/r.json", "--json")


def test_atomic_write_replaces_whole_and_leaves_no_debris(tmp_path: Path) -> None:
    out = tmp_path / "r.json"
    out.write_text("old")
    write_json(out, {"a": 1})
    assert json.loads(out.read_text()) == {"a": 1}
    with pytest.raises(RuntimeError), atomic_path(out) as tmp:
        tmp.write_text("half")
        raise RuntimeError("interrupted mid-write")
    assert json.loads(out.read_text()) == {"a": 1}  # the old file is untouched
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.json"]
    atomic_write_text(tmp_path / "sub" / "t.txt", "hi")
    assert (tmp_path / "sub" / "t.txt").read_text() == "hi"


def test_metadata_names_version_commit_command_times_and_scenario(tmp_path: Path) -> None:
    from pgswarm import __version__
    from pgswarm.scenario import load_scenario

    folder = load_scenario("brick_layering").directory
    meta = metadata(utc_now(), 1.23456, folder, argv=["pgswarm", "run"], noise_model=None)
    assert meta["pgswarm"] == __version__ and meta["commit"]
    assert meta["command"] == ["pgswarm", "run"] and meta["wall_s"] == 1.235
    assert meta["started_utc"].endswith("Z") and "noise_model" in meta
    assert meta["scenario"]["sha256"] == scenario_identity(folder)["sha256"]


def test_scenario_hash_changes_with_its_content(tmp_path: Path) -> None:
    import shutil

    from pgswarm.scenario import load_scenario

    copy = tmp_path / "scn"
    shutil.copytree(load_scenario("brick_layering").directory, copy)
    before = scenario_identity(copy)["sha256"]
    (copy / "problem.pddl").write_text((copy / "problem.pddl").read_text() + "\n")
    assert scenario_identity(copy)["sha256"] != before


def test_the_two_seed_limits_agree() -> None:
    from pgswarm.commands._common import SEED_MAX
    from pgswarm.runner import SEED_MAX as RUNNER_SEED_MAX

    assert SEED_MAX == RUNNER_SEED_MAX == 2**32 - 1
