"""Build tasks from stack-file entries (mappings, as read from YAML or JSON).

An entry names its ``kind`` and what it acts on, its ``gain`` [1/s], and its target, either
absolute (``target``) or relative to the feature's value at the initial configuration
(``offset``); with neither, the task holds its initial value. Per kind:

============================  =====================  ==========================================
kind                          acts on                target / offset
============================  =====================  ==========================================
``position``                  ``frames: [F]``,       world point [m] / displacement [m];
                              ``dims`` (optional)    both restricted to ``dims``
``orientation``               ``frames: [F]``        3×3 rotation / rotation vector [rad],
                                                     world axes, applied on the left
``pose``                      ``frames: [F]``        ``{translation, rotation}`` (3, 3×3) /
                                                     ``{translation, rotation}`` (3 [m], 3 [rad])
``pose_decoupled``            ``frames: [F]``        as for ``pose``; error
                                                     ``[Rᵀ (p - p*), log3(R*ᵀ R)]`` (TSID's)
``frame``                     ``frames: [F]``,       as for ``pose`` (the whole placement, also
                              ``dims`` (rows 0..5    the rows not controlled: their part of the
                              of ``log6``, default   target sets the axes the error is taken in)
                              ``[0, 1, 2]``)
``com``                       ``dims`` (optional)    CoM [m] / displacement [m] on ``dims``
``relative_position``         ``frames: [A, B]``     ``p_B - p_A`` [m] / change of it [m]
``relative_position_in_a``    ``frames: [A, B]``     ``R_Aᵀ (p_B - p_A)`` [m], A's axes / change
``gaze``                      ``frames: [F]``        ``point: [x, y, z]`` [m] (target is 0)
``posture``                   ``joints: [...]``      angles [rad] / change of them [rad]
============================  =====================  ==========================================

Every value is checked here, where it enters: names are strings, the gain a number (not a
boolean), and targets, offsets and gaze points flat lists (rotations 3×3 nested lists) of
finite numbers of magnitude at most :data:`MAX_VALUE`; messages quote at most 80 characters
of a bad value (:func:`taskrec.text_files.quoted`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.errors import TaskSpecError
from taskrec.robot import Robot
from taskrec.tasks.base import Task, as_rotation, as_vector, check_dims
from taskrec.tasks.com import ComTask
from taskrec.tasks.frame import FrameTask
from taskrec.tasks.gaze import GazeTask
from taskrec.tasks.orientation import OrientationTask
from taskrec.tasks.pose import PoseTask
from taskrec.tasks.pose_decoupled import DecoupledPoseTask
from taskrec.tasks.position import PositionTask
from taskrec.tasks.posture import PostureTask
from taskrec.tasks.relative_position import RelativePositionInATask, RelativePositionTask
from taskrec.text_files import is_number, quoted

#: Largest magnitude of a target, offset or gaze-point value [m, rad]: a robot's workspace is a
#: few metres, so 1 km only guards against absurd values (1e308) that break the controller.
MAX_VALUE = 1e3
#: Longest task, frame or joint name accepted [characters].
MAX_NAME = 200

TASK_KINDS: dict[str, type[Task]] = {
    cls.kind: cls
    for cls in (
        PositionTask,
        OrientationTask,
        PoseTask,
        DecoupledPoseTask,
        FrameTask,
        ComTask,
        RelativePositionTask,
        RelativePositionInATask,
        GazeTask,
        PostureTask,
    )
}

_COMMON_KEYS = {"name", "kind", "gain", "target", "offset"}
_KEYS: dict[str, set[str]] = {
    "position": _COMMON_KEYS | {"frames", "dims"},
    "orientation": _COMMON_KEYS | {"frames"},
    "pose": _COMMON_KEYS | {"frames"},
    "pose_decoupled": _COMMON_KEYS | {"frames"},
    "frame": _COMMON_KEYS | {"frames", "dims"},
    "com": _COMMON_KEYS | {"dims", "frames"},
    "relative_position": _COMMON_KEYS | {"frames", "dims"},
    "relative_position_in_a": _COMMON_KEYS | {"frames", "dims"},
    "gaze": {"name", "kind", "gain", "frames", "point"},
    "posture": _COMMON_KEYS | {"joints"},
}
_FRAME_COUNT = {
    "position": 1,
    "orientation": 1,
    "pose": 1,
    "pose_decoupled": 1,
    "frame": 1,
    "relative_position": 2,
    "relative_position_in_a": 2,
    "gaze": 1,
}


def task_name(entry: Mapping[str, Any]) -> str:
    """The name an entry's task gets: its ``name`` or ``kind:frame[,frame]``."""
    if entry.get("name"):
        return str(entry["name"])
    kind = str(entry.get("kind", "task"))
    frames = entry.get("frames") or []
    if isinstance(frames, str):
        frames = [frames]
    elif not isinstance(frames, list | tuple):
        frames = []  # refused when the task is built
    if kind == "posture":
        return "posture"
    return f"{kind}:{','.join(map(str, frames))}" if frames else kind


