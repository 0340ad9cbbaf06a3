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
    if kind == "posture":
        return "posture"
    return f"{kind}:{','.join(map(str, frames))}" if frames else kind


def build_task(robot: Robot, entry: Mapping[str, Any], data0: pin.Data) -> Task:
    """Build the task an entry describes; ``data0`` holds the kinematics of the initial
    configuration (for ``offset`` targets and held values)."""
    if not isinstance(entry, Mapping):
        raise TaskSpecError(f"a task entry must be a mapping, got {entry!r}")
    kind = entry.get("kind")
    if not isinstance(kind, str) or kind not in TASK_KINDS:
        known = ", ".join(TASK_KINDS)
        raise TaskSpecError(f"task '{task_name(entry)}': unknown kind {kind!r} (known: {known})")
    name = task_name(entry)
    unknown = set(entry) - _KEYS[kind]
    if unknown:
        keys = ", ".join(sorted(map(str, unknown)))
        raise TaskSpecError(f"task '{name}': unknown key(s) {keys} for kind '{kind}'")
    if "gain" not in entry:
        raise TaskSpecError(f"task '{name}': missing 'gain' (decay rate in 1/s)")
    if "target" in entry and "offset" in entry:
        raise TaskSpecError(f"task '{name}': give either 'target' or 'offset', not both")
    frames = _frames(entry, kind, name)
    gain = entry["gain"]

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
        task = GazeTask(robot, frames[0], entry["point"], gain, name)
        task.local_point(data0)  # refuses a point behind the frame at the start
        return task
    else:
        joints = entry.get("joints")
        if not isinstance(joints, list) or not joints:
            raise TaskSpecError(f"task '{name}': a posture task needs 'joints: [name, ...]'")
        task = PostureTask(robot, joints, [0.0] * len(joints), gain, name)

    initial = task.value(robot, data0)
    task.set_target_from_value(_target(task, initial, entry, name))
    return task


def _frames(entry: Mapping[str, Any], kind: str, name: str) -> list[str]:
    """The entry's frames (one name may be given as a string), checked to be as many as
    ``kind`` needs."""
    count = _FRAME_COUNT.get(kind, 0)
    frames = entry.get("frames", [])
    if isinstance(frames, str):
        frames = [frames]
    if not isinstance(frames, list) or len(frames) != count:
        raise TaskSpecError(f"task '{name}': kind '{kind}' needs 'frames' with {count} name(s)")
    return [str(f) for f in frames]


def _target(task: Task, initial: Any, entry: Mapping[str, Any], name: str) -> Any:
    """The absolute target of ``task`` from the entry's ``target`` or ``offset``."""
    what = f"task '{name}'"
    if isinstance(task, OrientationTask):
        if "target" in entry:
            return as_rotation(entry["target"], f"{what} target")
        offset = as_vector(entry.get("offset", [0, 0, 0]), 3, f"{what} offset")
        return pin.exp3(offset) @ initial
    if isinstance(task, PoseTask | FrameTask):
        if "target" in entry:
            target = entry["target"]
            if not isinstance(target, dict) or set(target) != {"translation", "rotation"}:
                raise TaskSpecError(f"{what} target must be {{translation: [3], rotation: 3x3}}")
            return pin.SE3(
                as_rotation(target["rotation"], f"{what} target rotation"),
                as_vector(target["translation"], 3, f"{what} target translation"),
            )
        offset = entry.get("offset", {"translation": [0, 0, 0], "rotation": [0, 0, 0]})
        if not isinstance(offset, dict) or not set(offset) <= {"translation", "rotation"}:
            raise TaskSpecError(f"{what} offset must be {{translation: [3], rotation: [3]}}")
        translation = as_vector(offset.get("translation", [0, 0, 0]), 3, f"{what} offset")
        rotation = as_vector(offset.get("rotation", [0, 0, 0]), 3, f"{what} offset rotation")
        return pin.SE3(pin.exp3(rotation) @ initial.rotation, initial.translation + translation)
    size = task.dim
    if "target" in entry:
        return as_vector(entry["target"], size, f"{what} target")
    return initial + as_vector(entry.get("offset", np.zeros(size)), size, f"{what} offset")
