"""Centre-of-mass task, on any subset of the world axes."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.kinematics import MotionKinematics
from taskrec.robot import Robot
from taskrec.tasks.base import Task, as_vector, check_dims


class ComTask(Task):
    """Drive the robot's centre of mass (world frame, [m]) on the axes ``dims``.

    ``s(q) = c(q)[dims]``; ``e = s - s*``; ``J = J_com[dims]``. Keeping the CoM over the support
    polygon is the usual balance task: ``dims = [0, 1]``.
    """

    kind = "com"

    def __init__(
        self,
        robot: Robot,
        target: Sequence[float] | np.ndarray,
        gain: float,
        dims: Sequence[int] | None = None,
        name: str | None = None,
    ) -> None:
        super().__init__(name or "com", gain)
        self.dims = check_dims(dims, self.name)
        self.target = as_vector(target, len(self.dims), f"task '{self.name}' target")

    @property
    def dim(self) -> int:
        return len(self.dims)

    def value(self, robot: Robot, data: pin.Data) -> np.ndarray:
        return np.asarray(data.com[0])[list(self.dims)].copy()

    def error(self, robot: Robot, data: pin.Data) -> np.ndarray:
        return self.value(robot, data) - self.target

    def jacobian(self, robot: Robot, data: pin.Data) -> np.ndarray:
        return np.asarray(data.Jcom)[list(self.dims)].copy()

    @property
    def reads_com(self) -> bool:
        return True

    def along(self, robot: Robot, kinematics: MotionKinematics) -> tuple[np.ndarray, np.ndarray]:
        com, jacobian = kinematics.centre_of_mass()
        dims = list(self.dims)
        return com[:, dims] - self.target, jacobian[:, dims]

    def set_target_from_value(self, value: Any) -> None:
        self.target = as_vector(value, self.dim, f"task '{self.name}' target")

    def spec(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "kind": self.kind,
            "frames": [],
            "dims": list(self.dims),
            "gain": self.gain,
            "target": self.target.tolist(),
        }
