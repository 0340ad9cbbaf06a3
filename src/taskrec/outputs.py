"""Output paths: checked before any work is done, so nothing the user had is overwritten."""

from __future__ import annotations

from pathlib import Path

from taskrec.errors import TaskrecError


def check_output(path: Path, suffixes: tuple[str, ...], overwrite: bool) -> None:
    """Refuse an output path with the wrong suffix, in a missing folder, or already there
    (unless ``overwrite``), with a one-line :class:`TaskrecError`."""
    if path.suffix.lower() not in suffixes:
        raise TaskrecError(f"{path} must end in {' or '.join(suffixes)}")
    if path.exists() and not overwrite:
        raise TaskrecError(f"{path} exists; choose another path or pass --overwrite")
    if not path.parent.is_dir():
        raise TaskrecError(f"cannot write {path}: folder {path.parent} does not exist")
