"""One entry point for every robot-motion file: :func:`import_motion` and :func:`export_motion`.

Formats (:data:`FORMATS`), chosen from the file when not given (:func:`detect_format`):

- ``taskrec``: taskrec's own ``.npz`` / ``.csv`` (:mod:`taskrec.motion`);
- ``mujoco``: MuJoCo-order qpos (quaternion ``w, x, y, z``), ``.npz`` with ``qpos`` and ``fps``,
  or a header-less ``.csv``;
- ``retargeted-csv``: a header-less ``.csv`` of ``x, y, z, qx, qy, qz, qw``, then the joints;
- ``bvh``: a BVH skeleton and clip, as a motion of the robot built from the skeleton
  (:mod:`taskrec.mocap.bvh_model`; lengths in centimetres, as most exporters write them).

The foreign formats do not name their robot, and a CSV may not state its rate: the caller gives
``robot`` and, when the file has no ``fps``, ``fps``. Sample ``k`` is at ``t = k / fps``. The
root quaternion's order is checked on the motion (:func:`taskrec.importers.checks.posture_check`):
when the stated order makes the robot lie down or float, and the other order does not, the other
is used and a note says so; when the robot stands in neither, the stated order is kept with a
note, unless both leave it floating far above the ground, which is refused. Joint values beyond
their limits are noted; far beyond them, refused.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from taskrec.arguments import (
    require,
    require_integer,
    require_number,
    require_optional,
    require_path,
)
from taskrec.errors import MotionError, TaskrecWarning
from taskrec.importers import checks, qpos
from taskrec.importers.files import (
    QposFile,
    check_fps,
    numeric_csv_text,
    qpos_npz_bytes,
    read_numeric_csv,
    read_qpos_npz,
)
from taskrec.motion import GROSS_EXCESS, Motion, read_motion_file, save_motion
from taskrec.motion_npz import MAX_MOTION_BYTES
from taskrec.outputs import write_file
from taskrec.robot import Robot
from taskrec.text_files import check_regular_file

FORMATS = ("taskrec", "mujoco", "retargeted-csv", "bvh")

#: Most samples a motion file may hold unless the caller asks for more: 500 s at 1 kHz.
MAX_SAMPLES = 500_000

#: The quaternion order each foreign format states by default.
DEFAULT_ORDER = {"mujoco": "wxyz", "retargeted-csv": "xyzw"}


@dataclass(frozen=True)
class ImportedMotion:
    """A motion read from a file, with how it was read.

    Attributes:
        motion: The motion, checked against the robot, in the model's joint order.
        format: The format it was read as (one of :data:`FORMATS`).
        quaternion: The root quaternion order used (None for the taskrec format).
        notes: What the reader fixed or noticed, one line each (a swapped quaternion order,
            joints beyond their limits).
        robot: The robot the file itself defines (a BVH skeleton), None for the others.
    """

    motion: Motion
    format: str
    quaternion: str | None
    notes: tuple[str, ...]
    robot: Robot | None = None


def detect_format(path: Path) -> str:
    """The format of ``path`` from its suffix and content: an ``.npz`` with a ``qpos`` array is
    ``mujoco``; a ``.csv`` whose first line that is not a comment holds only numbers is
    ``retargeted-csv``; any other ``.npz`` / ``.csv`` is ``taskrec``."""
    suffix = path.suffix.lower()
    if suffix == ".npz":
        import zipfile

        try:
            with zipfile.ZipFile(path) as archive:
                names = archive.namelist()
        except (OSError, zipfile.BadZipFile):
            return "taskrec"  # its own reader names the problem
        return "mujoco" if "qpos.npy" in names else "taskrec"
    if suffix == ".csv":
        return "retargeted-csv" if _numeric_first_line(path) else "taskrec"
    if suffix == ".bvh":
        return "bvh"
    raise MotionError(
        f"unknown motion file type '{path.suffix}' for {path} (use .npz, .csv or .bvh)"
    )


def _numeric_first_line(path: Path) -> bool:
    try:
        with path.open("r", encoding="utf-8", errors="replace") as f:
            for _, line in zip(range(10_000), f, strict=False):
                text = line.strip()
                if text and not text.startswith("#"):
                    float(text.split(",")[0])
                    return True
    except (OSError, ValueError):
        return False
    return False


def load_motion(
    path: str | Path,
    robot: Robot | None = None,
    *,
    format: str | None = None,
    fps: float | None = None,
    quaternion: str | None = None,
    max_samples: int = MAX_SAMPLES,
) -> Motion:
    """Read a motion file and return it checked against the robot, in the model's joint order.

    ``format`` is ``taskrec``, ``mujoco``, ``retargeted-csv`` or ``bvh`` (detected from the
    file when None; see :mod:`taskrec.importers.load`). For taskrec's own files, ``robot``
    defaults to the registry robot the file names; pass it for a URDF robot or a CSV without a
    ``# robot:`` line. ``mujoco`` and ``retargeted-csv`` need ``robot``, and ``fps`` [Hz] when
    the file states no rate; ``quaternion`` overrides their root quaternion order; a BVH file is
    a motion of its own skeleton. A file of more than ``max_samples`` samples is refused. What
    the reader fixed or noticed (a swapped quaternion order, joints beyond their limits) is
    issued as a :class:`~taskrec.errors.TaskrecWarning` naming the file.
    """
    imported = import_motion(
        path, robot, format=format, fps=fps, quaternion=quaternion, max_samples=max_samples
    )
    for note in imported.notes:
        warnings.warn(f"{path}: {note}", TaskrecWarning, stacklevel=2)
    return imported.motion


def import_motion(
    path: str | Path,
    robot: Robot | None = None,
    *,
    format: str | None = None,
    fps: float | None = None,
    quaternion: str | None = None,
    max_samples: int = MAX_SAMPLES,
) -> ImportedMotion:
    """Read the motion file ``path`` in ``format`` (module doc; detected when None).

    ``robot`` is needed for the foreign formats; ``fps`` [Hz] when the file states none;
    ``quaternion`` (``wxyz`` or ``xyzw``) overrides the format's default order. A file of more
    than ``max_samples`` samples is refused (the files' sizes and arrays are bounded too:
    :mod:`taskrec.motion_npz`).
    """
    _check_arguments(path, robot, format, fps, quaternion)
    max_samples = require_integer(max_samples, "max_samples", "an integer number of samples")
    imported = _imported(path, robot, format, fps, quaternion)
    if len(imported.motion) > max_samples:
        raise MotionError(
            f"{path}: {len(imported.motion)} samples, more than the {max_samples} read by default "
            "(the memory of recognition grows with them; lift it: --max-samples, max_samples=)"
        )
    return imported


def _check_arguments(
    path: str | Path,
    robot: Robot | None,
    format: str | None,
    fps: float | None,
    quaternion: str | None,
) -> None:
    """``TypeError`` for an argument of :func:`import_motion` or :func:`export_motion` of the
    wrong Python type (their values are checked where they are read)."""
    require_path(path, "path")
    require_optional(robot, Robot, "robot", "a taskrec Robot (taskrec.load_robot)")
    require_optional(format, str, "format", f"a format name ({', '.join(FORMATS)})")
    if fps is not None:
        require_number(fps, "fps", "a rate in Hz")
    require_optional(quaternion, str, "quaternion", "a quaternion order ('wxyz' or 'xyzw')")


def _imported(
    path: str | Path,
    robot: Robot | None,
    format: str | None,
    fps: float | None,
    quaternion: str | None,
) -> ImportedMotion:
    """:func:`import_motion` without the bound on samples."""
    path = Path(path)
    if not path.exists():
        raise MotionError(f"motion file not found: {path}")
    check_regular_file(path, MotionError, MAX_MOTION_BYTES)  # before a FIFO is opened
    kind = detect_format(path) if format is None else _check_format(format)
    if kind == "taskrec":
        return ImportedMotion(read_motion_file(path, robot), kind, None, ())
    if kind == "bvh":
        return _bvh(path, robot)
    if robot is None:
        raise MotionError(
            f"{path}: a {kind} file does not name its robot; pass the robot (--robot)"
        )
    if kind == "mujoco" and path.suffix.lower() == ".npz":
        content = read_qpos_npz(path)
    else:
        content = read_numeric_csv(path)
    order = qpos.check_order(quaternion or DEFAULT_ORDER[kind])
    return _fitted(path, robot, content, kind, order, _rate(path, content, fps))


def _bvh(path: Path, robot: Robot | None) -> ImportedMotion:
    """A BVH file's motion, of the robot its skeleton defines (``robot``, if given, must be
    that one: its name is the file's, ``bvh:<stem>``)."""
    from taskrec.mocap.bvh_model import load_bvh_motion

    own, motion = load_bvh_motion(path)
    if robot is not None and robot.name != own.name:
        raise MotionError(f"{path}: a BVH file is a motion of its own skeleton, not '{robot.name}'")
    return ImportedMotion(motion, "bvh", None, (), own)


