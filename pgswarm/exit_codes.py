"""The ``pgswarm`` command's exit codes: one per way a command can end (README, ``--help``)."""

from __future__ import annotations

__all__ = [
    "EXIT_BAD_INPUT",
    "EXIT_CODES",
    "EXIT_GOAL_NOT_HELD",
    "EXIT_INTERRUPTED",
    "EXIT_NO_AGENTS",
    "EXIT_OK",
    "EXIT_REPLAN_STORM",
    "EXIT_REPLAY_MISMATCH",
    "EXIT_TICK_LIMIT",
    "EXIT_UNSOLVABLE",
    "EXIT_USAGE",
    "OUTCOME_EXIT",
    "exit_epilog",
]

EXIT_OK = 0
"""Success: a plan found, a run completed (world goal held), a command done."""
EXIT_BAD_INPUT = 1
"""Bad input: a file, key or value that is wrong (the message names it)."""
EXIT_USAGE = 2
"""Command-line usage error (unknown option, missing argument), as argparse reports it."""
EXIT_UNSOLVABLE = 3
"""``plan``: the problem has no plan."""
EXIT_TICK_LIMIT = 4
"""``run``: the tick limit ran out first."""
EXIT_GOAL_NOT_HELD = 5
"""``run``: every agent believes the goal reached, but the world does not hold it."""
EXIT_NO_AGENTS = 6
"""``run``: events removed every agent."""
EXIT_REPLAN_STORM = 7
"""``run``: the agents kept replanning without any brick moving."""
EXIT_REPLAY_MISMATCH = 8
"""``replay``: a replayed perception estimate differs from the recorded one."""
EXIT_INTERRUPTED = 130
"""Ctrl-C: stopped from outside (a partial result is written, marked interrupted)."""

OUTCOME_EXIT: dict[str, int] = {
    "completed": EXIT_OK,
    "tick_limit": EXIT_TICK_LIMIT,
    "goal_not_held": EXIT_GOAL_NOT_HELD,
    "no_agents": EXIT_NO_AGENTS,
    "replan_storm": EXIT_REPLAN_STORM,
    "interrupted": EXIT_INTERRUPTED,
}
"""A run's outcome -> the exit code of ``pgswarm run``."""

EXIT_CODES: dict[int, str] = {
    EXIT_OK: "success (plan found; run completed with the world goal held)",
    EXIT_BAD_INPUT: "bad input (the message names the file, key and valid values)",
    EXIT_USAGE: "command-line usage error",
    EXIT_UNSOLVABLE: "plan: the problem is unsolvable",
    EXIT_TICK_LIMIT: "run: tick limit reached",
    EXIT_GOAL_NOT_HELD: "run: agents done but the world does not hold the goal",
    EXIT_NO_AGENTS: "run: no agents left",
    EXIT_REPLAN_STORM: "run: replanning storm (no progress)",
    EXIT_REPLAY_MISMATCH: "replay: a replayed estimate differs from the recorded one",
    EXIT_INTERRUPTED: "interrupted (Ctrl-C); partial result written",
}
"""Every exit code with its meaning, for --help and the README."""


def exit_epilog(outcomes: bool = False) -> str:
    """The ``--help`` epilog listing the exit codes (and, with ``outcomes``, run outcomes)."""
    lines = ["exit codes:"]
    lines += [f"  {code:<4} {meaning}" for code, meaning in sorted(EXIT_CODES.items())]
    if outcomes:
        lines.append("run outcomes (result 'outcome' -> exit code):")
        lines += [f"  {name:<14} {code}" for name, code in OUTCOME_EXIT.items()]
    return "\n".join(lines)
