"""Recorded motions: timestamped configurations of a robot, and their ``.npz`` / ``.csv`` files.

A :class:`Motion` holds ``T`` samples: times ``t`` (seconds, shape ``(T,)``, strictly increasing)
and configurations ``q`` (shape ``(T, nq)``, Pinocchio order, free-flyer quaternion ``x, y, z, w``).
Files never run code (``.npz`` is read with ``allow_pickle=False``), and every problem with one is
reported as a one-line :class:`~taskrec.errors.MotionError` naming the file.

``.npz`` files hold the arrays ``t``, ``q``, ``robot`` (0-d string) and ``joint_names`` (1-D
strings, the joint layout of ``q``'s columns). ``.csv`` files start with ``# robot: NAME`` and
``# joints: a,b,...`` comment lines, then a header ``t,<configuration names>`` (see
:meth:`taskrec.robot.Robot.configuration_names`) and one row per sample. On reading, the CSV
columns are matched to the model by name, so their order does not matter (the format's lines
are read by :mod:`taskrec.motion_csv`, which the stream of :mod:`taskrec.sequence.stream` reads
through too).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pinocchio as pin

from taskrec.arguments import require, require_names, wrong_type
from taskrec.errors import MotionError
from taskrec.motion_csv import column_order, csv_text, few_names, read_csv_file
from taskrec.motion_npz import npz_bytes, read_npz
from taskrec.outputs import write_file
from taskrec.robot import Robot, position_limits
from taskrec.robots import available_robots, load_robot

#: Shortest step between two samples [s] (a 1 MHz recording; finer steps overflow velocities).
MIN_STEP = 1e-6


@dataclass(eq=False)
class Motion:
    """A sampled motion of one robot.

    Attributes:
        t: Sample times in seconds, shape ``(T,)``, finite and strictly increasing, ``T >= 1``.
        q: Configurations, shape ``(T, nq)``, finite; a free-flyer root is ``x, y, z, qx, qy,
            qz, qw`` (metres, unit quaternion), other joints in rad or m.
        robot: Robot name (registry name such as ``"talos"``, or a URDF's robot name).
        joint_names: The joints (no ``universe``) in the order their entries appear in ``q``.
    """

    t: np.ndarray
    q: np.ndarray
    robot: str
    joint_names: list[str]

    def __post_init__(self) -> None:
        _check_types(self.t, self.q, self.robot, self.joint_names)
        self.t = _numeric(self.t, "t")
        self.q = _numeric(self.q, "q")
        if self.t.ndim != 1 or len(self.t) == 0:
            raise MotionError(f"t must be a non-empty 1-D array, got shape {self.t.shape}")
        if self.q.ndim != 2 or self.q.shape[0] != len(self.t):
            raise MotionError(f"q must have shape ({len(self.t)}, nq), got {self.q.shape}")
        for name, a in (("t", self.t), ("q", self.q)):
            bad = ~(np.isfinite(a) if a.ndim == 1 else np.isfinite(a).all(axis=1))
            if bad.any():
                raise MotionError(
                    f"{name} has NaN or infinite values (first at sample {bad.argmax()})"
                )
        steps = np.diff(self.t)
        if (steps <= 0).any():
            k = int(np.argmax(steps <= 0)) + 1
            raise MotionError(f"t is not strictly increasing at sample {k} (t = {self.t[k]:g} s)")
        close = steps < MIN_STEP * (1.0 - 1e-6)  # a 1 MHz clock read back in floating point
        if close.any():
            k = int(np.argmax(close)) + 1
            raise MotionError(
                f"t steps by {steps[k - 1]:.3g} s at sample {k}: samples closer than "
                f"{MIN_STEP:g} s are not a recording"
            )
        if not self.robot:
            raise MotionError("robot must be a non-empty string, got ''")
        self.joint_names = [str(n) for n in self.joint_names]
        if len(set(self.joint_names)) != len(self.joint_names):
            raise MotionError("joint_names has duplicates")

    def __len__(self) -> int:
        return len(self.t)

    def __repr__(self) -> str:
        nq = self.q.shape[1]
        return f"Motion(robot={self.robot!r}, T={len(self)}, nq={nq}, duration={self.duration:g} s)"

    @property
    def duration(self) -> float:
        """Time from the first to the last sample, in seconds."""
        return float(self.t[-1] - self.t[0])

    @property
    def dt(self) -> float:
        """Median sample period in seconds (NaN for a single sample)."""
        return float(np.median(np.diff(self.t))) if len(self.t) > 1 else float("nan")

    def check_robot(self, robot: Robot) -> Motion:
        """Check that the motion fits ``robot`` (name, joints, width, unit quaternions).

        Returns ``self`` when ``q`` is already in the model's joint order, else a copy with the
        columns of ``q`` reordered to the model's order. Raises :class:`MotionError` otherwise.
        """
        if self.robot != robot.name:
            raise MotionError(f"motion is for robot '{self.robot}', not '{robot.name}'")
        problem = _joint_set_problem(self.joint_names, robot)
        if problem:
            raise MotionError(f"motion's joints do not match robot '{robot.name}': {problem}")
        if self.q.shape[1] != robot.nq:
            raise MotionError(
                f"motion has {self.q.shape[1]} configuration columns, "
                f"robot '{robot.name}' needs {robot.nq}"
            )
        motion = self
        if self.joint_names != robot.joint_names:
            model = robot.model
            start, offset = {}, 0
            for name in self.joint_names:
                start[name] = offset
                offset += model.joints[model.getJointId(name)].nq
            perm = np.concatenate(
                [
                    start[n] + np.arange(model.joints[model.getJointId(n)].nq)
                    for n in robot.joint_names
                ]
            )
            motion = Motion(self.t, self.q[:, perm], self.robot, robot.joint_names)
        _refuse_gross_excess(robot, motion)
        for k, row in enumerate(motion.q):
            if not pin.isNormalized(robot.model, row, 1e-6):
                raise MotionError(
                    f"quaternion not of unit norm at sample {k} (t = {motion.t[k]:g} s)"
                )
        return motion


#: Excess [rad or m] over a joint's position limit that no motion of the robot has: the file
#: holds degrees, another joint order or another robot.
GROSS_EXCESS = np.pi


def _refuse_gross_excess(robot: Robot, motion: Motion) -> None:
    """:class:`MotionError` when a bounded joint goes beyond a limit by more than
    :data:`GROSS_EXCESS` (a joint a little beyond is a plausibility warning of recognition)."""
    lo, hi = position_limits(robot.model)
    bounded = np.isfinite(lo)
    if not bounded.any():
        return
    excess = np.maximum(lo[bounded] - motion.q[:, bounded], motion.q[:, bounded] - hi[bounded])
    k, column = np.unravel_index(int(np.argmax(excess)), excess.shape)
    if excess[k, column] > GROSS_EXCESS:
        index = int(np.flatnonzero(bounded)[column])
        name = robot.configuration_names()[index]
        raise MotionError(
            f"joint '{name}' is at {motion.q[k, index]:.4g}, {excess[k, column]:.3g} beyond its "
            f"limit, at sample {k}: degrees, another joint order or another robot?"
        )


def save_motion(
    motion: Motion, path: str | Path, *, robot: Robot | None = None, overwrite: bool = False
) -> Path:
    """Write ``motion`` to ``path`` (``.npz`` or ``.csv``), atomically; return the path.

    A CSV needs the robot to name its columns: ``robot``, or the registry robot named by the
    motion. An existing file is kept (and :class:`MotionError` raised) unless ``overwrite``.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".npz":
        content = npz_bytes(motion.t, motion.q, motion.robot, motion.joint_names)
    elif suffix == ".csv":
        content = _csv_text(motion, robot).encode("utf-8")
    else:
        raise MotionError(f"unknown motion file type '{path.suffix}' for {path} (use .npz or .csv)")
    return write_file(path, content, overwrite, MotionError)


def read_motion_file(path: str | Path, robot: Robot | None = None) -> Motion:
    """Read a motion file of taskrec's own format (module doc), checked against ``robot``
    (default: the registry robot the file names), in the model's joint order."""
    path = Path(path)
    if not path.exists():
        raise MotionError(f"motion file not found: {path}")
    suffix = path.suffix.lower()
    if suffix == ".npz":
        t, q, name, joints = read_npz(path)
        robot = _resolve_robot(path, name, robot)
    elif suffix == ".csv":
        preamble, header, data = read_csv_file(path)
        robot = _resolve_robot(path, preamble.robot, robot)
        t, q = _csv_columns(path, robot, preamble.joints, header, data)
        name, joints = robot.name, robot.joint_names
    else:
        raise MotionError(f"unknown motion file type '{path.suffix}' for {path} (use .npz or .csv)")
    try:
        return Motion(t, q, name or robot.name, joints).check_robot(robot)
    except MotionError as exc:
        raise MotionError(f"{path}: {exc}") from None


def _check_types(t: object, q: object, robot: object, joint_names: object) -> None:
    """``TypeError`` for a field of a :class:`Motion` of the wrong Python type: ``t`` and ``q``
    anything numpy reads as an array but None, a string or a mapping; ``robot`` a string;
    ``joint_names`` a list or tuple (or 1-D array) of strings."""
    for name, value in (("t", t), ("q", q)):
        if value is None or isinstance(value, str | bytes | Mapping | set):
            raise wrong_type(name, "an array of numbers", value)
    require(robot, str, "robot", "a robot name (str)")
    if isinstance(joint_names, np.ndarray) and joint_names.ndim == 1:
        joint_names = list(joint_names)
    require_names(joint_names, "joint_names", "joint name")


def _numeric(a: object, what: str) -> np.ndarray:
    arr = np.asarray(a)
    if arr.dtype.kind not in "fiu":
        raise MotionError(f"{what} must hold numbers, got dtype {arr.dtype}")
    return arr.astype(float, copy=False)


def _joint_set_problem(names: list[str], robot: Robot) -> str:
    """'' when ``names`` are the robot's joints, else what is missing/unexpected."""
    have, want = set(names), set(robot.joint_names)
    missing = [n for n in robot.joint_names if n not in have]
    extra = [n for n in names if n not in want]
    parts = []
    if missing:
        parts.append("missing " + few_names(missing))
    if extra:
        parts.append("unexpected " + few_names(extra))
    return "; ".join(parts)


def _resolve_robot(path: Path, name: str | None, robot: Robot | None) -> Robot:
    if robot is not None:
        if name is not None and name != robot.name:
            raise MotionError(f"{path}: motion is for robot '{name}', not '{robot.name}'")
        return robot
    if name is None:
        raise MotionError(f"{path} has no '# robot:' line; pass the robot")
    if name not in available_robots():
        known = ", ".join(available_robots())
        raise MotionError(f"{path}: unknown robot '{name}' (known: {known}; else pass the robot)")
    return load_robot(name)


def _csv_columns(
    path: Path, robot: Robot, joints: list[str] | None, header: list[str], data: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Times and configurations (model order) from CSV columns matched by name."""
    if header[0] != "t":
        raise MotionError(f"{path}: the first column must be 't', not {header[0]!r}")
    if joints is not None and _joint_set_problem(joints, robot):
        problem = _joint_set_problem(joints, robot)
        raise MotionError(f"{path}: '# joints:' does not match robot '{robot.name}': {problem}")
    try:
        order = column_order(header[1:], robot)
    except MotionError as exc:
        raise MotionError(f"{path}: {exc}") from None
    return data[:, 0], data[:, [1 + i for i in order]]


def _csv_text(motion: Motion, robot: Robot | None) -> str:
    """The motion as a motion CSV; ``robot`` (or the registry robot the motion names) names
    its columns."""
    if robot is None:
        if motion.robot not in available_robots():
            raise MotionError(f"cannot name the CSV columns of robot '{motion.robot}'; pass robot=")
        robot = load_robot(motion.robot)
    motion.check_robot(robot)
    names, model = robot.configuration_names(), robot.model
    cols: list[str] = []
    for jname in motion.joint_names:  # the motion's own layout, joint by joint
        joint = model.joints[model.getJointId(jname)]
        cols += names[joint.idx_q : joint.idx_q + joint.nq]
    return csv_text(motion.robot, motion.joint_names, cols, motion.t, motion.q)
