"""The motion CSV format, line by line: comment lines, the header, one sample per row.

A motion CSV (written by :func:`taskrec.motion.save_motion`) starts with ``# robot: NAME`` and
``# joints: a,b,...`` comment lines, then a header ``t,<configuration names>`` (see
:meth:`taskrec.robot.Robot.configuration_names`), then one row ``t,q_1,...,q_nq`` per sample
(``t`` in seconds, ``q`` in the robot's units). Blank lines and lines starting with ``#`` are
skipped anywhere. The columns after ``t`` may come in any order: they are matched to the model
by name.

This module is the only reader of that format: :func:`taskrec.motion.read_motion_file` reads whole
files through it, and :func:`taskrec.sequence.stream_input.csv_samples` reads a stream of lines
one at a time through the same functions. Problems raise a one-line
:class:`~taskrec.errors.MotionError` without a location; the callers add the file or line.
"""

from __future__ import annotations

import io
from collections.abc import Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from taskrec.errors import MotionError
from taskrec.motion_npz import MAX_MOTION_BYTES
from taskrec.robot import Robot
from taskrec.text_files import read_text


@dataclass(frozen=True)
class Preamble:
    """What a motion CSV says before its first other line.

    Attributes:
        robot: The ``# robot:`` name (None when absent or empty).
        joints: The ``# joints:`` names, in the file's order (None when absent or empty).
        line: The first line that is neither blank nor a comment (the header, or a first data
            row), stripped; None when the lines end first.
        number: That line's 1-based number (the number of lines read when ``line`` is None).
    """

    robot: str | None
    joints: list[str] | None
    line: str | None
    number: int


def is_skipped(line: str) -> bool:
    """True for a line that holds no sample and no header: blank, or a ``#`` comment."""
    text = line.strip()
    return not text or text.startswith("#")


def read_preamble(lines: Iterator[str]) -> Preamble:
    """Read ``lines`` up to the first one that is neither blank nor a comment; that line is
    consumed too (it is returned in :attr:`Preamble.line`). ``# key: value`` comments set
    ``key`` (case-insensitive) to ``value``; a later line overrides an earlier one."""
    meta: dict[str, str] = {}
    number = 0
    for raw in lines:
        number += 1
        if not is_skipped(raw):
            return _preamble(meta, raw.strip(), number)
        key, _, value = raw.strip().lstrip("#").partition(":")
        if value:
            meta[key.strip().lower()] = value.strip()
    return _preamble(meta, None, number)


def _preamble(meta: dict[str, str], line: str | None, number: int) -> Preamble:
    joints = meta.get("joints")
    return Preamble(
        meta.get("robot") or None,
        [j.strip() for j in joints.split(",")] if joints else None,
        line,
        number,
    )


def header_cells(line: str) -> list[str]:
    """The column names of a header line (``t`` first), each stripped."""
    return [c.strip() for c in line.split(",")]


def column_order(columns: Sequence[str], robot: Robot) -> list[int]:
    """For each of the robot's configuration names (model order), the index of its column in
    ``columns`` (the header without its ``t``).

    Raises:
        MotionError: Duplicate, missing or unexpected column names.
    """
    if len(set(columns)) != len(columns):
        raise MotionError("duplicate column names in the header")
    names = robot.configuration_names()
    index = {c: i for i, c in enumerate(columns)}
    missing = [n for n in names if n not in index]
    if missing:
        raise MotionError(f"missing column(s) {few_names(missing)}")
    known = set(names)
    extra = [c for c in columns if c not in known]
    if extra:
        raise MotionError(f"unexpected column(s) {few_names(extra)}")
    return [index[n] for n in names]


def row_values(line: str, width: int) -> np.ndarray:
    """The ``width`` numbers of one data row (``t`` then ``q``), shape ``(width,)``.

    Raises:
        MotionError: The row has another number of values, or one is not a number.
    """
    cells = line.split(",")
    if len(cells) != width:
        raise MotionError(f"{len(cells)} values, expected {width} (t and q)")
    try:
        return np.array([float(c) for c in cells])
    except ValueError:
        raise MotionError("a value is not a number") from None


def table_values(rows: list[str], width: int) -> np.ndarray:
    """The numbers of all data rows at once, shape ``(len(rows), width)``.

    Raises:
        MotionError: Naming the first row that is not ``width`` numbers.
    """
    try:
        data = np.loadtxt(rows, delimiter=",", ndmin=2, dtype=float)
    except ValueError:
        data = None
    if data is None or data.shape[1] != width:
        raise MotionError(_bad_row(rows, width))
    return data


def _bad_row(rows: list[str], width: int) -> str:
    """Describe the first data row that is not ``width`` numbers."""
    for i, row in enumerate(rows, start=1):
        cells = row.split(",")
        if len(cells) != width:
            return f"data row {i} has {len(cells)} values, the header {width} (truncated file?)"
        for cell in cells:
            try:
                float(cell)
            except ValueError:
                return f"data row {i} has a non-numeric value {cell.strip()!r}"
    return "unreadable data rows"


def read_csv_file(path: Path) -> tuple[Preamble, list[str], np.ndarray]:
    """The comment lines, the header's column names and the numbers (shape ``(T, columns)``)
    of a motion CSV file; errors name the file."""
    lines = read_text(path, MotionError, MAX_MOTION_BYTES).splitlines()  # regular files only
    it = iter(lines)
    preamble = read_preamble(it)
    if preamble.line is None:
        raise MotionError(f"{path} is empty (no header line)")
    header = header_cells(preamble.line)
    rows = [ln for ln in it if not is_skipped(ln)]
    if not rows:
        raise MotionError(f"{path} has no data rows")
    try:
        data = table_values(rows, len(header))
    except MotionError as exc:
        raise MotionError(f"{path}: {exc}") from None
    return preamble, header, data


def csv_text(
    robot: str, joints: Sequence[str], columns: Sequence[str], t: np.ndarray, q: np.ndarray
) -> str:
    """A motion CSV: the ``robot`` and ``joints`` comment lines, the header ``t,<columns>``
    and one row per sample (``t``: shape ``(T,)`` [s]; ``q``: shape ``(T, len(columns))``),
    numbers with 17 significant digits (they read back exactly)."""
    if any(c in s for s in [robot, *columns] for c in ",\n\r"):
        raise MotionError("a robot or joint name contains a comma or newline; use .npz")
    buf = io.StringIO()
    buf.write(f"# robot: {robot}\n# joints: {','.join(joints)}\n")
    buf.write("t," + ",".join(columns) + "\n")
    np.savetxt(buf, np.column_stack([t, q]), fmt="%.17g", delimiter=",")
    return buf.getvalue()


def few_names(names: Sequence[str], n: int = 5) -> str:
    """The first ``n`` of ``names``, comma-separated, and how many more there are."""
    more = f" (and {len(names) - n} more)" if len(names) > n else ""
    return ", ".join(names[:n]) + more
