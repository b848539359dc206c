"""The physics benchmark still runs (a tiny budget; the real run is `make bench`)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_physics.py"


@pytest.mark.slow
def test_bench_physics_prints_its_table() -> None:
    out = subprocess.run(
        [sys.executable, str(BENCH), "--quick", "--seconds", "0.1", "--repeats", "1"],
        capture_output=True,
        text=True,
        check=True,
        timeout=600,
    ).stdout
    rows = [line.split() for line in out.splitlines() if line.strip()[:1].isdigit()]
    assert [(r[0], r[3]) for r in rows] == [("4", "no"), ("4", "yes"), ("64", "no"), ("64", "yes")]
    for row in rows:
        assert float(row[5]) > 0 and float(row[7]) > 0 and row[-1] == "0"  # RTFs; no warnings