def _check_format(format: str) -> str:
    if format not in FORMATS:
        raise MotionError(f"unknown motion format {format!r} (known: {', '.join(FORMATS)})")
    return format


def _rate(path: Path, content: QposFile, fps: float | None) -> float:
    """The sample rate: the one given, else the file's (both must agree when both exist)."""
    if fps is not None:
        fps = check_fps(float(fps), path, "fps")
        if content.fps is not None and content.fps != fps:
            raise MotionError(f"{path}: the file states fps {content.fps:g}, not {fps:g}")
        return fps
    if content.fps is None:
        raise MotionError(f"{path} states no sample rate; pass fps (--fps)")
    return content.fps


def _fitted(
    path: Path, robot: Robot, content: QposFile, kind: str, order: str, fps: float
) -> ImportedMotion:
    """The file's rows as a motion of ``robot``, its quaternion order checked (module doc)."""
    try:
        q = qpos.to_configurations(robot, content.rows, order, content.joints)
    except MotionError as exc:
        raise MotionError(f"{path}: {exc}") from None
    notes = _limit_notes(path, robot, q)  # first: joints misread make any posture look wrong
    try:
        order, q, note = _checked_order(robot, content, order, q, 1.0 / fps)
    except MotionError as exc:
        raise MotionError(f"{path}: {exc}") from None
    notes += [note] if note else []
    t = np.arange(len(q)) / fps
    try:
        motion = Motion(t, q, robot.name, robot.joint_names).check_robot(robot)
    except MotionError as exc:
        raise MotionError(f"{path}: {exc}") from None
    return ImportedMotion(motion, kind, order, tuple(notes))


