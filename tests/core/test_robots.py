"""Robot models from example-robot-data, their postures and frame aliases."""

from __future__ import annotations

import numpy as np
import pytest

from taskrec.errors import RobotError
from taskrec.robot import STANDARD_ALIASES
from taskrec.robots import available_robots, load_robot, robots_directory


@pytest.mark.parametrize("name", ["talos", "romeo", "g1", "icub", "human"])
def test_named_humanoids_load_with_free_flyer_aliases_and_a_standing_posture(name: str) -> None:
    robot = load_robot(name)
    assert robot.has_free_flyer
    assert robot.nv == robot.nq - 1
    q = robot.posture()
    assert robot.within_limits(q)
    data = robot.compute_kinematics(q)
    for alias in STANDARD_ALIASES:
        robot.frame_id(alias)  # resolves
    feet = [data.oMf[robot.frame_id(f)].translation for f in ("left_foot", "right_foot")]
    assert min(f[2] for f in feet) == pytest.approx(0.0, abs=1e-9)
    assert feet[0][1] > feet[1][1]  # left foot on +y: x forward, z up
    head = data.oMf[robot.frame_id("head")]
    assert head.translation[2] > 0.4  # the head is up
    assert head.rotation[:, 0] @ np.array([1.0, 0.0, 0.0]) > 0.95  # and the gaze axis forward


def test_talos_has_its_srdf_half_sitting_and_38_velocity_dofs() -> None:
    talos = load_robot("talos")
    assert talos.nv == 38
    assert talos.default_posture == "half_sitting"
    q = talos.posture("half_sitting")
    knee = talos.model.joints[talos.joint_id("leg_left_4_joint")].idx_q
    assert q[knee] == pytest.approx(0.859395)


def test_loading_twice_gives_independent_models() -> None:
    a, b = load_robot("talos"), load_robot("talos")
    a.model.lowerPositionLimit[10] = -123.0
    a.postures["half_sitting"][10] = 9.0
    assert b.model.lowerPositionLimit[10] != -123.0
    assert b.postures["half_sitting"][10] != 9.0


def test_any_urdf_by_path_with_or_without_free_flyer() -> None:
    urdf = robots_directory() / "ur_description/urdf/ur5_robot.urdf"
    arm = load_robot(urdf, free_flyer=False)
    assert arm.nq == 6 and not arm.has_free_flyer
    floating = load_robot(str(urdf))
    assert floating.nv == 12 and floating.has_free_flyer
    np.testing.assert_array_equal(arm.posture("neutral"), np.zeros(6))


def test_configuration_names_cover_every_entry() -> None:
    talos = load_robot("talos")
    names = talos.configuration_names()
    assert len(names) == talos.nq == len(set(names))
    assert names[:7] == [f"root_joint_{s}" for s in ("x", "y", "z", "qx", "qy", "qz", "qw")]
    assert names[7] == "leg_left_1_joint"


@pytest.mark.parametrize(
    ("call", "fragment"),
    [
        (lambda: load_robot("hrp9"), "unknown robot 'hrp9'"),
        (lambda: load_robot("/no/such/robot.urdf"), "URDF file not found"),
        (lambda: load_robot("talos").frame_id("left_hnad"), "unknown frame 'left_hnad'"),
        (lambda: load_robot("talos").joint_id("knee"), "unknown joint 'knee'"),
        (lambda: load_robot("talos").posture("crouch"), "unknown posture 'crouch'"),
        (lambda: load_robot("talos").check_configuration(np.zeros(5)), "has shape (5,)"),
        (lambda: load_robot("talos").check_configuration(np.zeros(39)), "unit norm"),
    ],
)
def test_bad_requests_raise_clear_errors(call, fragment: str) -> None:
    with pytest.raises(RobotError, match=None) as info:
        call()
    assert fragment in str(info.value)
    assert "\n" not in str(info.value)


def test_a_file_that_is_not_a_urdf_is_refused(tmp_path) -> None:
    bad = tmp_path / "broken.urdf"
    bad.write_text("<robot name='x'><link name=")
    with pytest.raises(RobotError, match="cannot build a model"):
        load_robot(bad)
    assert "talos" in available_robots()
