"""One CLI grammar across the subcommands: the SCENARIO positional, ``--out DIR`` a folder,
``--quiet`` everywhere, enumerated options with ``choices`` (others rejected, exit 2) and every
default shown once in --help."""

from __future__ import annotations

import argparse
from collections.abc import Iterator
from pathlib import Path

import pytest

from pgswarm.cli import build_parser, main
from pgswarm.commands._common import HelpFormatter


def _leaves(
    parser: argparse.ArgumentParser, name: str = "pgswarm"
) -> Iterator[tuple[str, argparse.ArgumentParser]]:
    """Every (sub)command parser that takes arguments of its own (no further subcommands)."""
    subs = [a for a in parser._actions if isinstance(a, argparse._SubParsersAction)]
    if not subs:
        yield name, parser
    for sub in subs:
        for child, p in sub.choices.items():
            yield from _leaves(p, f"{name} {child}")


LEAVES = dict(_leaves(build_parser()))


def test_the_leaves_are_all_the_commands() -> None:
    """The help walk reaches every registered subcommand (so every check below covers it)."""
    from pgswarm.cli import COMMANDS

    assert {n.split()[1] for n in LEAVES} == set(COMMANDS)
    assert "pgswarm detector dataset" in LEAVES and "pgswarm perception fit-noise" in LEAVES


@pytest.mark.parametrize("name", sorted(LEAVES))
def test_help_shows_each_default_once_and_takes_quiet(name: str) -> None:
    parser = LEAVES[name]
    assert issubclass(parser.formatter_class, HelpFormatter), name
    assert "exit codes:" in parser.format_help(), name
    formatter = parser.formatter_class(prog=parser.prog)
    for action in parser._actions:
        if not action.option_strings or isinstance(action, argparse._HelpAction):
            continue
        text = formatter._get_help_string(action)
        assert text.count("(default") <= 1, (name, action.dest, text)
        if action.default not in (None, False, [], argparse.SUPPRESS):
            assert "default" in text, (name, action.dest, text)
    assert any(a.dest == "quiet" for a in parser._actions), name


@pytest.mark.parametrize("name", sorted(LEAVES))
def test_scenario_is_the_positional_and_out_a_folder(name: str) -> None:
    for action in LEAVES[name]._actions:
        if action.dest == "scenario" and not action.option_strings:
            assert action.metavar == "SCENARIO", name
        if "--scenario" in action.option_strings:  # kept only as an alias of the positional
            assert "same as SCENARIO" in (action.help or ""), name
        if "--out" in action.option_strings:
            assert action.metavar == "DIR", name
        assert "--output" not in action.option_strings, name


@pytest.mark.parametrize(
    "args",
    [
        ["run", "brick_layering", "--world", "moon"],
        ["run", "brick_layering", "--perception", "psychic"],
        ["bench", "walk"],
        ["bench", "grasp", "--perception", "psychic"],
        ["detector", "fly"],
        ["perception", "guess"],
    ],
)
def test_a_bad_choice_is_a_usage_error_listing_the_choices(
    args: list[str], capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as info:
        main(args)
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert "invalid choice" in err and "choose from" in err


def test_demo_out_is_a_folder_checked_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert main(["demo", "--out", str(tmp_path / "demo.json")]) == 1
    assert "--out: expected a folder, not a file name" in capsys.readouterr().err
    (tmp_path / "flat.png").write_bytes(b"earlier")
    brick = str(Path("pgswarm/assets/scenarios/brick_layering"))
    assert main(["demo", brick, "--out", str(tmp_path)]) == 1
    assert "file exists; pass --force" in capsys.readouterr().err
    assert (tmp_path / "flat.png").read_bytes() == b"earlier"
