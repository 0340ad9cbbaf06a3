"""Configuration rows as other tools store them (``qpos``), to and from Pinocchio's layout.

A *qpos row* is one sample of a floating-base robot as MuJoCo and the humanoid-learning datasets
write it: the root position ``x, y, z`` (m), the root quaternion, then each joint's values in the
file's joint order (a hinge: 1 angle in rad; a ball joint: a quaternion). The quaternions are in
one stated order: ``wxyz`` (MuJoCo's) or ``xyzw`` (Pinocchio's, and the retargeted-CSV layout's).
Pinocchio's configuration has the same content with the quaternions as ``x, y, z, w`` and the
joints in the model's depth-first order; :func:`to_configurations` and :func:`to_rows` convert
between the two, matching joints by name when the file names them. A fixed-base robot's row is
its joint values only.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from taskrec.errors import MotionError
from taskrec.motion_csv import few_names
from taskrec.robot import Robot

#: The quaternion orders a file can use.
QUATERNION_ORDERS = ("wxyz", "xyzw")

#: Largest deviation of a quaternion's norm from 1 that reading normalizes away (float32 files,
#: or values printed with 4–6 decimals); beyond it the columns are not a quaternion.
NORM_TOLERANCE = 1e-2


def check_order(order: str) -> str:
    """``order`` if it is one of :data:`QUATERNION_ORDERS`, else :class:`MotionError`."""
    if order not in QUATERNION_ORDERS:
        raise MotionError(f"unknown quaternion order {order!r} (use wxyz or xyzw)")
    return order


def file_joints(robot: Robot, names: Sequence[str] | None) -> list[str]:
    """The joints of a row after the root, in the file's order: ``names`` matched to the model
    (a name of the root joint is dropped), or the model's order when the file names none."""
    movable = robot.joint_names[1:] if robot.has_free_flyer else robot.joint_names
    if names is None:
        return movable
    root = robot.joint_names[0] if robot.has_free_flyer else None
    given = [str(n) for n in names if str(n) != root]
    missing = [n for n in movable if n not in given]
    unknown = [n for n in given if n not in movable]
    if missing or unknown or len(set(given)) != len(given):
        parts = []
        if missing:
            parts.append("missing " + few_names(missing))
        if unknown:
            parts.append("unknown " + few_names(unknown))
        if len(set(given)) != len(given):
            parts.append("a joint named twice")
        raise MotionError(f"joint names do not match robot '{robot.name}': {'; '.join(parts)}")
    return given


def _quaternion_columns(robot: Robot, joints: Sequence[str]) -> list[int]:
    """Start columns, in a row, of every quaternion (root first when there is one)."""
    model, starts, column = robot.model, [], 0
    if robot.has_free_flyer:
        starts.append(3)
        column = 7
    for name in joints:
        joint = model.joints[model.getJointId(name)]
        if joint.shortname() == "JointModelSpherical":
            starts.append(column)
        column += joint.nq
    return starts


def _permutation(robot: Robot, joints: Sequence[str]) -> np.ndarray:
    """Index array ``p`` with ``q[:, i] = row[:, p[i]]`` (after the quaternions are reordered)."""
    model = robot.model
    column = 7 if robot.has_free_flyer else 0
    start: dict[str, int] = {}
    for name in joints:
        start[name] = column
        column += model.joints[model.getJointId(name)].nq
    perm = list(range(7)) if robot.has_free_flyer else []
    for name in robot.joint_names[1:] if robot.has_free_flyer else robot.joint_names:
        nq = model.joints[model.getJointId(name)].nq
        perm += [start[name] + k for k in range(nq)]
    return np.array(perm, dtype=int)


def _reorder_quaternions(rows: np.ndarray, starts: list[int], order: str, to_xyzw: bool) -> None:
    """Turn, in place, each quaternion of ``rows`` from ``order`` to ``x, y, z, w`` (or back)."""
    if order == "xyzw":
        return
    roll = -1 if to_xyzw else 1  # w, x, y, z -> x, y, z, w is a roll by -1
    for s in starts:
        rows[:, s : s + 4] = np.roll(rows[:, s : s + 4], roll, axis=1)


def to_configurations(
    robot: Robot, rows: np.ndarray, order: str, joints: Sequence[str] | None = None
) -> np.ndarray:
    """Pinocchio configurations ``(T, nq)`` from qpos ``rows`` ``(T, nq)`` whose quaternions are
    in ``order`` and whose joints come in the order ``joints`` (default: the model's).
    Quaternions within :data:`NORM_TOLERANCE` of unit norm are normalized."""
    rows = np.array(rows, dtype=float)
    if rows.ndim != 2 or rows.shape[1] != robot.nq:
        raise MotionError(
            f"qpos has shape {rows.shape}; robot '{robot.name}' needs (T, {robot.nq}) "
            f"({'root x, y, z, quaternion, then ' if robot.has_free_flyer else ''}"
            f"{robot.nq - (7 if robot.has_free_flyer else 0)} joint values)"
        )
    if not np.isfinite(rows).all():
        bad = int(np.argmax(~np.isfinite(rows).all(axis=1)))
        raise MotionError(f"qpos has NaN or infinite values (first at sample {bad})")
    order_of = file_joints(robot, joints)
    starts = _quaternion_columns(robot, order_of)
    _reorder_quaternions(rows, starts, check_order(order), to_xyzw=True)
    for s in starts:
        _normalize(rows, s)
    return rows[:, _permutation(robot, order_of)]


def _normalize(rows: np.ndarray, start: int) -> None:
    """Scale the quaternion at columns ``start:start+4`` to unit norm, refusing non-quaternions."""
    norms = np.linalg.norm(rows[:, start : start + 4], axis=1)
    bad = np.abs(norms - 1.0) > NORM_TOLERANCE
    if bad.any():
        k = int(np.argmax(bad))
        raise MotionError(
            f"qpos columns {start}-{start + 3} are not a unit quaternion at sample {k} "
            f"(norm {norms[k]:.4g}); check the column layout"
        )
    off = np.abs(norms - 1.0) > 1e-9  # leave unit quaternions bit for bit as written
    rows[off, start : start + 4] /= norms[off, None]


def to_rows(
    robot: Robot, q: np.ndarray, order: str, joints: Sequence[str] | None = None
) -> np.ndarray:
    """The qpos rows of Pinocchio configurations ``q`` ``(T, nq)``: the inverse of
    :func:`to_configurations` (quaternions in ``order``, joints in the order ``joints``)."""
    order_of = file_joints(robot, joints)
    perm = _permutation(robot, order_of)
    rows = np.empty_like(np.asarray(q, dtype=float))
    rows[:, perm] = q
    _reorder_quaternions(rows, _quaternion_columns(robot, order_of), check_order(order), False)
    return rows


def other_order(order: str) -> str:
    """The quaternion order that is not ``order``."""
    return "xyzw" if check_order(order) == "wxyz" else "wxyz"
