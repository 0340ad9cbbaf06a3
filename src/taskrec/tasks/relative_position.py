"""Relative position task: frame B's origin minus frame A's, in world axes."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.kinematics import MotionKinematics
from taskrec.robot import Robot
from taskrec.tasks.base import Task, as_vector, check_dims, skew_rows


class RelativePositionTask(Task):
    """Drive the vector from frame A's origin to frame B's origin (world axes, [m]).

    ``s(q) = (p_B(q) - p_A(q))[dims]``; ``e = s - s*``; ``J = (J_B - J_A)[:3][dims]`` with
    local-world-aligned frame Jacobians. Keeps the feet (or the hands) a given distance apart.
    """

    kind = "relative_position"

    def __init__(
        self,
        robot: Robot,
        frame_a: str,
        frame_b: str,
        target: Sequence[float] | np.ndarray,
        gain: float,
        dims: Sequence[int] | None = None,
        name: str | None = None,
    ) -> None:
        super().__init__(name or f"{self.kind}:{frame_a}->{frame_b}", gain)
        self.frame_a, self.frame_b = frame_a, frame_b
        self.frame_a_id = robot.frame_id(frame_a)
        self.frame_b_id = robot.frame_id(frame_b)
        self.dims = check_dims(dims, self.name)
        self.target = as_vector(target, len(self.dims), f"task '{self.name}' target")

    @property
    def dim(self) -> int:
        return len(self.dims)

    def value(self, robot: Robot, data: pin.Data) -> np.ndarray:
        diff = data.oMf[self.frame_b_id].translation - data.oMf[self.frame_a_id].translation
        return diff[list(self.dims)]

    def error(self, robot: Robot, data: pin.Data) -> np.ndarray:
        return self.value(robot, data) - self.target

    def jacobian(self, robot: Robot, data: pin.Data) -> np.ndarray:
        jac_a = pin.getFrameJacobian(robot.model, data, self.frame_a_id, pin.LOCAL_WORLD_ALIGNED)
        jac_b = pin.getFrameJacobian(robot.model, data, self.frame_b_id, pin.LOCAL_WORLD_ALIGNED)
        return (jac_b[:3] - jac_a[:3])[list(self.dims)]

    @property
    def frame_ids(self) -> tuple[int, ...]:
        return (self.frame_a_id, self.frame_b_id)

    def along(self, robot: Robot, kinematics: MotionKinematics) -> tuple[np.ndarray, np.ndarray]:
        a, b = kinematics.frame(self.frame_a_id), kinematics.frame(self.frame_b_id)
        dims = list(self.dims)
        errors = (b.translations - a.translations)[:, dims] - self.target
        return errors, (b.world_linear() - a.world_linear())[:, dims]

    def set_target_from_value(self, value: Any) -> None:
        self.target = as_vector(value, self.dim, f"task '{self.name}' target")

    def spec(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "kind": self.kind,
            "frames": [self.frame_a, self.frame_b],
            "dims": list(self.dims),
            "gain": self.gain,
            "target": self.target.tolist(),
        }


class RelativePositionInATask(RelativePositionTask):
    """Drive frame B's origin expressed in frame A's axes, ``[m]``: placo's relative position
    task (what it controls, although its documentation says world axes).

    ``s(q) = (R_Aᵀ (p_B - p_A))[dims]``; with ``d = p_B - p_A`` and ``ω_A`` frame A's angular
    velocity in its own axes, ``ṡ = R_Aᵀ ḋ + [R_Aᵀ d]× ω_A`` (``Ṙ_Aᵀ = -[ω_A]× R_Aᵀ``), so
    ``J = (R_Aᵀ (J_B - J_A)_linear,world + [s]× J_A,angular,local)[dims]``. The world relative
    position is the same task while frame A does not turn.
    """

    kind = "relative_position_in_a"

    def value(self, robot: Robot, data: pin.Data) -> np.ndarray:
        a, b = data.oMf[self.frame_a_id], data.oMf[self.frame_b_id]
        return (a.rotation.T @ (b.translation - a.translation))[list(self.dims)]

    def jacobian(self, robot: Robot, data: pin.Data) -> np.ndarray:
        model = robot.model
        rotation_a = data.oMf[self.frame_a_id].rotation
        jac_a = pin.getFrameJacobian(model, data, self.frame_a_id, pin.LOCAL_WORLD_ALIGNED)
        jac_b = pin.getFrameJacobian(model, data, self.frame_b_id, pin.LOCAL_WORLD_ALIGNED)
        local = rotation_a.T @ (
            data.oMf[self.frame_b_id].translation - data.oMf[self.frame_a_id].translation
        )
        rows = rotation_a.T @ (jac_b[:3] - jac_a[:3]) + pin.skew(local) @ (rotation_a.T @ jac_a[3:])
        return rows[list(self.dims)]

    def along(self, robot: Robot, kinematics: MotionKinematics) -> tuple[np.ndarray, np.ndarray]:
        a, b = kinematics.frame(self.frame_a_id), kinematics.frame(self.frame_b_id)
        dims = list(self.dims)
        turn = a.rotations.transpose(0, 2, 1)  # R_Aᵀ
        local = (turn @ (b.translations - a.translations)[:, :, None])[:, :, 0]
        rows = turn @ (b.world_linear() - a.world_linear())
        rows += skew_rows(local) @ a.jacobians[:, 3:]
        return local[:, dims] - self.target, rows[:, dims]
