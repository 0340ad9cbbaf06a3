"""The bytes of the foreign motion files: qpos ``.npz`` archives and header-less numeric CSVs.

- **MuJoCo npz**: the arrays ``qpos`` ``(T, nq)`` (quaternions ``w, x, y, z``), ``fps`` (a
  number, Hz; optional when the caller states it) and ``joint_names`` (optional, 1-D strings: the
  joints after the root in the columns' order; without it, the model's order, which for the
  example-robot-data humanoids is also their MJCF order).
- **Numeric CSV**: one qpos row per line, comma-separated, no header. Lines starting with ``#``
  are comments; ``# fps: 30`` and ``# joints: a,b,...`` comments state the rate and the joint
  order. The MuJoCo layout writes ``w, x, y, z``; the retargeted layout (the common output of
  motion-retargeting tools) writes ``x, y, z, qx, qy, qz, qw``.

Every problem is a one-line :class:`~taskrec.errors.MotionError` naming the file and the field.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from taskrec.errors import MotionError
from taskrec.motion_npz import MAX_MOTION_BYTES, read_npz_arrays
from taskrec.text_files import read_text

#: Highest sample rate a file may state [Hz] (a sample period of at least 1 µs).
MAX_FPS = 1e6


@dataclass(frozen=True)
class QposFile:
    """What a foreign motion file holds, before it is fitted to a robot.

    Attributes:
        rows: The qpos rows, shape ``(T, n)``.
        fps: The sample rate the file states [Hz], None when it states none.
        joints: The joints of the columns after the root, None when the file names none.
    """

    rows: np.ndarray
    fps: float | None
    joints: list[str] | None


def read_qpos_npz(path: Path) -> QposFile:
    """The arrays of a MuJoCo-layout ``.npz`` (module doc)."""
    arrays = read_npz_arrays(path, ("qpos",), ("fps", "joint_names"))
    rows = arrays["qpos"]
    if rows.dtype.kind not in "fiu" or rows.ndim != 2:
        raise MotionError(f"{path}: 'qpos' must be a 2-D array of numbers, got {rows.shape}")
    fps = None
    if "fps" in arrays:
        value = arrays["fps"]
        if value.dtype.kind not in "fiu" or value.size != 1:
            raise MotionError(f"{path}: 'fps' must be one number")
        fps = check_fps(float(value.reshape(())), path, "fps")
    joints = None
    if "joint_names" in arrays:
        names = arrays["joint_names"]
        if names.dtype.kind != "U" or names.ndim != 1:
            raise MotionError(f"{path}: 'joint_names' must be a 1-D array of strings")
        joints = [str(n) for n in names]
    return QposFile(rows.astype(float), fps, joints)


def read_numeric_csv(path: Path) -> QposFile:
    """The rows and the ``# fps:`` / ``# joints:`` comments of a header-less CSV (module doc)."""
    text = read_text(path, MotionError, MAX_MOTION_BYTES)  # regular files only, bounded
    meta = _comments(text)
    try:
        rows = np.loadtxt(io.StringIO(text), delimiter=",", comments="#", ndmin=2)
    except ValueError as exc:
        first = (str(exc).strip().splitlines() or ["bad value"])[0][:120]
        raise MotionError(f"{path}: not a header-less numeric CSV of qpos rows ({first})") from None
    if rows.size == 0:
        raise MotionError(f"{path} holds no samples")
    fps = check_fps(_number(meta["fps"], path), path, "# fps") if "fps" in meta else None
    joints = [n.strip() for n in meta["joints"].split(",")] if "joints" in meta else None
    return QposFile(rows, fps, joints)


def _comments(text: str) -> dict[str, str]:
    """``# key: value`` comments of ``text`` (keys lower-cased; a later one wins)."""
    meta: dict[str, str] = {}
    for line in text.splitlines():
        stripped = line.strip()
        if stripped.startswith("#") and ":" in stripped:
            key, value = stripped[1:].split(":", 1)
            meta[key.strip().lower()] = value.strip()
    return meta


def _number(text: str, path: Path) -> float:
    try:
        return float(text)
    except ValueError:
        raise MotionError(f"{path}: '# fps:' must be a number, not {text[:40]!r}") from None


def check_fps(fps: float, path: Path | str, field: str) -> float:
    """``fps`` if it is a finite rate in ``(0, MAX_FPS]`` Hz, else :class:`MotionError`."""
    if not np.isfinite(fps) or not 0.0 < fps <= MAX_FPS:
        raise MotionError(f"{path}: {field} must be a rate in (0, {MAX_FPS:g}] Hz, got {fps!r}")
    return fps


def qpos_npz_bytes(rows: np.ndarray, fps: float, joints: list[str]) -> bytes:
    """The content of a MuJoCo-layout ``.npz``: ``qpos``, ``fps`` and ``joint_names``."""
    buf = io.BytesIO()
    np.savez(buf, qpos=rows, fps=np.float64(fps), joint_names=np.array(joints, dtype=str))
    return buf.getvalue()


def numeric_csv_text(rows: np.ndarray, fps: float, joints: list[str]) -> str:
    """A header-less CSV of ``rows`` with ``# fps:`` and ``# joints:`` comments; every value is
    written with 17 significant digits, so that it reads back exactly."""
    out = io.StringIO()
    out.write(f"# fps: {fps!r}\n# joints: {','.join(joints)}\n")
    np.savetxt(out, rows, fmt="%.17g", delimiter=",")
    return out.getvalue()