def build_task(robot: Robot, entry: Mapping[str, Any], data0: pin.Data) -> Task:
    """Build the task an entry describes; ``data0`` holds the kinematics of the initial
    configuration (for ``offset`` targets and held values)."""
    kind, name, frames = _checked_entry(entry)
    unknown = set(entry) - _KEYS[kind]
    if unknown:
        keys = ", ".join(sorted(quoted(str(k), 40).strip("'") for k in unknown))
        raise TaskSpecError(f"task '{name}': unknown key(s) {keys} for kind '{kind}'")
    if "gain" not in entry:
        raise TaskSpecError(f"task '{name}': missing 'gain' (decay rate in 1/s)")
    if "target" in entry and "offset" in entry:
        raise TaskSpecError(f"task '{name}': give either 'target' or 'offset', not both")
    gain = _gain(entry["gain"], name)

    if kind == "position":
        dims = check_dims(entry.get("dims"), name)
        task: Task = PositionTask(robot, frames[0], [0.0] * len(dims), gain, dims, name)
    elif kind == "com":
        dims = check_dims(entry.get("dims"), name)
        task = ComTask(robot, [0.0] * len(dims), gain, dims, name)
    elif kind in ("relative_position", "relative_position_in_a"):
        dims = check_dims(entry.get("dims"), name)
        relative = RelativePositionTask if kind == "relative_position" else RelativePositionInATask
        task = relative(robot, frames[0], frames[1], [0.0] * len(dims), gain, dims, name)
    elif kind == "orientation":
        task = OrientationTask(robot, frames[0], np.eye(3), gain, name)
    elif kind == "pose":
        task = PoseTask(robot, frames[0], pin.SE3.Identity(), gain, name)
    elif kind == "pose_decoupled":
        task = DecoupledPoseTask(robot, frames[0], pin.SE3.Identity(), gain, name)
    elif kind == "frame":
        task = FrameTask(robot, frames[0], pin.SE3.Identity(), gain, entry.get("dims"), name)
    elif kind == "gaze":
        if "point" not in entry:
            raise TaskSpecError(f"task '{name}': a gaze task needs 'point: [x, y, z]' (world, m)")
        point = _vector(entry["point"], 3, f"task '{name}': point")
        task = GazeTask(robot, frames[0], point, gain, name)
        task.local_point(data0)  # refuses a point behind the frame at the start
        return task
    else:
        joints = entry.get("joints")
        if not isinstance(joints, list) or not joints:
            raise TaskSpecError(f"task '{name}': a posture task needs 'joints: [name, ...]'")
        for joint in joints:
            if not isinstance(joint, str) or len(joint) > MAX_NAME:
                raise TaskSpecError(f"task '{name}': a joint must be a string, got {quoted(joint)}")
        task = PostureTask(robot, joints, [0.0] * len(joints), gain, name)

    initial = task.value(robot, data0)
    task.set_target_from_value(_target(task, initial, entry, name))
    return task


def _checked_entry(entry: Any) -> tuple[str, str, list[str]]:
    """The ``kind``, the name and the frames of a task entry, checked (a mapping, a known kind,
    a string name of at most :data:`MAX_NAME` characters, frame names)."""
    if not isinstance(entry, Mapping):
        raise TaskSpecError(f"a task entry must be a mapping, got {quoted(entry)}")
    given = entry.get("name")
    if given is not None and (not isinstance(given, str) or len(given) > MAX_NAME):
        raise TaskSpecError(
            f"a task's 'name' must be a string of at most {MAX_NAME} characters, got "
            f"{quoted(given)}"
        )
    label = quoted(task_name(entry)).strip("'\"")  # for messages, before frames are checked
    kind = entry.get("kind")
    if not isinstance(kind, str) or kind not in TASK_KINDS:
        known = ", ".join(TASK_KINDS)
        raise TaskSpecError(f"task '{label}': unknown kind {quoted(kind)} (known: {known})")
    frames = _frames(entry, kind, label)
    return kind, task_name(entry), frames


def _gain(value: Any, name: str) -> float:
    """The ``gain`` of an entry: a number or a numeric string, not a boolean (its range is
    checked by the task)."""
    number = _element(value)
    if number is None:
        raise TaskSpecError(f"task '{name}': gain must be a number, got {quoted(value)}")
    return number


