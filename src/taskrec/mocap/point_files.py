"""Plain 3-D point trajectories in CSV and npz files, and one reader for every point format.

**CSV** (``.csv``): optional ``#`` comment lines, then a header ``t,<name>_x,<name>_y,<name>_z,
...`` (the time column may be called ``t`` or ``time``, in seconds; the suffixes ``_x _y _z`` in
any case, each point's three columns in any order), then one row per sample. An empty cell or
``nan`` is a sample where the point was not seen.

**npz** (``.npz``, read with ``allow_pickle=False``): times as ``t`` (``(T,)``, s) or a sampling
rate ``fps`` (Hz, times ``k / fps``), and the points either as ``names`` (``(M,)`` strings) with
``positions`` (``(T, M, 3)``), or as one array ``(T, 3)`` per point, named after it.

:func:`read_points` reads any point capture by its extension: these two, C3D markers
(:func:`~taskrec.mocap.markers.read_c3d`, units from the file) and BVH skeletons
(:func:`~taskrec.mocap.markers.read_bvh`, the joints' positions), turned z-up when the file is
y-up (:data:`~taskrec.mocap.markers.Y_UP_TO_Z_UP`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from taskrec.errors import MotionError
from taskrec.mocap.markers import (
    Y_UP_TO_Z_UP,
    MarkerTrajectories,
    metres_per_unit,
    read_bvh,
    read_c3d,
)
from taskrec.motion_npz import MAX_MOTION_BYTES
from taskrec.text_files import read_text

#: Extensions :func:`read_points` reads.
POINT_FORMATS = (".c3d", ".bvh", ".csv", ".npz")
#: The up axis a file of each format is taken to have when not told.
DEFAULT_UP = {".c3d": "z", ".bvh": "y", ".csv": "z", ".npz": "z"}
#: The length unit of each format when not told (C3D files state theirs).
DEFAULT_UNITS = {".bvh": "cm", ".csv": "m", ".npz": "m"}
_AXES = ("x", "y", "z")
_TIME_COLUMNS = ("t", "time")


def _point_columns(header: list[str], path: Path) -> tuple[list[str], np.ndarray]:
    """Point names and, per point, the indices of its x, y, z columns ``(M, 3)`` in the header
    (the time column first)."""
    columns: dict[str, dict[str, int]] = {}
    for index, name in enumerate(header[1:], start=1):
        stem, _, axis = name.strip().rpartition("_")
        if not stem or axis.lower() not in _AXES:
            raise MotionError(
                f"CSV file {path}: column {name.strip()[:40]!r} is not <name>_x, _y or _z"
            )
        point = columns.setdefault(stem, {})
        if axis.lower() in point:
            raise MotionError(f"CSV file {path}: column {name.strip()[:40]!r} appears twice")
        point[axis.lower()] = index
    for stem, axes in columns.items():
        missing = [a for a in _AXES if a not in axes]
        if missing:
            raise MotionError(f"CSV file {path}: point {stem[:40]!r} has no _{missing[0]} column")
    names = list(columns)
    return names, np.array([[columns[n][a] for a in _AXES] for n in names], dtype=int)


def _csv_rows(lines: list[tuple[int, str]], width: int, path: Path) -> np.ndarray:
    """The numbers of the data lines ``(T, width)``; empty cells and ``nan`` are NaN."""
    rows = []
    for number, line in lines:
        cells = line.split(",")
        if len(cells) != width:
            raise MotionError(
                f"CSV file {path}, line {number}: {len(cells)} values, the header has {width}"
            )
        try:
            rows.append([float(c) if c.strip() else np.nan for c in cells])
        except ValueError:
            raise MotionError(f"CSV file {path}, line {number}: a value is not a number") from None
    if not rows:
        raise MotionError(f"CSV file {path} has no samples")
    return np.array(rows, dtype=float)


def read_point_csv(path: str | Path, units: str = "m") -> MarkerTrajectories:
    """The points of a CSV file (layout in the module doc), positions converted from ``units``
    to metres, in the file's frame."""
    path = Path(path)
    if not path.exists():
        raise MotionError(f"CSV file not found: {path}")
    scale = metres_per_unit(units, f"CSV file {path}")
    text = read_text(path, MotionError, MAX_MOTION_BYTES)  # regular, bounded, UTF-8
    lines = [
        (n, line)
        for n, line in enumerate(text.splitlines(), start=1)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    if not lines:
        raise MotionError(f"CSV file {path} is empty")
    header = lines[0][1].split(",")
    if header[0].strip().lower() not in _TIME_COLUMNS:
        raise MotionError(f"CSV file {path}: the first column must be 't' (time, s)")
    names, columns = _point_columns(header, path)
    values = _csv_rows(lines[1:], len(header), path)
    if not np.isfinite(values[:, 0]).all():
        raise MotionError(f"CSV file {path}: column 't' has a missing or non-finite time")
    try:
        return MarkerTrajectories(values[:, 0], names, scale * values[:, columns])
    except MotionError as exc:
        raise MotionError(f"CSV file {path}: {exc}") from None


def _npz_times(arrays: dict[str, np.ndarray], samples: int, path: Path) -> np.ndarray:
    """The times of an npz capture: its ``t`` array, or ``k / fps``."""
    if "t" in arrays:
        return np.asarray(arrays["t"], dtype=float)
    if "fps" not in arrays or np.size(arrays["fps"]) != 1:
        raise MotionError(f"npz file {path} has neither 't' (times, s) nor a scalar 'fps' (Hz)")
    fps = float(np.asarray(arrays["fps"], dtype=float).reshape(()))
    if not np.isfinite(fps) or fps <= 0:
        raise MotionError(f"npz file {path}: 'fps' must be positive, got {fps:g}")
    return np.arange(samples) / fps


def _npz_points(arrays: dict[str, np.ndarray], path: Path) -> tuple[list[str], np.ndarray]:
    """Names and positions ``(T, M, 3)`` of an npz capture (either layout of the module doc)."""
    if "positions" in arrays or "names" in arrays:
        if "positions" not in arrays or "names" not in arrays:
            raise MotionError(f"npz file {path}: 'names' and 'positions' go together")
        positions = np.asarray(arrays["positions"])
        names = [str(n) for n in np.atleast_1d(arrays["names"])]
        if positions.ndim != 3 or positions.shape[1:] != (len(names), 3):
            raise MotionError(
                f"npz file {path}: 'positions' must have shape (T, {len(names)}, 3), "
                f"got {positions.shape}"
            )
        return names, positions.astype(float)
    points = {k: v for k, v in arrays.items() if k not in ("t", "fps")}
    bad = [k for k, v in points.items() if v.ndim != 2 or v.shape[1] != 3]
    if bad:
        shape = points[bad[0]].shape
        raise MotionError(f"npz file {path}: array {bad[0][:40]!r} is not (T, 3), got {shape}")
    if not points:
        raise MotionError(f"npz file {path} holds no point arrays")
    lengths = {v.shape[0] for v in points.values()}
    if len(lengths) != 1:
        raise MotionError(f"npz file {path}: the point arrays have different lengths")
    return list(points), np.stack([points[k].astype(float) for k in points], axis=1)


def read_point_npz(path: str | Path, units: str = "m") -> MarkerTrajectories:
    """The points of an npz file (layouts in the module doc), positions converted from
    ``units`` to metres, in the file's frame."""
    path = Path(path)
    if not path.is_file():
        raise MotionError(f"npz file not found: {path}")
    scale = metres_per_unit(units, f"npz file {path}")
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: np.asarray(data[k]) for k in data.files}
    except (OSError, ValueError, EOFError) as exc:
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0][:80]
        raise MotionError(f"cannot read npz file {path}: {first}") from None
    names, positions = _npz_points(arrays, path)
    times = _npz_times(arrays, len(positions), path)
    try:
        return MarkerTrajectories(times, names, scale * positions)
    except MotionError as exc:
        raise MotionError(f"npz file {path}: {exc}") from None


