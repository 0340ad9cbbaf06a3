"""The task abstraction shared by every task kind.

A task drives a feature ``s(q)`` of the robot towards a target ``s*``. It exposes

* ``value(robot, data)``: the feature ``s(q)`` in its natural type (vector, rotation matrix, SE3),
* ``error(robot, data)``: the error ``e(q) = s(q) ⊖ s*``, a vector of size ``dim``,
* ``jacobian(robot, data)``: ``J = ∂e/∂q``, shape ``(dim, nv)``, in the model's tangent space,

all read from a ``data`` on which :meth:`taskrec.robots.Robot.compute_kinematics` has been called,
so that the kinematics of a configuration are computed once for all tasks. The controller makes
``ė = -gain · e``: an unhindered task's error decays exponentially at rate ``gain`` [1/s].
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Sequence
from itertools import pairwise
from typing import Any, ClassVar

import numpy as np
import pinocchio as pin

from taskrec.errors import TaskSpecError
from taskrec.kinematics import MotionKinematics
from taskrec.robot import Robot


class Task(ABC):
    """A task of the stack: a feature, its target, and the gain of its exponential decay.

    Attributes:
        name: Identifier of the task in a stack (unique within a stack).
        gain: Decay rate ``λ`` of the reference behaviour ``ė* = -λ e`` [1/s], non-negative.
    """

    kind: ClassVar[str]

    def __init__(self, name: str, gain: float) -> None:
        self.name = name
        self.gain = _check_gain(gain, name)

    @property
    @abstractmethod
    def dim(self) -> int:
        """Size of the error vector."""

    @abstractmethod
    def value(self, robot: Robot, data: pin.Data) -> Any:
        """The feature ``s(q)``."""

    @abstractmethod
    def error(self, robot: Robot, data: pin.Data) -> np.ndarray:
        """The error ``e(q)``, shape ``(dim,)``."""

    @abstractmethod
    def jacobian(self, robot: Robot, data: pin.Data) -> np.ndarray:
        """The Jacobian ``∂e/∂q``, shape ``(dim, nv)``."""

    @property
    def frame_ids(self) -> tuple[int, ...]:
        """The frames whose placement and Jacobian the task reads (for
        :func:`taskrec.kinematics.along_motion`)."""
        return ()

    @property
    def reads_com(self) -> bool:
        """True when the task reads the centre of mass."""
        return False

    def along(self, robot: Robot, kinematics: MotionKinematics) -> tuple[np.ndarray, np.ndarray]:
        """The error and its Jacobian at every sample of a motion: shapes ``(T, dim)`` and
        ``(T, dim, nv)``, from kinematics computed once (:mod:`taskrec.kinematics`).

        This reference computes each sample's kinematics again and calls :meth:`error` and
        :meth:`jacobian`; task kinds override it with the same quantities computed for all
        samples at once."""
        data = robot.model.createData()
        n = kinematics.samples
        errors, jacobians = np.empty((n, self.dim)), np.empty((n, self.dim, robot.nv))
        for k, q in enumerate(kinematics.q):
            robot.compute_kinematics(q, data)
            errors[k] = self.error(robot, data)
            jacobians[k] = self.jacobian(robot, data)
        return errors, jacobians

    def values_along(self, robot: Robot, kinematics: MotionKinematics) -> np.ndarray:
        """The error at every sample of a motion, shape ``(T, dim)``, from kinematics computed
        once, with or without Jacobians (:func:`taskrec.kinematics.placements_along`). Kinds
        whose Jacobian costs more than their error override it with the error alone."""
        return self.along(robot, kinematics)[0]

    @abstractmethod
    def set_target_from_value(self, value: Any) -> None:
        """Make the target equal to a value of the feature (as returned by :meth:`value`)."""

    @abstractmethod
    def spec(self) -> dict[str, Any]:
        """The task as a stack-file entry (kind, frames/joints, dims, gain, absolute target)."""

    def __repr__(self) -> str:
        return f"{type(self).__name__}(name={self.name!r}, gain={self.gain:g})"


def _check_gain(gain: float, name: str) -> float:
    """Validate a gain [1/s]: finite and non-negative."""
    try:
        value = float(gain)
    except (TypeError, ValueError):
        raise TaskSpecError(f"task '{name}': gain must be a number, got {gain!r}") from None
    if not np.isfinite(value) or value < 0:
        raise TaskSpecError(f"task '{name}': gain must be finite and >= 0, got {gain!r}")
    return value


def as_vector(value: Any, size: int, what: str) -> np.ndarray:
    """``value`` as a finite float vector of shape ``(size,)``, or a :class:`TaskSpecError`."""
    try:
        vec = np.array(value, dtype=float).reshape(-1)  # a copy: callers may pass a view
    except (TypeError, ValueError):
        raise TaskSpecError(f"{what} must be a list of {size} numbers, got {value!r}") from None
    if vec.shape != (size,):
        raise TaskSpecError(f"{what} must have {size} values, got {vec.size}")
    if not np.all(np.isfinite(vec)):
        raise TaskSpecError(f"{what} contains NaN or infinite values")
    return vec


def as_rotation(value: Any, what: str) -> np.ndarray:
    """``value`` as a 3×3 rotation matrix (orthonormal, det +1) or a clear error."""
    try:
        rot = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TaskSpecError(f"{what} must be a 3x3 rotation matrix") from None
    if rot.shape != (3, 3) or not np.all(np.isfinite(rot)):
        raise TaskSpecError(f"{what} must be a 3x3 rotation matrix of finite numbers")
    if not np.allclose(rot.T @ rot, np.eye(3), atol=1e-3) or np.linalg.det(rot) < 0:
        raise TaskSpecError(f"{what} is not a rotation matrix (orthonormal with det +1)")
    u, _, vt = np.linalg.svd(rot)  # nearest rotation: values rounded to a few decimals are fine
    return u @ vt


def check_dims(dims: Sequence[int] | None, name: str) -> tuple[int, ...]:
    """Axis indices (subset of 0, 1, 2 = x, y, z) in increasing order; all three when None.

    Unsorted or repeated axes are refused rather than reordered, since the target values are
    given in the order of ``dims``."""
    if dims is None:
        return (0, 1, 2)
    if isinstance(dims, str | bytes) or not isinstance(dims, Sequence):
        raise TaskSpecError(f"task '{name}': dims must be a list of axis indices 0, 1, 2")
    if not all(isinstance(d, int | np.integer) and not isinstance(d, bool) for d in dims):
        raise TaskSpecError(f"task '{name}': dims must be axis indices 0, 1, 2")
    out = tuple(int(d) for d in dims)
    if not out or any(d not in (0, 1, 2) for d in out):
        raise TaskSpecError(f"task '{name}': dims must be a non-empty subset of 0, 1, 2")
    if any(b <= a for a, b in pairwise(out)):
        raise TaskSpecError(f"task '{name}': dims must be increasing without repeats, got {out}")
    return out


def skew_rows(vectors: np.ndarray) -> np.ndarray:
    """``[v]×`` of every row of ``vectors`` ``(T, 3)``, shape ``(T, 3, 3)``."""
    x, y, z = vectors[:, 0], vectors[:, 1], vectors[:, 2]
    zero = np.zeros_like(x)
    return np.stack(
        [np.stack([zero, -z, y], -1), np.stack([z, zero, -x], -1), np.stack([-y, x, zero], -1)],
        axis=1,
    )
