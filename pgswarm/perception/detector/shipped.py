"""Where the shipped detector weights live: a light module (no torch), so the CLI can name them.

:mod:`pgswarm.perception.detector.model` re-exports :data:`SHIPPED_WEIGHTS`; code that loads the
weights reads it from there (``model.SHIPPED_WEIGHTS``), so tests can redirect it.
"""

from __future__ import annotations

from pathlib import Path

__all__ = ["SHIPPED_WEIGHTS"]

SHIPPED_WEIGHTS = Path(__file__).resolve().parent / "weights" / "brick_detector.pt"
"""The trained weights that ship with pgswarm (provenance in weights/README.md)."""
