"""DeepMimic human motion clips (shipped with pybullet) as taskrec motions of the humanoid.

pybullet's ``pybullet_data`` holds motion-capture clips retargeted to the DeepMimic humanoid
(``data/motions/humanoid3d_*.txt``), read where pybullet installed them, never copied. The
humanoid's model is :mod:`taskrec.mocap.humanoid`; Pinocchio orders its joints depth-first, not in
the clips' order, and :func:`load_clip` maps them by name.

**Axes.** The clips are y-up: x forward, y up, z to the character's right. taskrec's world is z-up,
so the whole clip is turned by :data:`~taskrec.mocap.markers.Y_UP_TO_Z_UP` (+90° about x): world x
forward, y to the left, z up. The links keep the URDF's frames, so a link frame's rotation is the
world rotation times pybullet's, and the spherical joints' quaternions are the clips' own.

**Clip frames.** JSON ``{"Loop": ..., "Frames": [[...], ...]}``; each frame is 44 numbers: the
duration (s) until the next frame, the root position (3, m), the root quaternion ``w, x, y, z``,
then per joint of :data:`CLIP_JOINTS` a quaternion ``w, x, y, z`` (spherical) or an angle (rad).
Some clips store quaternions of norm up to 1.4; they are normalized (pybullet does the same when it
turns them into rotations), and their signs are made continuous from frame to frame.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin

from taskrec.errors import MotionError
from taskrec.mocap.humanoid import ROBOT_NAME, load_humanoid, pybullet_data_directory
from taskrec.mocap.markers import Y_UP_TO_Z_UP
from taskrec.motion import Motion
from taskrec.text_files import load_json

#: The joints of a clip frame in their order, with the number of values each takes (4: a
#: quaternion ``w, x, y, z``; 1: an angle in rad).
CLIP_JOINTS: tuple[tuple[str, int], ...] = (
    ("chest", 4),
    ("neck", 4),
    ("right_hip", 4),
    ("right_knee", 1),
    ("right_ankle", 4),
    ("right_shoulder", 4),
    ("right_elbow", 1),
    ("left_hip", 4),
    ("left_knee", 1),
    ("left_ankle", 4),
    ("left_shoulder", 4),
    ("left_elbow", 1),
)

#: Values in one clip frame: duration, root position (3), root quaternion (4), the joints.
FRAME_SIZE = 1 + 3 + 4 + sum(size for _, size in CLIP_JOINTS)

_CLIP_PREFIX = "humanoid3d_"


def clips_directory() -> Path:
    """The folder of the DeepMimic clips inside ``pybullet_data``."""
    return pybullet_data_directory() / "data" / "motions"


def available_clips() -> list[str]:
    """Names of the installed humanoid clips (e.g. ``humanoid3d_punch``), sorted."""
    return sorted(p.stem for p in clips_directory().glob(f"{_CLIP_PREFIX}*.txt"))


# --- clips --------------------------------------------------------------------------------------


def _value_name(index: int) -> str:
    """What entry ``index`` of a clip frame holds, e.g. ``duration`` or ``right_knee``."""
    if index == 0:
        return "duration"
    if index < 4:
        return "root position"
    if index < 8:
        return "root quaternion"
    offset = 8
    for name, size in CLIP_JOINTS:
        if index < offset + size:
            return name
        offset += size
    return "?"


def _clip_path(name_or_path: str | Path) -> Path:
    """The file of a clip given by name (``humanoid3d_punch`` or ``punch``) or path."""
    text = str(name_or_path)
    if isinstance(name_or_path, Path) or "/" in text or "\\" in text or Path(text).suffix:
        path = Path(text)
        if not path.is_file():
            raise MotionError(f"clip file not found: {path}")
        return path
    known = available_clips()
    for name in (text, _CLIP_PREFIX + text):
        if name in known:
            return clips_directory() / f"{name}.txt"
    raise MotionError(f"unknown DeepMimic clip '{text}' (known: {', '.join(known)})")


def _frame_list(path: Path) -> list:
    """The ``Frames`` list of a clip file, or :class:`MotionError`."""
    content = load_json(path, MotionError)  # a regular, bounded UTF-8 file of plain JSON
    frames = content.get("Frames") if isinstance(content, dict) else None
    if not isinstance(frames, list) or not frames:
        raise MotionError(f"clip {path} has no 'Frames' list (a JSON object with one is expected)")
    return frames


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def read_clip_frames(path: str | Path) -> np.ndarray:
    """The frames of a clip file, checked, shape ``(T, FRAME_SIZE)`` (see the module docstring).

    Raises :class:`MotionError` naming the file and the first bad frame (counting from 0) for: a
    file that is not JSON or has no ``Frames``, a frame that is not a list of numbers or has the
    wrong number of values, non-finite values, a non-positive duration (every frame but the last
    needs one; the last frame's is not used), a clip whose frames all fit another skeleton.
    """
    path = Path(path)
    frames = _frame_list(path)
    for k, frame in enumerate(frames):
        if not isinstance(frame, list) or not all(_is_number(v) for v in frame):
            raise MotionError(f"clip {path}: frame {k} is not a list of numbers")
    sizes = {len(frame) for frame in frames}
    if len(sizes) == 1 and FRAME_SIZE not in sizes:
        raise MotionError(
            f"clip {path} has frames of {sizes.pop()} values, which matches no known skeleton "
            f"(the DeepMimic humanoid's have {FRAME_SIZE}): a clip for another character?"
        )
    for k, frame in enumerate(frames):
        if len(frame) != FRAME_SIZE:
            raise MotionError(
                f"clip {path}: frame {k} has {len(frame)} values, expected {FRAME_SIZE}"
            )
    values = np.array(frames, dtype=float)
    bad = ~np.isfinite(values)
    if bad.any():
        k, i = np.argwhere(bad)[0]
        raise MotionError(
            f"clip {path}: frame {k} has a non-finite value {values[k, i]} ({_value_name(i)})"
        )
    durations = values[:-1, 0]
    if (durations <= 0).any():
        k = int(np.argmax(durations <= 0))
        raise MotionError(
            f"clip {path}: frame {k} has duration {durations[k]:g} s; every frame but the last "
            f"needs a positive duration"
        )
    return values


def _unit_continuous(wxyz: np.ndarray, path: Path, what: str) -> np.ndarray:
    """Quaternions ``(T, 4)`` normalized, signs flipped so that successive ones have dot >= 0."""
    norms = np.linalg.norm(wxyz, axis=1)
    if (norms < 1e-6).any():
        k = int(np.argmax(norms < 1e-6))
        raise MotionError(f"clip {path}: frame {k} has a zero {what} quaternion")
    unit = wxyz / norms[:, None]
    signs = np.ones(len(unit))
    for k in range(1, len(unit)):
        signs[k] = signs[k - 1] * (1.0 if unit[k] @ unit[k - 1] >= 0 else -1.0)
    return unit * signs[:, None]


def _quaternion_product(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product of quaternions ``w, x, y, z`` (broadcast over leading axes)."""
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        axis=-1,
    )


