"""Where the shipped detector weights live, and how to load them: a light module (no torch
until :func:`load_detector` is called), so the CLI can name the weights.

:mod:`pgswarm.perception.detector.model` re-exports :data:`SHIPPED_WEIGHTS`; code that loads the
weights reads it from there (``model.SHIPPED_WEIGHTS``), so tests can redirect it.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from pgswarm.errors import ConfigError, choices

if TYPE_CHECKING:
    from pgswarm.perception.detector.model import BrickDetector

__all__ = ["SHIPPED_WEIGHTS", "load_detector"]

SHIPPED_WEIGHTS = Path(__file__).resolve().parent / "weights" / "brick_detector.pt"
"""The trained weights that ship with pgswarm (provenance in weights/README.md)."""


def load_detector() -> BrickDetector:
    """The shipped brick detector (weights :data:`SHIPPED_WEIGHTS`, read through
    ``model.SHIPPED_WEIGHTS``); imports torch.

    Raises:
        ConfigError: the weights file is missing (key ``perception``: the ``camera`` level
            needs it).
    """
    from pgswarm.core.bricks import PERCEPTION_LEVELS
    from pgswarm.perception.detector import model

    weights = model.SHIPPED_WEIGHTS
    if not weights.is_file():
        raise ConfigError(
            f"perception 'camera' needs the brick-detector weights {weights}, which are missing; "
            f"levels: {choices(PERCEPTION_LEVELS)}",
            key="perception",
        )
    return model.BrickDetector.load(weights)
