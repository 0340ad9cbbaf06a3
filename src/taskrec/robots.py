"""Robot models: Pinocchio models of the humanoids shipped by ``example-robot-data``, or any URDF.

A :class:`~taskrec.robot.Robot` bundles a :class:`pinocchio.Model` with what taskrec needs around
it: named reference postures (from the robot's SRDF when it has one), and a table of *frame
aliases* naming the frames a researcher usually means (``left_hand``, ``head``, ``right_foot``,
...), so that stack files and candidate libraries can be written once for several robots.

Conventions (Pinocchio's): configurations ``q`` have ``nq`` entries, with the free-flyer root first
as ``x, y, z, qx, qy, qz, qw`` (metres, unit quaternion); velocities and Jacobian columns live in
the model's tangent space (``nv`` entries, the free-flyer twist in the root's local frame).
The world frame is z-up; for the named humanoids the reference postures put the lower sole at z = 0.

The URDF and SRDF parsers (urdfdom, in C++) print their complaints on the process's stderr
(file descriptor 2), not through Python. While they run that descriptor points into a temporary
file (:func:`quiet_parse`): when the parse fails, the first line they printed is the reason
in the one-line :class:`~taskrec.errors.RobotError`; when it succeeds despite complaints, that line
becomes a :class:`~taskrec.errors.TaskrecWarning`. Nothing reaches the terminal directly.
"""

from __future__ import annotations

import contextlib
import importlib.metadata
import os
import sys
import tempfile
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import TypeVar

import numpy as np
import pinocchio as pin

from taskrec.arguments import require_optional, require_path
from taskrec.errors import RobotError, TaskrecWarning
from taskrec.robot import Robot

_T = TypeVar("_T")

#: Bytes of a parser's captured output read back (the rest is dropped).
CAPTURE_LIMIT = 64 * 1024
#: Characters of a parser's message quoted in an error or a warning.
MESSAGE_LIMIT = 200


@dataclass(frozen=True)
class _AddedFrame:
    """An operational frame taskrec adds to a model: at the origin of ``like`` (an existing frame),
    with its axes aligned with the world's (x forward, z up) in the default posture."""

    name: str
    like: str


@dataclass(frozen=True)
class _RobotSpec:
    """Where a named robot's files are inside example-robot-data and how to read them."""

    urdf: str
    srdf: str | None
    aliases: dict[str, str]
    default_posture: str
    added_frames: tuple[_AddedFrame, ...] = ()
    #: Rotation vector (rad) of the root in the neutral posture, for models that are not z-up.
    base_rotation: tuple[float, float, float] = (0.0, 0.0, 0.0)
    #: Extra named postures: joint name -> value (rad), on top of the neutral posture.
    postures: dict[str, dict[str, float]] = field(default_factory=dict)