def _checked_order(
    robot: Robot, content: QposFile, order: str, q: np.ndarray, period: float
) -> tuple[str, np.ndarray, str]:
    """The root quaternion order to read ``content`` (sampled every ``period`` s) in, the
    configurations in that order (``q`` when it is the stated ``order``), and a note ('' when
    none); :class:`MotionError` when neither order puts the feet on the ground
    (:mod:`taskrec.importers.checks`)."""
    stated = checks.posture_check(robot, q, period)
    other = qpos.other_order(order)
    q_other = qpos.to_configurations(robot, content.rows, other, content.joints)
    swapped = checks.posture_check(robot, q_other, period)
    better = checks.better_standing(stated, swapped)
    if stated.plausible and not (swapped.plausible and better):
        return order, q, ""
    comparison = (
        f"root lean {np.degrees(swapped.lean):.0f}° against {np.degrees(stated.lean):.0f}°, "
        f"stiller foot {100 * swapped.skate:.1f} cm/s against {100 * stated.skate:.1f}"
    )
    if swapped.plausible:
        why = stated.problem or f"it stands better ({comparison})"
        return other, q_other, f"root quaternion read as {other}, not {order}: {why}"
    if better and abs(swapped.height) <= checks.FLOATING:
        note = (
            f"root quaternion read as {other}, not {order}: the robot stands in neither order, "
            f"and it is more upright with stiller feet in {other} ({comparison})"
        )
        return other, q_other, note
    if min(abs(stated.height), abs(swapped.height)) <= checks.FLOATING:
        note = (
            f"root quaternion order {order} kept unchecked: the robot stands in neither order "
            f"({order}: {stated.problem}; {other}: {swapped.problem or 'not upright'})"
        )
        return order, q, note
    raise MotionError(
        f"root quaternion: read as {order}, {stated.problem}; as {other}, {swapped.problem}; "
        "check the column layout"
    )