def _frames(entry: Mapping[str, Any], kind: str, name: str) -> list[str]:
    """The entry's frames (one name may be given as a string), checked to be as many names
    as ``kind`` needs."""
    count = _FRAME_COUNT.get(kind, 0)
    frames = entry.get("frames", [])
    if isinstance(frames, str):
        frames = [frames]
    if not isinstance(frames, list) or len(frames) != count:
        raise TaskSpecError(f"task '{name}': kind '{kind}' needs 'frames' with {count} name(s)")
    for frame in frames:
        if not isinstance(frame, str) or not frame or len(frame) > MAX_NAME:
            raise TaskSpecError(f"task '{name}': a frame must be a name, got {quoted(frame)}")
    return list(frames)


def _element(value: Any) -> float | None:
    """One value of a vector: a number, or a numeric string (YAML 1.1 reads ``1e-3`` as a
    string); None for anything else."""
    if not (is_number(value) or isinstance(value, str)):
        return None
    try:
        return float(value)
    except ValueError:
        return None
    except OverflowError:  # an integer beyond the range of floats
        return float("inf")


def _vector(value: Any, size: int, what: str) -> np.ndarray:
    """``value`` as a flat vector of ``size`` finite numbers of magnitude at most
    :data:`MAX_VALUE`, or a :class:`TaskSpecError` naming ``what``."""
    if isinstance(value, np.ndarray) and value.ndim == 1:
        value = value.tolist()
    if not isinstance(value, list | tuple):
        raise TaskSpecError(f"{what} must be a list of {size} numbers, got {quoted(value)}")
    if len(value) != size:
        raise TaskSpecError(f"{what} must have {size} values, got {len(value)}")
    numbers = [_element(v) for v in value]
    for item, number in zip(value, numbers, strict=True):
        if number is None:
            raise TaskSpecError(f"{what} must be a flat list of numbers, got {quoted(item)} in it")
        if not np.isfinite(number):
            raise TaskSpecError(f"{what} contains NaN or infinite values")
        if abs(number) > MAX_VALUE:
            raise TaskSpecError(f"{what}: {number:g} is beyond +-{MAX_VALUE:g} (m, rad)")
    return as_vector(numbers, size, what)


def _rotation(value: Any, what: str) -> np.ndarray:
    """``value`` as a rotation matrix: 3 lists of 3 numbers (:func:`as_rotation`)."""
    if isinstance(value, np.ndarray) and value.shape == (3, 3):
        value = value.tolist()
    if not isinstance(value, list | tuple) or len(value) != 3:
        raise TaskSpecError(f"{what} must be a 3x3 rotation matrix, got {quoted(value)}")
    rows = [_vector(row, 3, what) for row in value]
    return as_rotation(np.array(rows), what)


def _target(task: Task, initial: Any, entry: Mapping[str, Any], name: str) -> Any:
    """The absolute target of ``task`` from the entry's ``target`` or ``offset``."""
    what = f"task '{name}'"
    if isinstance(task, OrientationTask):
        if "target" in entry:
            return _rotation(entry["target"], f"{what} target")
        offset = _vector(entry.get("offset", [0, 0, 0]), 3, f"{what} offset")
        return pin.exp3(offset) @ initial
    if isinstance(task, PoseTask | FrameTask):
        if "target" in entry:
            target = entry["target"]
            if not isinstance(target, dict) or set(target) != {"translation", "rotation"}:
                raise TaskSpecError(f"{what} target must be {{translation: [3], rotation: 3x3}}")
            return pin.SE3(
                _rotation(target["rotation"], f"{what} target rotation"),
                _vector(target["translation"], 3, f"{what} target translation"),
            )
        offset = entry.get("offset", {"translation": [0, 0, 0], "rotation": [0, 0, 0]})
        if not isinstance(offset, dict) or not set(offset) <= {"translation", "rotation"}:
            raise TaskSpecError(f"{what} offset must be {{translation: [3], rotation: [3]}}")
        translation = _vector(offset.get("translation", [0, 0, 0]), 3, f"{what} offset")
        rotation = _vector(offset.get("rotation", [0, 0, 0]), 3, f"{what} offset rotation")
        return pin.SE3(pin.exp3(rotation) @ initial.rotation, initial.translation + translation)
    size = task.dim
    if "target" in entry:
        return _vector(entry["target"], size, f"{what} target")
    return initial + _vector(entry.get("offset", np.zeros(size)), size, f"{what} offset")