_ROBOTS: dict[str, _RobotSpec] = {
    "talos": _RobotSpec(
        urdf="talos_data/robots/talos_reduced.urdf",
        srdf="talos_data/srdf/talos.srdf",
        aliases={
            "left_hand": "gripper_left_base_link",
            "right_hand": "gripper_right_base_link",
            "head": "rgbd_link",
            "left_foot": "left_sole_link",
            "right_foot": "right_sole_link",
            "left_elbow": "arm_left_4_link",
            "right_elbow": "arm_right_4_link",
            "torso": "torso_2_link",
            "pelvis": "base_link",
        },
        default_posture="half_sitting",
    ),
    "romeo": _RobotSpec(
        urdf="romeo_description/urdf/romeo_small.urdf",
        srdf="romeo_description/srdf/romeo_small.srdf",
        aliases={
            "left_hand": "l_gripper",
            "right_hand": "r_gripper",
            "head": "gaze",
            "left_foot": "l_sole",
            "right_foot": "r_sole",
            "left_elbow": "LElbowRollLink",
            "right_elbow": "RElbowRollLink",
            "torso": "torso",
            "pelvis": "body",
        },
        default_posture="half_sitting",
    ),
    "g1": _RobotSpec(
        urdf="g1_description/urdf/g1_29dof_rev_1_0.urdf",
        srdf=None,
        aliases={
            "left_hand": "left_rubber_hand",
            "right_hand": "right_rubber_hand",
            "head": "gaze",
            "left_foot": "left_ankle_roll_link",
            "right_foot": "right_ankle_roll_link",
            "left_elbow": "left_elbow_link",
            "right_elbow": "right_elbow_link",
            "torso": "torso_link",
            "pelvis": "pelvis",
        },
        default_posture="standing",
        added_frames=(_AddedFrame("gaze", like="d435_link"),),
        postures={
            # Knees slightly bent, elbows bent: away from the straight-leg singularity.
            "standing": {
                "left_hip_pitch_joint": -0.3,
                "left_knee_joint": 0.6,
                "left_ankle_pitch_joint": -0.3,
                "right_hip_pitch_joint": -0.3,
                "right_knee_joint": 0.6,
                "right_ankle_pitch_joint": -0.3,
                "left_shoulder_roll_joint": 0.2,
                "right_shoulder_roll_joint": -0.2,
                "left_elbow_joint": 0.9,
                "right_elbow_joint": 0.9,
            }
        },
    ),
    "icub": _RobotSpec(
        urdf="icub_description/robots/icub_reduced.urdf",
        srdf="icub_description/srdf/icub.srdf",
        aliases={
            "left_hand": "l_gripper",
            "right_hand": "r_gripper",
            "head": "gaze",
            "left_foot": "l_sole",
            "right_foot": "r_sole",
            "left_elbow": "l_elbow_1",
            "right_elbow": "r_elbow_1",
            "torso": "chest",
            "pelvis": "root_link",
        },
        default_posture="half_sitting",
        added_frames=(_AddedFrame("gaze", like="head"),),
    ),
    "human": _RobotSpec(
        urdf="human_description/robots/human.urdf",
        srdf=None,
        aliases={
            "left_hand": "left_hand",
            "right_hand": "right_hand",
            "head": "middle_head",
            "left_foot": "left_foot",
            "right_foot": "right_foot",
            "left_elbow": "left_lowerarm",
            "right_elbow": "right_lowerarm",
            "torso": "middle_thorax",
            "pelvis": "middle_pelvis",
        },
        default_posture="neutral",
        # The model is y-up: turn it z-up (+90 deg about x), which puts its left side on +y.
        base_rotation=(np.pi / 2, 0.0, 0.0),
    ),
}


#: The motion-capture humanoid of the DeepMimic clips (:mod:`taskrec.mocap`, extra ``mocap``).
_MOCAP_HUMANOID = "deepmimic_humanoid"


def available_robots() -> list[str]:
    """Names accepted by :func:`load_robot` besides a URDF path."""
    return sorted([*_ROBOTS, _MOCAP_HUMANOID])


@cache
def robots_directory() -> Path:
    """The ``robots`` folder of the installed example-robot-data distribution."""
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise RobotError(
            "example-robot-data is not installed (pip install example-robot-data)"
        ) from None
    for f in dist.files or ():
        parts = Path(str(f)).parts
        if "example-robot-data" in parts and "robots" in parts:
            k = parts.index("robots")
            if k > 0 and parts[k - 1] == "example-robot-data":
                return Path(str(dist.locate_file(Path(*parts[: k + 1]))))
    raise RobotError("cannot find the robots folder of the installed example-robot-data")


