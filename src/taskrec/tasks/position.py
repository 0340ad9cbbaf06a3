"""Position task: a frame's origin, in world coordinates."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.kinematics import MotionKinematics
from taskrec.robot import Robot
from taskrec.tasks.base import Task, as_vector, check_dims


class PositionTask(Task):
    """Drive the origin of a frame to a point of the world.

    ``s(q) = p(q)[dims]``, the frame origin in the world frame [m] restricted to the axes ``dims``;
    ``e = s - s*``; ``J = J_LWA[:3][dims]``, the linear rows of the frame Jacobian in the
    local-world-aligned convention.
    """

    kind = "position"

    def __init__(
        self,
        robot: Robot,
        frame: str,
        target: Sequence[float] | np.ndarray,
        gain: float,
        dims: Sequence[int] | None = None,
        name: str | None = None,
    ) -> None:
        super().__init__(name or f"position:{frame}", gain)
        self.frame = frame
        self.frame_id = robot.frame_id(frame)
        self.dims = check_dims(dims, self.name)
        self.target = as_vector(target, len(self.dims), f"task '{self.name}' target")

    @property
    def dim(self) -> int:
        return len(self.dims)

    def value(self, robot: Robot, data: pin.Data) -> np.ndarray:
        return data.oMf[self.frame_id].translation[list(self.dims)].copy()

    def error(self, robot: Robot, data: pin.Data) -> np.ndarray:
        return self.value(robot, data) - self.target

    def jacobian(self, robot: Robot, data: pin.Data) -> np.ndarray:
        jac = pin.getFrameJacobian(robot.model, data, self.frame_id, pin.LOCAL_WORLD_ALIGNED)
        return jac[list(self.dims)]

    @property
    def frame_ids(self) -> tuple[int, ...]:
        return (self.frame_id,)

    def along(self, robot: Robot, kinematics: MotionKinematics) -> tuple[np.ndarray, np.ndarray]:
        path, dims = kinematics.frame(self.frame_id), list(self.dims)
        return path.translations[:, dims] - self.target, path.world_linear()[:, dims]

    def set_target_from_value(self, value: Any) -> None:
        self.target = as_vector(value, self.dim, f"task '{self.name}' target")

    def spec(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "kind": self.kind,
            "frames": [self.frame],
            "dims": list(self.dims),
            "gain": self.gain,
            "target": self.target.tolist(),
        }