def _limit_notes(path: Path, robot: Robot, q: np.ndarray) -> list[str]:
    """A note on the joints beyond their limits, or :class:`MotionError` when one is beyond
    them by more than :data:`~taskrec.motion.GROSS_EXCESS`."""
    found = checks.limit_excess(robot, q)
    if not found:
        return []
    name, excess, sample = found[0]
    if excess > GROSS_EXCESS:
        raise MotionError(
            f"{path}: joint '{name}' is {excess:.3g} beyond its limit at sample {sample}: "
            "degrees, another joint order or another robot?"
        )
    listed = ", ".join(f"{n} by {e:.3g}" for n, e, _ in found[:3])
    more = f" and {len(found) - 3} more" if len(found) > 3 else ""
    return [f"joints beyond their limits (tolerance {checks.LIMIT_TOLERANCE:g}): {listed}{more}"]


def export_motion(
    motion: Motion,
    path: str | Path,
    robot: Robot,
    *,
    format: str = "taskrec",
    quaternion: str | None = None,
    overwrite: bool = False,
) -> Path:
    """Write ``motion`` of ``robot`` to ``path`` in ``format``, atomically; return the path.

    The foreign formats store a rate, not times: the motion must be sampled uniformly (to 1e-9
    of its step), and it is read back starting at ``t = 0``. An existing file is kept (and
    :class:`MotionError` raised) unless ``overwrite``.
    """
    require(motion, Motion, "motion", "a taskrec Motion (taskrec.Motion, taskrec.load_motion)")
    _check_arguments(path, robot, format, None, quaternion)
    require(robot, Robot, "robot", "a taskrec Robot (taskrec.load_robot)")
    path = Path(path)
    kind = _check_format(format)
    if kind == "taskrec":
        return save_motion(motion, path, robot=robot, overwrite=overwrite)
    motion = motion.check_robot(robot)
    fps = _uniform_rate(motion)
    order = qpos.check_order(quaternion or DEFAULT_ORDER[kind])
    rows = qpos.to_rows(robot, motion.q, order)
    joints = qpos.file_joints(robot, None)
    if kind == "mujoco" and path.suffix.lower() == ".npz":
        content = qpos_npz_bytes(rows, fps, joints)
    elif path.suffix.lower() == ".csv":
        content = numeric_csv_text(rows, fps, joints).encode("utf-8")
    else:
        raise MotionError(f"a {kind} motion is written to .csv{' or .npz' * (kind == 'mujoco')}")
    return write_file(path, content, overwrite, MotionError)


def _uniform_rate(motion: Motion) -> float:
    """The rate [Hz] of a uniformly sampled motion, else :class:`MotionError`."""
    if len(motion) < 2:
        raise MotionError("a motion of one sample has no rate to write")
    steps = np.diff(motion.t)
    dt = float(np.median(steps))
    if np.max(np.abs(steps - dt)) > 1e-9 * max(dt, 1e-300) + 1e-12:
        raise MotionError("the motion is not sampled uniformly; this format stores only a rate")
    fps = 1.0 / dt
    nice = round(fps, 6)  # rates are set as round numbers: write 30, not 30.000000000000004
    return nice if abs(nice - fps) <= 1e-9 * fps else fps
