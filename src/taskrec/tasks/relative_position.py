"""Relative position task: frame B's origin minus frame A's, in world axes."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.kinematics import MotionKinematics
from taskrec.robot import Robot
from taskrec.tasks.base import Task, as_vector, check_dims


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
        super().__init__(name or f"relative_position:{frame_a}->{frame_b}", gain)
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
