"""Pose task: a frame's placement in SE(3) (contacts are pose tasks at top priority)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.kinematics import MotionKinematics
from taskrec.robot import Robot
from taskrec.tasks.base import Task
from taskrec.tasks.frame import relative_log

#: The six rows of ``log6`` (linear, then angular).
ALL_ROWS = (0, 1, 2, 3, 4, 5)


class PoseTask(Task):
    """Drive the placement of a frame to a target placement.

    ``s(q) = M(q)`` in SE(3); ``e = log6(M*⁻¹ M)`` (linear part [m] then angular part [rad], in the
    frame's local axes); ``J = Jlog6(M*⁻¹ M) · J_LOCAL``. A foot kept fixed on the ground is a pose
    task whose target is its initial placement.
    """

    kind = "pose"

    def __init__(
        self,
        robot: Robot,
        frame: str,
        target: pin.SE3,
        gain: float,
        name: str | None = None,
    ) -> None:
        super().__init__(name or f"pose:{frame}", gain)
        self.frame = frame
        self.frame_id = robot.frame_id(frame)
        self.target = pin.SE3(target)

    @property
    def dim(self) -> int:
        return 6

    def value(self, robot: Robot, data: pin.Data) -> pin.SE3:
        return pin.SE3(data.oMf[self.frame_id])

    def _relative(self, data: pin.Data) -> pin.SE3:
        return self.target.actInv(data.oMf[self.frame_id])

    def error(self, robot: Robot, data: pin.Data) -> np.ndarray:
        return pin.log6(self._relative(data)).vector

    def jacobian(self, robot: Robot, data: pin.Data) -> np.ndarray:
        jac = pin.getFrameJacobian(robot.model, data, self.frame_id, pin.LOCAL)
        return pin.Jlog6(self._relative(data)) @ jac

    @property
    def frame_ids(self) -> tuple[int, ...]:
        return (self.frame_id,)

    def along(self, robot: Robot, kinematics: MotionKinematics) -> tuple[np.ndarray, np.ndarray]:
        path = kinematics.frame(self.frame_id)
        errors, jlog = relative_log(path.rotations, path.translations, self.target, ALL_ROWS)
        return errors, jlog @ path.jacobians

    def set_target_from_value(self, value: Any) -> None:
        self.target = pin.SE3(value)

    def spec(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "kind": self.kind,
            "frames": [self.frame],
            "gain": self.gain,
            "target": {
                "translation": self.target.translation.tolist(),
                "rotation": self.target.rotation.tolist(),
            },
        }
