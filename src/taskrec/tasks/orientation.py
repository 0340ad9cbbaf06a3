"""Orientation task: a frame's rotation, error in so(3)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.kinematics import MotionKinematics
from taskrec.robot import Robot
from taskrec.tasks.base import Task, as_rotation


class OrientationTask(Task):
    """Drive the rotation of a frame to a target rotation.

    ``s(q) = R(q)``, the frame's rotation in the world; ``e = log3(R*ᵀ R)`` [rad], the rotation
    vector taking the target to the current rotation, in the frame's local axes;
    ``J = Jlog3(R*ᵀ R) · J_LOCAL[3:]``.
    """

    kind = "orientation"

    def __init__(
        self,
        robot: Robot,
        frame: str,
        target: Any,
        gain: float,
        name: str | None = None,
    ) -> None:
        super().__init__(name or f"orientation:{frame}", gain)
        self.frame = frame
        self.frame_id = robot.frame_id(frame)
        self.target = as_rotation(target, f"task '{self.name}' target")

    @property
    def dim(self) -> int:
        return 3

    def value(self, robot: Robot, data: pin.Data) -> np.ndarray:
        return data.oMf[self.frame_id].rotation.copy()

    def _relative(self, data: pin.Data) -> np.ndarray:
        return self.target.T @ data.oMf[self.frame_id].rotation

    def error(self, robot: Robot, data: pin.Data) -> np.ndarray:
        return pin.log3(self._relative(data))

    def jacobian(self, robot: Robot, data: pin.Data) -> np.ndarray:
        jac = pin.getFrameJacobian(robot.model, data, self.frame_id, pin.LOCAL)
        return pin.Jlog3(self._relative(data)) @ jac[3:]

    @property
    def frame_ids(self) -> tuple[int, ...]:
        return (self.frame_id,)

    def along(self, robot: Robot, kinematics: MotionKinematics) -> tuple[np.ndarray, np.ndarray]:
        path = kinematics.frame(self.frame_id)
        relative = self.target.T @ path.rotations
        errors = np.array([pin.log3(r) for r in relative])
        jlog = np.array([pin.Jlog3(r) for r in relative])
        return errors, jlog @ path.jacobians[:, 3:]

    def values_along(self, robot: Robot, kinematics: MotionKinematics) -> np.ndarray:
        relative = self.target.T @ kinematics.frame(self.frame_id).rotations
        return np.array([pin.log3(r) for r in relative]).reshape(len(relative), 3)

    def set_target_from_value(self, value: Any) -> None:
        self.target = as_rotation(value, f"task '{self.name}' target")

    def spec(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "kind": self.kind,
            "frames": [self.frame],
            "gain": self.gain,
            "target": self.target.tolist(),
        }
