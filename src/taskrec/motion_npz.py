"""The motion ``.npz`` format: the arrays ``t``, ``q``, ``robot`` (0-d string) and
``joint_names`` (1-D strings), read without pickles (``allow_pickle=False``: a file never runs
code), every problem a one-line :class:`~taskrec.errors.MotionError` naming the file.

Before any array is read, the file must be a regular file of at most :data:`MAX_MOTION_BYTES`
(:func:`taskrec.text_files.read_bytes`), and each member must be a ``.npy`` array whose header
reads and announces at most :data:`MAX_ELEMENTS` values: a compressed member that would
inflate to gigabytes, or a malformed header, is refused without being inflated.
"""

from __future__ import annotations

import io
import zipfile
import zlib
from collections.abc import Sequence
from pathlib import Path
from typing import IO

import numpy as np

from taskrec.errors import MotionError
from taskrec.text_files import read_bytes

#: Largest motion file read [bytes]: 10 minutes of a 40-joint robot at 1 kHz are 190 MB.
MAX_MOTION_BYTES = 512 * 2**20
#: Most values an array of a motion file may hold (800 MB of float64).
MAX_ELEMENTS = 100_000_000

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


def _checked_members(path: Path, content: bytes, keys: Sequence[str]) -> None:
    """Refuse an archive member of ``keys`` that is not a ``.npy`` array, whose header does not
    read, or that announces more than :data:`MAX_ELEMENTS` values (module doc)."""
    with zipfile.ZipFile(io.BytesIO(content)) as archive:
        names = set(archive.namelist())
        for key in keys:
            if f"{key}.npy" not in names:
                if key in names:
                    raise MotionError(f"{path}: member '{key}' is not a .npy array")
                continue
            with archive.open(f"{key}.npy") as member:
                try:
                    shape, dtype = _header(member)
                except Exception as exc:  # a malformed header may raise about anything
                    first = (str(exc).strip().splitlines() or [type(exc).__name__])[0][:80]
                    raise MotionError(
                        f"{path}: array '{key}' has a malformed header ({first})"
                    ) from None
            if dtype.hasobject:
                raise MotionError(
                    f"{path}: array '{key}' holds Python objects, which are never read"
                )
            count = int(np.prod(shape, dtype=np.float64))
            if count > MAX_ELEMENTS:
                raise MotionError(
                    f"{path}: array '{key}' announces {count:g} values of {dtype}; at most "
                    f"{MAX_ELEMENTS:g} numbers are read"
                )


def _header(member: IO[bytes]) -> tuple[tuple[int, ...], np.dtype]:
    """The shape and dtype an ``.npy`` stream's header announces (format 1.0 or 2.0)."""
    version = np.lib.format.read_magic(member)
    if version == (1, 0):
        shape, _, dtype = np.lib.format.read_array_header_1_0(member)
    elif version == (2, 0):
        shape, _, dtype = np.lib.format.read_array_header_2_0(member)
    else:
        raise ValueError(f"npy format version {version} is not read")
    return tuple(shape), dtype


def read_npz_arrays(
    path: Path, required: Sequence[str], optional: Sequence[str] = ()
) -> dict[str, np.ndarray]:
    """The arrays ``required`` (all present, else :class:`MotionError`) and those of
    ``optional`` that are present, read from the ``.npz`` archive ``path`` without pickles
    (after the checks of the module doc)."""
    content = read_bytes(path, MotionError, MAX_MOTION_BYTES)
    if content.startswith(b"\x93NUMPY"):
        raise MotionError(f"{path} holds a single array, not an .npz archive")
    try:
        _checked_members(path, content, (*required, *optional))
        z = np.load(io.BytesIO(content), allow_pickle=False)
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
