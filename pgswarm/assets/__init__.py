"""Data that ships inside the package: ``models/<asset>/`` (MJCF, Menagerie style) and
``scenarios/<name>/`` (PDDL and scenario YAML).

The folders hold no code; this module only says where they are, through
:func:`importlib.resources.files`, so a checkout, an editable install and an installed wheel
all find them (pyproject.toml's package-data lists the files a wheel carries).
"""

from __future__ import annotations

from importlib.resources import files
from pathlib import Path

from pgswarm.errors import ConfigError, choices

__all__ = ["ASSET_KINDS", "asset_dir"]

ASSET_KINDS: tuple[str, ...] = ("models", "scenarios")
"""The asset folders under ``pgswarm/assets/``."""


def asset_dir(kind: str) -> Path:
    """The folder of one kind of shipped asset, as a file-system path.

    Args:
        kind: one of :data:`ASSET_KINDS`.

    Returns:
        The absolute path of ``pgswarm/assets/<kind>`` wherever pgswarm is installed.

    Raises:
        ConfigError: an unknown kind, or pgswarm imported from an archive (a zip) whose files
            MuJoCo and the scenario loader cannot open by path.
    """
    if kind not in ASSET_KINDS:
        raise ConfigError(f"unknown asset kind {kind!r}; kinds: {choices(ASSET_KINDS)}")
    root = files("pgswarm").joinpath("assets", kind)
    if not isinstance(root, Path):
        raise ConfigError(
            f"pgswarm's {kind} are inside an archive ({root}); install pgswarm as files "
            "(pip install of the wheel), not as a zip",
            str(root),
        )
    return root