def load_robot(
    name_or_path: str | Path,
    *,
    free_flyer: bool | None = None,
    srdf: str | Path | None = None,
) -> Robot:
    """Load a robot by registry name (see :func:`available_robots`) or from a URDF file. The
    skeleton of a BVH file (named ``bvh:<stem>`` in its motions and results) is built from
    that file by :func:`taskrec.mocap.bvh_model.skeleton_robot`.

    Args:
        name_or_path: ``"talos"``, ``"romeo"``, ``"g1"``, ``"icub"``, ``"human"``,
            ``"deepmimic_humanoid"`` (with the ``mocap`` extra), or a URDF path.
        free_flyer: Give the model a free-flyer root. Named robots always get one; for a URDF path
            the default is True (humanoids float), pass False for a fixed-base arm.
        srdf: For a URDF path, an SRDF whose ``group_state`` entries become named postures.
    """
    hint = "a robot name (str) or a URDF path"
    require_path(name_or_path, "name_or_path", hint)
    key = str(name_or_path)
    require_optional(free_flyer, bool, "free_flyer", "True or False")
    if srdf is not None:
        require_path(srdf, "srdf", "an SRDF path (str or pathlib.Path)")
    if key.lower() in _ROBOTS:
        return _load_named(key.lower())
    if key.lower() == _MOCAP_HUMANOID:
        from taskrec.mocap.humanoid import load_humanoid  # needs the optional pybullet

        return load_humanoid()
    path = Path(key)
    if key.startswith("bvh:") or path.suffix.lower() == ".bvh":  # taskrec.mocap.bvh_model
        raise RobotError(
            f"the robot '{key}' is the skeleton of a BVH file: build it from that file "
            f"({Path(key.removeprefix('bvh:')).stem}.bvh, taskrec.mocap.bvh_model.skeleton_robot; "
            "on the command line, --robot FILE.bvh)"
        )
    if path.suffix.lower() != ".urdf":
        raise RobotError(
            f"unknown robot '{key}' (known: {', '.join(available_robots())}, or a .urdf path)"
        )
    if not path.is_file():
        raise RobotError(f"URDF file not found: {path}")
    model = _build_model(path, free_flyer if free_flyer is not None else True)
    postures = {"neutral": pin.neutral(model)}
    if srdf is not None:
        postures.update(_srdf_postures(model, Path(srdf)))
    return Robot(model.name, model, postures, {}, "neutral", urdf_path=path)


@cache
def _cached_named(name: str) -> Robot:
    spec = _ROBOTS[name]
    root = robots_directory()
    urdf = root / spec.urdf
    model = _build_model(urdf, True)
    neutral = pin.neutral(model)
    neutral[3:7] = pin.Quaternion(pin.exp3(np.array(spec.base_rotation))).coeffs()
    postures = {"neutral": neutral}
    for pname, values in spec.postures.items():
        q = neutral.copy()
        for jname, value in values.items():
            q[model.joints[model.getJointId(jname)].idx_q] = value
        postures[pname] = q
    if spec.srdf is not None:
        postures.update(_srdf_postures(model, root / spec.srdf))
    for added in spec.added_frames:
        _add_world_aligned_frame(model, added, postures[spec.default_posture])
    robot = Robot(name, model, postures, dict(spec.aliases), spec.default_posture, urdf_path=urdf)
    for q in robot.postures.values():
        _put_feet_on_ground(robot, q)
    return robot


def _load_named(name: str) -> Robot:
    # Hand out a copy so that a caller editing the model cannot affect the next load.
    return _cached_named(name).copy()


def _build_model(urdf: Path, free_flyer: bool) -> pin.Model:
    def build() -> pin.Model:
        if free_flyer:
            return pin.buildModelFromUrdf(str(urdf), pin.JointModelFreeFlyer())
        return pin.buildModelFromUrdf(str(urdf))

    return quiet_parse(build, f"cannot build a model from {urdf}", f"URDF parser on {urdf}")


