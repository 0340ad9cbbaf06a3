"""Output files: paths checked before any work is done, and files written whole or not at all,
so nothing the user had is overwritten and no half-written file is left behind."""

from __future__ import annotations

import io
import os
import secrets
import sys
from pathlib import Path
from typing import Any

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


def write_file(
    path: Path, content: bytes, overwrite: bool = False, error: type[TaskrecError] = TaskrecError
) -> Path:
    """Write ``content`` to ``path`` atomically: into a temporary file beside it, then moved in
    place. Without ``overwrite`` an existing file (even one that appeared meanwhile: a hard link
    never replaces) is refused with ``error``. A failure is ``error`` naming ``path`` (never the
    temporary file), and the temporary file is removed."""
    path = Path(path)
    if path.exists() and not overwrite:
        raise error(f"{path} exists; pass overwrite=True")
    tmp = path.with_name(f".{path.name}.{secrets.token_hex(4)}.tmp")
    created = False
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666)
        created = True
        with os.fdopen(fd, "wb") as fh:
            fh.write(content)
        if overwrite:
            os.replace(tmp, path)
        else:
            try:
                os.link(tmp, path)
            except FileExistsError:
                raise error(f"{path} exists; pass overwrite=True") from None
            except OSError:  # file system without hard links
                os.replace(tmp, path)
    except OSError as exc:
        raise error(f"cannot write {path}: {exc.strerror or exc}") from None
    finally:
        if created:
            _remove(tmp)
    return path


def _remove(path: Path) -> None:
    """Remove ``path`` if it is there; a failure to is not reported (the write's own outcome
    is what the caller hears about)."""
    try:
        path.unlink(missing_ok=True)
    except OSError:
        pass


def figure_png(fig: Any, dpi: int) -> bytes:
    """A matplotlib figure as PNG bytes. A figure pyplot manages is closed; one made as a plain
    ``matplotlib.figure.Figure`` is left to the garbage collector, and pyplot is not imported."""
    buffer = io.BytesIO()
    try:
        fig.savefig(buffer, format="png", dpi=dpi)
    finally:
        pyplot = sys.modules.get("matplotlib.pyplot")
        if pyplot is not None:
            pyplot.close(fig)
    return buffer.getvalue()
