"""The files of a batch run: the motion files named by a folder or a glob, the result file
name of each, the results a previous run left (reused) and its temporaries (removed)
(:mod:`taskrec.apps.batch`)."""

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
    """Summary fields of an existing result file, or None when it is not a readable result."""
    try:
        content = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    if not isinstance(content, dict) or "tasks" not in content:
        return None
    return result_fields(content)


def clean_temporaries(out_dir: Path) -> None:
    """Remove the temporary files a killed run of ours left (``.NAME.xxxxxxxx.tmp``)."""
    for entry in out_dir.iterdir():
        if entry.is_file() and _TMP.match(entry.name):
            entry.unlink(missing_ok=True)