def _frames_to_configurations(frames: np.ndarray, model: pin.Model, path: Path) -> np.ndarray:
    """Configurations ``(T, nq)`` (Pinocchio order, z-up world) of clip frames ``(T, 44)``.

    The root position and orientation are turned from the clip's y-up world to the z-up one; the
    quaternions go from the clip's ``w, x, y, z`` to Pinocchio's ``x, y, z, w``.
    """
    q = np.zeros((len(frames), model.nq))
    q[:, 0:3] = frames[:, 1:4] @ Y_UP_TO_Z_UP.T
    turn = pin.Quaternion(Y_UP_TO_Z_UP)
    turn_wxyz = np.array([turn.w, turn.x, turn.y, turn.z])
    root = _quaternion_product(turn_wxyz, _unit_continuous(frames[:, 4:8], path, "root"))
    q[:, 3:7] = root[:, [1, 2, 3, 0]]
    offset = 8
    for name, size in CLIP_JOINTS:
        i = model.joints[model.getJointId(name)].idx_q
        if size == 4:
            wxyz = _unit_continuous(frames[:, offset : offset + 4], path, name)
            q[:, i : i + 4] = wxyz[:, [1, 2, 3, 0]]
        else:
            q[:, i] = frames[:, offset]
        offset += size
    return q


def load_clip(name_or_path: str | Path) -> Motion:
    """A DeepMimic clip as a :class:`~taskrec.motion.Motion` of the ``deepmimic_humanoid``.

    Args:
        name_or_path: A clip name from :func:`available_clips` (``"humanoid3d_punch"``, or just
            ``"punch"``), or the path of a clip file.

    Returns:
        The motion: ``t`` (s) from 0, cumulating the frame durations; ``q`` of shape
        ``(T, nq)`` in the model's joint order (free flyer ``x, y, z, qx, qy, qz, qw`` in the
        z-up world, unit quaternions), one row per clip frame.
    """
    path = _clip_path(name_or_path)
    frames = read_clip_frames(path)
    robot = load_humanoid()
    t = np.concatenate([[0.0], np.cumsum(frames[:-1, 0])])
    q = _frames_to_configurations(frames, robot.model, path)
    return Motion(t, q, ROBOT_NAME, robot.joint_names)
