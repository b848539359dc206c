"""Fixtures of the hardware tests: a DDS domain id of their own (loopback only).

Every test that opens DDS takes ``domain_id``: an id derived from the process id and a counter,
so two test runs on one machine (several engineers, CI jobs) rarely share a domain, and the
tests of one run never do.
"""

from __future__ import annotations

import itertools
import os

import pytest

_COUNTER = itertools.count()


def next_domain() -> int:
    """A DDS domain id in 100..229 for this process's next test."""
    return 100 + (os.getpid() * 13 + next(_COUNTER)) % 130


@pytest.fixture
def domain_id() -> int:
    return next_domain()
