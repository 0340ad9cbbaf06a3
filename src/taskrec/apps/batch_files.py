"""The files of a batch run: the motion files named by a folder or a glob, the result file
name of each, the results a previous run left (reused, or moved aside when they are not
results) and its temporaries (removed) (:mod:`taskrec.apps.batch`)."""

from __future__ import annotations

import glob
import json
import os
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from taskrec.apps.batch_summary import result_fields
from taskrec.errors import TaskrecError

#: Motion file suffixes a folder is searched for.
MOTION_SUFFIXES = (".npz", ".csv")
_TMP = re.compile(r"^\..+\.[0-9a-f]{8}\.tmp$")
#: Names tried when moving a file aside (``.bad``, ``.2.bad``, ...).
_ASIDE_TRIES = 1000


def find_inputs(spec: str | Path) -> list[Path]:
    """The motion files named by ``spec``: a folder (its ``*.npz`` and ``*.csv``, not recursive)
    or a glob pattern (``**`` recurses); sorted. Raises :class:`TaskrecError` when there is none."""
    text = str(spec)
    path = Path(text)
    if path.is_dir():
        files = [p for p in path.iterdir() if p.is_file() and p.suffix.lower() in MOTION_SUFFIXES]
        if not files:
            raise TaskrecError(f"no motion file (.npz, .csv) in folder {path}")
    elif glob.has_magic(text):
        files = [Path(p) for p in glob.glob(text, recursive=True) if Path(p).is_file()]
        if not files:
            raise TaskrecError(f"no file matches {text}")
    elif path.exists():
        raise TaskrecError(f"{path} is not a folder or a glob pattern")
    else:
        raise TaskrecError(f"no such folder: {path}")
    return sorted(files)


def result_names(inputs: Sequence[Path]) -> list[str]:
    """The result file name of each input (module doc), unique for distinct inputs."""
    resolved = [p.resolve() for p in inputs]
    root = Path(os.path.commonpath([p.parent for p in resolved])) if resolved else Path()
    return ["__".join(p.relative_to(root).parts) + ".json" for p in resolved]


def reuse_result(path: Path) -> dict[str, Any] | None:
    """Summary fields of an existing result file, or None when it is not a readable result: not
    a regular file, not UTF-8 JSON, or JSON of another shape than a recognition result's
    (:meth:`~taskrec.recognition.result.RecognitionResult.from_dict` refuses it)."""
    from taskrec.recognition.result import RecognitionResult

    try:
        if not path.is_file():
            return None
        content = json.loads(path.read_text(encoding="utf-8"))
        RecognitionResult.from_dict(content)
        return result_fields(content)
    except (OSError, ValueError, TypeError, KeyError, AttributeError, RecursionError):
        return None  # ValueError covers TaskrecError, UnicodeDecodeError and JSONDecodeError


def move_aside(path: Path) -> Path:
    """Rename ``path`` to ``<name>.bad`` beside it (``<name>.2.bad``, ``<name>.3.bad``, ...
    when that is taken: an earlier one is never replaced); returns the new path."""
    for k in range(1, _ASIDE_TRIES + 1):
        target = path.with_name(f"{path.name}.bad" if k == 1 else f"{path.name}.{k}.bad")
        if target.exists() or target.is_symlink():
            continue
        try:
            try:
                os.link(path, target, follow_symlinks=False)  # never replaces
            except FileExistsError:
                continue
            except OSError:  # a folder, or a file system without hard links
                os.rename(path, target)
            else:
                path.unlink()
        except OSError as exc:
            raise TaskrecError(f"cannot move {path} aside: {exc.strerror or exc}") from None
        return target
    raise TaskrecError(f"cannot move {path} aside: {_ASIDE_TRIES} earlier copies are there")


def clean_temporaries(out_dir: Path) -> None:
    """Remove the temporary files a killed run of ours left (``.NAME.xxxxxxxx.tmp``)."""
    for entry in out_dir.iterdir():
        if entry.is_file() and _TMP.match(entry.name):
            entry.unlink(missing_ok=True)