def point_format(path: str | Path) -> str | None:
    """The point format of ``path`` by its extension (one of :data:`POINT_FORMATS`), or None."""
    suffix = Path(path).suffix.lower()
    return suffix if suffix in POINT_FORMATS else None


def read_points(
    path: str | Path, units: str | None = None, up: str | None = None
) -> MarkerTrajectories:
    """The named points of a capture file, in metres, z up.

    Args:
        path: A ``.c3d``, ``.bvh``, ``.csv`` or ``.npz`` file (:data:`POINT_FORMATS`).
        units: Length unit of a BVH, CSV or npz file (default :data:`DEFAULT_UNITS`); a C3D
            file states its own (``POINT:UNITS``), and giving another is refused.
        up: ``"z"`` or ``"y"``, the file's up axis (default :data:`DEFAULT_UP`: BVH y-up, the
            others z-up); a y-up capture is turned by :data:`Y_UP_TO_Z_UP`.
    """
    path = Path(path)
    kind = point_format(path)
    if kind is None:
        raise MotionError(f"{path}: not a point capture (known: {', '.join(POINT_FORMATS)})")
    axis = (up or DEFAULT_UP[kind]).strip().lower()
    if axis not in ("y", "z"):
        raise MotionError(f"{path}: 'up' must be 'y' or 'z', got {str(up)[:20]!r}")
    if kind == ".c3d":
        if units is not None:
            raise MotionError(f"{path}: 'units' is not used for C3D files (POINT:UNITS is)")
        points = read_c3d(path)
    elif kind == ".bvh":
        points = read_bvh(path, units=units or DEFAULT_UNITS[kind]).joint_positions()
    elif kind == ".csv":
        points = read_point_csv(path, units or DEFAULT_UNITS[kind])
    else:
        points = read_point_npz(path, units or DEFAULT_UNITS[kind])
    return points.transformed(Y_UP_TO_Z_UP) if axis == "y" else points
