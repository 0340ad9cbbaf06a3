"""Pose task: a frame's placement in SE(3) (contacts are pose tasks at top priority)."""

from __future__ import annotations

from typing import Any

import pinocchio as pin

from taskrec.robot import Robot
from taskrec.tasks.frame import FrameTask

#: The six rows of ``log6`` (linear, then angular).
ALL_ROWS = (0, 1, 2, 3, 4, 5)


class PoseTask(FrameTask):
    """Drive the placement of a frame to a target placement.

    ``s(q) = M(q)`` in SE(3); ``e = log6(M*⁻¹ M)`` (linear part [m] then angular part [rad], in the
    frame's local axes); ``J = Jlog6(M*⁻¹ M) · J_LOCAL``: the frame task on all six rows. A foot
    kept fixed on the ground is a pose task whose target is its initial placement.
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
        super().__init__(robot, frame, target, gain, ALL_ROWS, name or f"{self.kind}:{frame}")

    def spec(self) -> dict[str, Any]:
        entry = super().spec()
        del entry["dims"]
        return entry
