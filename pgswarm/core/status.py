"""Status: the outcome of one tick of a behaviour or a multi-tick skill."""

from __future__ import annotations

from enum import Enum

__all__ = ["Status"]


class Status(Enum):
    """Outcome of one behaviour or skill tick."""

    RUNNING = "running"
    SUCCESS = "success"
    FAILURE = "failure"