def quiet_parse(parse: Callable[[], _T], failure: str, noted: str) -> _T:
    """``parse()`` with what it prints on file descriptor 2 captured (module doc).

    Raises :class:`RobotError` ``"<failure>: <reason>"`` when it raises ``RuntimeError`` or
    ``ValueError`` (the reason: the parser's first printed message, else the exception's first
    line); when it succeeds but printed something, warns ``"<noted>: <message>"``."""
    error: Exception | None = None
    with tempfile.TemporaryFile() as sink:
        saved: dict[str, int] = {}
        try:
            _point_stderr_at(sink.fileno(), saved)
            try:
                value = parse()
            except (RuntimeError, ValueError) as exc:
                error = exc
        finally:
            # Twice: Python runs a signal's handler (Ctrl-C, SIGTERM) when a function starts,
            # so a signal that came during the parse interrupts the first call at its start.
            try:
                _restore_stderr(saved)
            finally:
                _restore_stderr(saved)
        sink.seek(0)
        printed = sink.read(CAPTURE_LIMIT).decode("utf-8", "replace").splitlines()
    message = parser_message(printed)
    if error is not None:
        text = str(error).strip()
        reason = message or (text.splitlines()[0] if text else type(error).__name__)
        raise RobotError(f"{failure}: {reason[:MESSAGE_LIMIT]}") from None
    if message:
        warnings.warn(TaskrecWarning(f"{noted}: {message}"), stacklevel=3)
    return value


def parser_message(lines: list[str]) -> str:
    """The first meaningful line of a C++ parser's output: its ``Error:``/``Warning:`` prefix
    and the ``at line ... in file.cpp`` lines left out; at most :data:`MESSAGE_LIMIT`
    characters; "" when there is none."""
    for raw in lines:
        line = raw.strip()
        if not line or line.startswith("at line "):
            continue
        for prefix in ("Error:", "Warning:", "Warn:", "Info:", "Debug:"):
            if line.startswith(prefix):
                line = line[len(prefix) :].strip()
        if line:
            return line[:MESSAGE_LIMIT]
    return ""


def _point_stderr_at(fd: int, saved: dict[str, int]) -> None:
    """Point file descriptor 2 (where C and C++ libraries print) at ``fd``, a copy of the
    previous one kept as ``saved["fd"]`` (first, so that :func:`_restore_stderr` finds it
    whenever this is interrupted); nothing when there is no descriptor 2."""
    with contextlib.suppress(OSError, ValueError):
        sys.stderr.flush()
    try:
        saved["fd"] = os.dup(2)
    except OSError:
        return
    os.dup2(fd, 2)


def _restore_stderr(saved: dict[str, int]) -> None:
    """Point file descriptor 2 back at ``saved["fd"]`` and close that copy; safe to call again
    (after the first call has done it, or was interrupted anywhere)."""
    if "fd" not in saved:
        return
    _flush_c_streams()
    os.dup2(saved["fd"], 2)
    os.close(saved.pop("fd"))


def _flush_c_streams() -> None:
    """Flush the C library's buffered streams (``fflush(NULL)``), where it can be reached."""
    try:
        import ctypes

        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError, TypeError):
        pass


def _srdf_postures(model: pin.Model, srdf: Path) -> dict[str, np.ndarray]:
    if not srdf.is_file():
        raise RobotError(f"SRDF file not found: {srdf}")
    quiet_parse(
        lambda: pin.loadReferenceConfigurations(model, str(srdf), False),
        f"cannot read postures from {srdf}",
        f"SRDF parser on {srdf}",
    )
    return {entry.key(): np.array(entry.data()) for entry in model.referenceConfigurations}


def _add_world_aligned_frame(model: pin.Model, added: _AddedFrame, q: np.ndarray) -> None:
    like_id = model.getFrameId(added.like)
    like = model.frames[like_id]
    data = model.createData()
    pin.framesForwardKinematics(model, data, q)
    o_m_frame = pin.SE3(np.eye(3), data.oMf[like_id].translation.copy())
    j_m_frame = data.oMi[like.parentJoint].actInv(o_m_frame)
    model.addFrame(pin.Frame(added.name, like.parentJoint, like_id, j_m_frame, pin.OP_FRAME))


def _put_feet_on_ground(robot: Robot, q: np.ndarray) -> None:
    """Shift the root vertically (in place) so that the lower sole is at z = 0."""
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    feet = [robot.frame_id(a) for a in ("left_foot", "right_foot")]
    q[2] -= min(data.oMf[f].translation[2] for f in feet)
