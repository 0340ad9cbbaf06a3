"""Gaze task: a frame's local +x axis points at a point of the world."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from taskrec.errors import TaskSpecError
from taskrec.robot import Robot
from taskrec.tasks.base import Task, as_vector


class GazeTask(Task):
    """Make the +x axis of a frame (a camera's optical axis) point at a world point.

    With ``p = R(q)ᵀ (point - o(q)) = (x, y, z)`` the point in the frame's local coordinates [m],
    the feature is its image-plane position ``s = (y/x, z/x)`` (dimensionless, the tangent of the
    angles off the axis) and the target is ``s* = 0``, so ``e = s``. With the local frame Jacobian
    ``J_LOCAL = [J_v; J_ω]``, ``ṗ = -J_v q̇ + [p]× J_ω q̇`` and
    ``J = [[-y/x², 1/x, 0], [-z/x², 0, 1/x]] · (-J_v + [p]× J_ω)``.
    The error is defined only while the point is in front of the frame (``x > 0``).
    """

    kind = "gaze"

    def __init__(
        self,
        robot: Robot,
        frame: str,
        point: Sequence[float] | np.ndarray,
        gain: float,
        name: str | None = None,
    ) -> None:
        super().__init__(name or f"gaze:{frame}", gain)
        self.frame = frame
        self.frame_id = robot.frame_id(frame)
        self.point = as_vector(point, 3, f"task '{self.name}' point")

    @property
    def dim(self) -> int:
        return 2

    @property
    def frame_ids(self) -> tuple[int, ...]:
        return (self.frame_id,)

    def local_point(self, data: pin.Data) -> np.ndarray:
        """The gazed point in the frame's local coordinates [m], shape (3,).

        Raises :class:`TaskSpecError` when the point is not in front of the frame (``x <= 1 cm``),
        where the image-plane error is undefined (and would vanish looking straight away)."""
        point = data.oMf[self.frame_id].actInv(self.point)
        if point[0] <= 0.01:
            raise TaskSpecError(
                f"task '{self.name}': the gazed point is behind the frame '{self.frame}' "
                f"(local x = {point[0]:.3f} m); a gaze task needs it in front"
            )
        return point

    def value(self, robot: Robot, data: pin.Data) -> np.ndarray:
        x, y, z = self.local_point(data)
        return np.array([y / x, z / x])

    def error(self, robot: Robot, data: pin.Data) -> np.ndarray:
        return self.value(robot, data)

    def jacobian(self, robot: Robot, data: pin.Data) -> np.ndarray:
        p = self.local_point(data)
        x, y, z = p
        jac = pin.getFrameJacobian(robot.model, data, self.frame_id, pin.LOCAL)
        d_point = -jac[:3] + pin.skew(p) @ jac[3:]
        d_image = np.array([[-y / x**2, 1.0 / x, 0.0], [-z / x**2, 0.0, 1.0 / x]])
        return d_image @ d_point

    def set_target_from_value(self, value: Any) -> None:
        self.point = as_vector(value, 3, f"task '{self.name}' point")

    def spec(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "kind": self.kind,
            "frames": [self.frame],
            "gain": self.gain,
            "point": self.point.tolist(),
        }
