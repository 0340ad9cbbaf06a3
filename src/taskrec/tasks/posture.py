"""Posture task: a subset of one-degree-of-freedom joints driven to given angles."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.errors import TaskSpecError
from taskrec.kinematics import MotionKinematics
from taskrec.robot import Robot
from taskrec.tasks.base import Task, as_vector


class PostureTask(Task):
    """Drive some joints to target values [rad, or m for prismatic joints].

    ``s(q) = q[joints]``; ``e = s - s*``; ``J`` selects the joints' velocity columns.
    Only joints with one configuration and one velocity entry (revolute, prismatic) are accepted.
    """

    kind = "posture"

    def __init__(
        self,
        robot: Robot,
        joints: Sequence[str],
        target: Sequence[float] | np.ndarray,
        gain: float,
        name: str | None = None,
    ) -> None:
        super().__init__(name or "posture", gain)
        if isinstance(joints, str) or not joints:
            raise TaskSpecError(f"task '{self.name}': joints must be a non-empty list of names")
        self.joints = list(joints)
        self.idx_q: list[int] = []
        self.idx_v: list[int] = []
        for jname in self.joints:
            joint = robot.model.joints[robot.joint_id(jname)]
            if joint.nq != 1 or joint.nv != 1:
                raise TaskSpecError(
                    f"task '{self.name}': joint '{jname}' has {joint.nq} configuration entries; "
                    "a posture task takes one-dof joints only"
                )
            self.idx_q.append(joint.idx_q)
            self.idx_v.append(joint.idx_v)
        self.target = as_vector(target, len(self.joints), f"task '{self.name}' target")
        self._selection = np.zeros((len(self.joints), robot.nv))
        self._selection[np.arange(len(self.joints)), self.idx_v] = 1.0

    @property
    def dim(self) -> int:
        return len(self.joints)

    def value_at(self, q: np.ndarray) -> np.ndarray:
        """The feature read directly from a configuration ``q``."""
        return np.asarray(q)[self.idx_q].copy()

    def value(self, robot: Robot, data: pin.Data) -> np.ndarray:
        # Pinocchio's data does not keep q; joint placements do, but reading q is exact.
        return self.value_at(self._q(robot, data))

    def error(self, robot: Robot, data: pin.Data) -> np.ndarray:
        return self.value(robot, data) - self.target

    def jacobian(self, robot: Robot, data: pin.Data) -> np.ndarray:
        return self._selection.copy()

    def along(self, robot: Robot, kinematics: MotionKinematics) -> tuple[np.ndarray, np.ndarray]:
        errors = kinematics.q[:, self.idx_q] - self.target
        return errors, np.repeat(self._selection[None], kinematics.samples, axis=0)

    def values_along(self, robot: Robot, kinematics: MotionKinematics) -> np.ndarray:
        return kinematics.q[:, self.idx_q] - self.target

    def set_target_from_value(self, value: Any) -> None:
        self.target = as_vector(value, self.dim, f"task '{self.name}' target")

    def spec(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "kind": self.kind,
            "joints": list(self.joints),
            "gain": self.gain,
            "target": self.target.tolist(),
        }

    @staticmethod
    def _q(robot: Robot, data: pin.Data) -> np.ndarray:
        q = getattr(data, "taskrec_q", None)
        if q is None:
            raise TaskSpecError(
                "posture task: kinematics were not computed with compute_kinematics"
            )
        return q
