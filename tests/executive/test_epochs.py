"""Plan epochs: a deterministic hash chain that every agent computes identically."""

from __future__ import annotations

import os
import subprocess
import sys

from pgswarm.executive.epochs import child_epoch, is_newer, root_epoch
from pgswarm.planning import Atom

S0 = frozenset({Atom("area1-empty"), Atom("area2-empty")})
S1 = frozenset({Atom("area1-contains", ("red-brick",)), Atom("area2-empty")})


def test_same_parent_same_state_same_id_and_revisits_get_new_ids():
    root = root_epoch(S0)
    a, b = (
        child_epoch(root, S1),
        child_epoch(root_epoch(frozenset(sorted(S0))), frozenset(sorted(S1))),
    )
    assert a.id == b.id and a.depth == 1 and a.parent == root.id
    back = child_epoch(a, S0)  # the start state again (e.g. after empty-area1)
    assert back.state == root.state and back.id != root.id
    assert child_epoch(back, S1).id != a.id


def test_adoption_order_is_total():
    root = root_epoch(S0)
    a, b = child_epoch(root, S1), child_epoch(root, frozenset({Atom("area2-empty")}))
    assert is_newer(a, root) and not is_newer(root, a)
    assert is_newer(a, b) != is_newer(b, a)  # a fork at equal depth resolves one way
    assert child_epoch(a, S0, sensed_at=7).sensed_at == 7
    assert child_epoch(child_epoch(a, S0, sensed_at=7), S1).sensed_at == 7


def test_ids_do_not_depend_on_the_hash_seed():
    code = (
        "from pgswarm.executive.epochs import root_epoch, child_epoch;"
        "from pgswarm.planning import Atom;"
        "s = frozenset(Atom(f'p{i}') for i in range(20));"
        "print(child_epoch(root_epoch(s), frozenset(sorted(s)[:7])).id)"
    )
    ids = set()
    for seed in ("1", "2"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        ids.add(out.stdout.strip())
    assert len(ids) == 1


def test_the_branch_with_the_newest_sensor_report_wins_over_a_deeper_one():
    """A fork: one agent replanned on a sensor report, others (who had not heard it yet)
    completed two more steps by tokens. The sensed branch must win, or the report is lost."""
    root = root_epoch(S0)
    sensed = child_epoch(root, S1, sensed_at=500, created_at=510)
    unsensed = child_epoch(child_epoch(root, S0), S1)  # deeper, no report
    assert unsensed.depth > sensed.depth
    assert is_newer(sensed, unsensed) and not is_newer(unsensed, sensed)
    newer_report = child_epoch(root, S0, sensed_at=600)
    assert is_newer(newer_report, sensed) and not is_newer(sensed, newer_report)
    # A child always follows its parent, so agents only move forward in the order.
    for parent in (root, sensed, unsensed, newer_report):
        assert is_newer(child_epoch(parent, S0), parent)
        assert is_newer(child_epoch(parent, S1, sensed_at=100), parent)
