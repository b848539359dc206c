"""Result files that are never lost or clobbered, and say where they came from.

- :func:`check_output` validates an output path *before* any work starts (its folder can be
  made and written, it is not a folder, its extension is one the writer knows, and it is not
  an existing file unless ``force``), so a long run cannot end in a write error.
- :func:`atomic_write_text` and :func:`atomic_path` write through a temporary file in the
  same folder and :func:`os.replace` it into place: a reader sees the old file or the new
  one, never half of one, and an interrupted write leaves no debris.
- :func:`metadata` is the self-description every result carries (``meta`` key): pgswarm
  version and git commit, command line, UTC timestamp, wall time, the scenario's path and
  the SHA-256 of its files, and the noise model and detector weights a run used.
"""

from __future__ import annotations

import contextlib
import datetime
import hashlib
import json
import os
import subprocess
import sys
import tempfile
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

from pgswarm.errors import InputError, choices

__all__ = [
    "IMAGE_SUFFIXES",
    "MAX_INPUT_BYTES",
    "atomic_path",
    "atomic_write_text",
    "check_input_size",
    "check_output",
    "file_identity",
    "git_commit",
    "metadata",
    "scenario_identity",
    "utc_now",
    "write_json",
]

IMAGE_SUFFIXES: tuple[str, ...] = (".png",)
"""Picture files pgswarm writes (``--png``)."""
MAX_INPUT_BYTES = 4 * 1024 * 1024
"""Largest scenario YAML or PDDL file pgswarm reads [bytes]; larger ones are refused (the
shipped ones are a few kB), so a runaway file cannot exhaust memory in the parser."""
_REPO = Path(__file__).resolve().parent.parent


def check_output(
    path: str | Path,
    flag: str,
    suffixes: Sequence[str] | None = None,
    force: bool = False,
) -> Path:
    """Validate an output file path before any work; returns it as a Path.

    The nearest existing ancestor must be a writable folder (missing folders below it are
    made when the file is written); the path must not be a folder; with ``suffixes`` its
    extension must be one of them (case-insensitive); an existing file is refused unless
    ``force``.

    Raises:
        InputError: naming the flag, the path and what is wrong.
    """
    out = Path(path)
    if str(path) == "" or out.name in ("", ".", ".."):
        raise InputError(f"{flag}: expected a file path, got {str(path)!r}")
    if out.is_dir():
        raise InputError(f"{flag}: is a folder; give a file path in it", out)
    if suffixes is not None and out.suffix.lower() not in suffixes:
        raise InputError(
            f"{flag}: unknown extension {out.suffix or '(none)'!r}; extensions: "
            f"{choices(suffixes)}",
            out,
        )
    parent = out.parent
    while not parent.exists():
        if parent.parent == parent:
            break
        parent = parent.parent
    if not parent.is_dir():
        raise InputError(f"{flag}: {parent} is not a folder", out)
    if not _writable(parent):
        raise InputError(f"{flag}: folder {parent} is not writable", out)
    if out.exists() and not force:
        raise InputError(f"{flag}: file exists; pass --force to replace it", out)
    if out.exists() and not os.access(out, os.W_OK):
        raise InputError(f"{flag}: file is not writable", out)
    return out


def _writable(folder: Path) -> bool:
    """Whether a file can be made in folder: permission bits, then a real probe (which also
    catches read-only file systems and what root may not write, such as /proc)."""
    if not os.access(folder, os.W_OK | os.X_OK):
        return False
    try:
        with tempfile.TemporaryFile(dir=folder):
            return True
    except OSError:
        return False


@contextlib.contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path next to ``path`` (same extension) to write to; on success it replaces
    ``path`` atomically, on an exception it is removed. Missing parent folders are made."""
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fd, name = tempfile.mkstemp(prefix=f".{out.stem}.", suffix=out.suffix, dir=out.parent)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        os.replace(tmp, out)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def atomic_write_text(path: str | Path, text: str) -> Path:
    """Write text (UTF-8) to path atomically (see :func:`atomic_path`); returns the path."""
    with atomic_path(path) as tmp, open(tmp, "w", encoding="utf-8") as fh:
        fh.write(text)
        fh.flush()
        os.fsync(fh.fileno())
    return Path(path)


def write_json(path: str | Path, data: Any) -> Path:
    """Write data as indented JSON (sorted keys, trailing newline) atomically."""
    return atomic_write_text(path, json.dumps(data, indent=1, sort_keys=True) + "\n")


def check_input_size(path: str | Path, limit: int = MAX_INPUT_BYTES) -> None:
    """Refuse a file larger than ``limit`` bytes before reading it. Raises InputError."""
    size = Path(path).stat().st_size
    if size > limit:
        raise InputError(
            f"file is {size} bytes; the limit is {limit} bytes (is this the right file?)", path
        )


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def file_identity(path: str | Path | None) -> dict[str, Any] | None:
    """{'path', 'sha256'} of a file (None for None; sha256 None when it cannot be read)."""
    if path is None:
        return None
    p = Path(path)
    try:
        sha: str | None = _sha256(p)
    except OSError:
        sha = None
    return {"path": _shown(p), "sha256": sha}


def scenario_identity(directory: str | Path) -> dict[str, Any]:
    """A scenario folder's path and content hash: SHA-256 over its files (relative names and
    bytes, sorted by name), so any edit to its YAML or PDDL changes the hash."""
    root = Path(directory)
    digest = hashlib.sha256()
    files = sorted(p for p in root.rglob("*") if p.is_file() and not p.name.startswith("."))
    for p in files:
        digest.update(p.relative_to(root).as_posix().encode() + b"\0")
        digest.update(_sha256(p).encode() + b"\0")
    return {"path": _shown(root), "sha256": digest.hexdigest(), "files": len(files)}


def _shown(path: Path) -> str:
    """The path relative to the repository when inside it, else absolute."""
    resolved = path.resolve()
    try:
        return resolved.relative_to(_REPO).as_posix()
    except ValueError:
        return str(resolved)


def git_commit() -> str:
    """``git rev-parse HEAD`` of the source tree, or 'unknown' (no git, not a checkout)."""
    try:
        head = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=_REPO,
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return head or "unknown"


def metadata(
    started_utc: datetime.datetime,
    wall_s: float,
    scenario: str | Path | None = None,
    argv: Sequence[str] | None = None,
    **identities: Any,
) -> dict[str, Any]:
    """The ``meta`` record of a result file.

    started_utc: when the command started (aware, UTC); wall_s: wall time [s]; scenario: the
    scenario folder (hashed, see :func:`scenario_identity`); argv: the command line (default
    sys.argv); identities: further named entries, e.g. ``noise_model=file_identity(p)``.
    """
    from pgswarm import __version__

    meta: dict[str, Any] = {
        "pgswarm": __version__,
        "commit": git_commit(),
        "command": list(sys.argv if argv is None else argv),
        "started_utc": started_utc.strftime("%Y-%m-%dT%H:%M:%SZ"),
        "wall_s": round(wall_s, 3),
        "python": sys.version.split()[0],
    }
    if scenario is not None:
        meta["scenario"] = scenario_identity(scenario)
    meta.update(identities)
    return meta


def utc_now() -> datetime.datetime:
    """The current time, aware, in UTC."""
    return datetime.datetime.now(datetime.UTC)
