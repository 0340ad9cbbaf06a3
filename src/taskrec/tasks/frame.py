"""Frame task: some rows of a frame's SE(3) error in its local axes (the convention of pink, mink
and TSID frame tasks)."""

from __future__ import annotations

from collections.abc import Sequence
from itertools import pairwise
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.errors import TaskSpecError
from taskrec.kinematics import MotionKinematics
from taskrec.robot import Robot
from taskrec.tasks.base import Task

#: Rows of ``log6`` a frame task keeps when its entry names none: the translation rows, the
#: common use (pink's ``FrameTask(position_cost=1, orientation_cost=0)``).
DEFAULT_ROWS = (0, 1, 2)


def check_rows(dims: Sequence[int] | None, name: str) -> tuple[int, ...]:
    """Rows of ``log6`` (0–2 linear, 3–5 angular) in increasing order; :data:`DEFAULT_ROWS`
    when None. Unsorted or repeated rows are refused rather than reordered."""
    if dims is None:
        return DEFAULT_ROWS
    if isinstance(dims, str | bytes) or not isinstance(dims, Sequence | np.ndarray):
        raise TaskSpecError(f"task '{name}': dims must be a list of rows 0..5 of log6")
    if not all(isinstance(d, int | np.integer) and not isinstance(d, bool) for d in dims):
        raise TaskSpecError(f"task '{name}': dims must be rows 0..5 of log6")
    out = tuple(int(d) for d in dims)
    if not out or any(d not in range(6) for d in out):
        raise TaskSpecError(f"task '{name}': dims must be a non-empty subset of 0..5")
    if any(b <= a for a, b in pairwise(out)):
        raise TaskSpecError(f"task '{name}': dims must be increasing without repeats, got {out}")
    return out


class FrameTask(Task):
    """Drive some rows of a frame's placement error, taken in the frame's local axes.

    ``e = log6(M*⁻¹ M)[dims]``: the rows ``dims`` of the SE(3) log of the placement relative to
    the target (rows 0–2 linear [m], 3–5 angular [rad], in the frame's local axes);
    ``J = (Jlog6(M*⁻¹ M) · J_LOCAL)[dims]``. All six rows are a :class:`~taskrec.tasks.PoseTask`,
    rows 3–5 an orientation in local axes. The translation rows alone are *not* a world position:
    ``log6`` couples them with the rotation (``V⁻¹(θ) R*ᵀ (p - p*)``, ``θ = log3(R*ᵀ R)``), so
    their Jacobian and their motion depend on the target rotation ``R*`` even though it is not
    controlled.
    """

    kind = "frame"

    def __init__(
        self,
        robot: Robot,
        frame: str,
        target: pin.SE3,
        gain: float,
        dims: Sequence[int] | None = None,
        name: str | None = None,
    ) -> None:
        super().__init__(name or f"frame:{frame}", gain)
        self.frame = frame
        self.frame_id = robot.frame_id(frame)
        self.dims = check_rows(dims, self.name)
        self.target = pin.SE3(target)

    @property
    def dim(self) -> int:
        return len(self.dims)

    def value(self, robot: Robot, data: pin.Data) -> pin.SE3:
        return pin.SE3(data.oMf[self.frame_id])

    def _relative(self, data: pin.Data) -> pin.SE3:
        return self.target.actInv(data.oMf[self.frame_id])

    def error(self, robot: Robot, data: pin.Data) -> np.ndarray:
        return pin.log6(self._relative(data)).vector[list(self.dims)]

    def jacobian(self, robot: Robot, data: pin.Data) -> np.ndarray:
        jac = pin.getFrameJacobian(robot.model, data, self.frame_id, pin.LOCAL)
        return (pin.Jlog6(self._relative(data)) @ jac)[list(self.dims)]

    @property
    def frame_ids(self) -> tuple[int, ...]:
        return (self.frame_id,)

    def along(self, robot: Robot, kinematics: MotionKinematics) -> tuple[np.ndarray, np.ndarray]:
        path = kinematics.frame(self.frame_id)
        errors, jlog = relative_log(path.rotations, path.translations, self.target, self.dims)
        return errors, jlog @ path.jacobians

    def values_along(self, robot: Robot, kinematics: MotionKinematics) -> np.ndarray:
        path = kinematics.frame(self.frame_id)
        return relative_errors(path.rotations, path.translations, self.target, self.dims)[0]

    def set_target_from_value(self, value: Any) -> None:
        self.target = pin.SE3(value)

    def spec(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "kind": self.kind,
            "frames": [self.frame],
            "dims": list(self.dims),
            "gain": self.gain,
            "target": {
                "translation": self.target.translation.tolist(),
                "rotation": self.target.rotation.tolist(),
            },
        }


def relative_errors(
    rotations: np.ndarray, translations: np.ndarray, target: pin.SE3, dims: Sequence[int]
) -> tuple[np.ndarray, np.ndarray]:
    """``(log6(M*⁻¹ M_k)[dims], M*⁻¹ M_k)`` at every placement ``M_k`` of a path: shape
    ``(T, m)`` (rows 0–2 [m], 3–5 [rad], local axes) and the relative placements as homogeneous
    matrices ``(T, 4, 4)``, from ``rotations`` ``(T, 3, 3)`` (world ← frame) and
    ``translations`` ``(T, 3)`` [m]."""
    rows = list(dims)
    rotation, origin = target.rotation, target.translation
    relative = np.zeros((len(rotations), 4, 4))  # M*⁻¹ M at every sample
    relative[:, :3, :3] = rotation.T @ rotations
    relative[:, :3, 3] = (translations - origin) @ rotation
    relative[:, 3, 3] = 1.0
    log6 = pin.log6
    errors = np.array([log6(m).vector for m in relative]).reshape(len(relative), 6)
    return errors[:, rows], relative


def relative_log(
    rotations: np.ndarray, translations: np.ndarray, target: pin.SE3, dims: Sequence[int]
) -> tuple[np.ndarray, np.ndarray]:
    """``(log6(M*⁻¹ M_k)[dims], Jlog6(M*⁻¹ M_k)[dims])`` at every placement of a path
    (:func:`relative_errors`): shapes ``(T, m)`` and ``(T, m, 6)``. Multiply the second by
    ``J_LOCAL`` ``(T, 6, nv)`` for the task's Jacobian."""
    errors, relative = relative_errors(rotations, translations, target, dims)
    rows = list(dims)
    jlog = np.array([pin.Jlog6(pin.SE3(m[:3, :3], m[:3, 3])) for m in relative])
    return errors, jlog.reshape(len(relative), 6, 6)[:, rows]
