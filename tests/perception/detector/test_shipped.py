"""The shipped detector weights and their loader (pgswarm.perception.detector.shipped)."""

from __future__ import annotations

import pytest

from pgswarm.errors import ConfigError
from pgswarm.perception.detector.shipped import load_detector


def test_missing_weights_raise_config_error(monkeypatch, tmp_path) -> None:
    from pgswarm.perception.detector import model

    monkeypatch.setattr(model, "SHIPPED_WEIGHTS", tmp_path / "missing.pt")
    with pytest.raises(ConfigError) as err:
        load_detector()
    assert err.value.key == "perception"
