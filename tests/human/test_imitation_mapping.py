"""The mapping of the human's hands onto Talos: shoulders, reach scale, workspace balls."""

from __future__ import annotations

import numpy as np
import pytest

from taskrec.human.mapping import Workspace, hand_mapping, robot_workspace, shoulder_joint
from taskrec.robot import Robot


def test_shoulders_are_the_points_the_upper_arms_turn_about(humanoid: Robot, talos: Robot) -> None:
    data = talos.compute_kinematics(talos.posture(), talos.model.createData())
    # Talos: arm_*_1 turns the shoulder about a vertical axis; arm_*_2 and 3 intersect.
    assert talos.model.names[shoulder_joint(talos, "right_hand", data)] == "arm_right_2_joint"
    data = humanoid.compute_kinematics(humanoid.posture(), humanoid.model.createData())
    assert humanoid.model.names[shoulder_joint(humanoid, "left_hand", data)] == "left_shoulder"


def test_the_mapping_scales_by_the_arm_reach(humanoid: Robot, talos: Robot) -> None:
    mapping = hand_mapping(humanoid, talos)
    assert mapping.human.reach == pytest.approx(0.534, abs=2e-3)
    assert mapping.robot.reach == pytest.approx(0.630, abs=2e-3)
    assert mapping.scale == pytest.approx(mapping.robot.reach / mapping.human.reach)
    np.testing.assert_allclose(mapping.axes, np.eye(3), atol=1e-2)
    shoulder = mapping.human.shoulders["right_hand"]
    moved = mapping.apply("right_hand", np.array([shoulder, shoulder + np.array([0.0, 0.0, -0.1])]))
    np.testing.assert_allclose(moved[0], mapping.robot.shoulders["right_hand"])
    assert np.linalg.norm(moved[1] - moved[0]) == pytest.approx(0.1 * mapping.scale, rel=1e-2)
    ball = robot_workspace(mapping, 0.9)
    assert ball.radii["left_hand"] == pytest.approx(0.9 * mapping.robot.reaches["left_hand"])
    np.testing.assert_array_equal(ball.centres["left_hand"], mapping.robot.shoulders["left_hand"])


def test_workspace_clamps_targets_radially() -> None:
    ball = Workspace({"right_hand": np.zeros(3)}, {"right_hand": 0.5})
    np.testing.assert_allclose(ball.clamp("right_hand", np.array([1.0, 0.0, 0.0])), [0.5, 0, 0])
    inside = np.array([[0.1, 0.2, 0.0], [0.0, 0.0, -0.3]])
    np.testing.assert_allclose(ball.clamp("right_hand", inside), inside)
