"""The motion ``.npz`` format: the arrays ``t``, ``q``, ``robot`` (0-d string) and
``joint_names`` (1-D strings), read without pickles (``allow_pickle=False``: a file never runs
code), every problem a one-line :class:`~taskrec.errors.MotionError` naming the file."""

from __future__ import annotations

import io
import zipfile
import zlib
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from taskrec.errors import MotionError

_NPZ_KEYS = ("t", "q", "robot", "joint_names")


def npz_bytes(t: np.ndarray, q: np.ndarray, robot: str, joints: Sequence[str]) -> bytes:
    """The content of a motion ``.npz`` file: times ``t`` [s], shape ``(T,)``, configurations
    ``q``, shape ``(T, nq)``, the robot's name and the joints of ``q``'s layout."""
    buf = io.BytesIO()
    np.savez(
        buf,
        t=t,
        q=q,
        robot=np.array(robot, dtype=str),
        joint_names=np.array(joints, dtype=str),
    )
    return buf.getvalue()


def read_npz_arrays(
    path: Path, required: Sequence[str], optional: Sequence[str] = ()
) -> dict[str, np.ndarray]:
    """The arrays ``required`` (all present, else :class:`MotionError`) and those of
    ``optional`` that are present, read from the ``.npz`` archive ``path`` without pickles."""
    try:
        z = np.load(path, allow_pickle=False)
        if not isinstance(z, np.lib.npyio.NpzFile):
            raise MotionError(f"{path} holds a single array, not an .npz archive")
        with z:
            missing = [k for k in required if k not in z.files]
            if missing:
                raise MotionError(f"{path} lacks the array(s) {', '.join(missing)}")
            return {k: z[k] for k in (*required, *optional) if k in z.files}
    except MotionError:
        raise
    except (zipfile.BadZipFile, zlib.error, OSError, ValueError, EOFError) as exc:
        first = (str(exc).strip().splitlines() or [type(exc).__name__])[0]
        raise MotionError(
            f"cannot read {path} (corrupt, truncated or not a motion): {first}"
        ) from None


def read_npz(path: Path) -> tuple[np.ndarray, np.ndarray, str, list[str]]:
    """The arrays ``t`` and ``q``, the robot's name and the joint names of a motion ``.npz``
    file, checked for their types (the values are checked by :class:`taskrec.motion.Motion`)."""
    arrays = read_npz_arrays(path, _NPZ_KEYS)
    robot, joints = arrays["robot"], arrays["joint_names"]
    if robot.dtype.kind != "U" or robot.ndim != 0:
        raise MotionError(f"{path}: 'robot' must be a single string")
    if joints.dtype.kind != "U" or joints.ndim != 1:
        raise MotionError(f"{path}: 'joint_names' must be a 1-D array of strings")
    for k in ("t", "q"):
        if arrays[k].dtype.kind not in "fiu":
            raise MotionError(f"{path}: '{k}' must hold numbers, got dtype {arrays[k].dtype}")
    return arrays["t"], arrays["q"], str(robot[()]), [str(n) for n in joints]
