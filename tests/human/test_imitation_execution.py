"""Execution settings and the robot's imitation stack."""

from __future__ import annotations

import pytest

from taskrec.errors import TaskrecError
from taskrec.human.execution import ImitationSettings, hand_task_name, one_dof_joints
from taskrec.robot import Robot


def test_settings_are_checked() -> None:
    with pytest.raises(TaskrecError, match="reference"):
        ImitationSettings(reference="copy")
    with pytest.raises(TaskrecError, match="hand_gain"):
        ImitationSettings(hand_gain=400.0)
    with pytest.raises(TaskrecError, match="max_extension"):
        ImitationSettings(max_extension=1.2)


def test_the_posture_task_covers_the_one_dof_joints(talos: Robot) -> None:
    joints = one_dof_joints(talos)
    assert "arm_right_2_joint" in joints and "root_joint" not in joints
    assert all(talos.model.joints[talos.joint_id(j)].nv == 1 for j in joints)
    assert hand_task_name("left_hand") == "relative_position:torso->left_hand"
