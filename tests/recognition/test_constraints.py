"""Prior constraints: contacts measured on a frame's path, joint-limit rows, contact names."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from taskrec.errors import RobotError, TaskrecError
from taskrec.kinematics import FramePath
from taskrec.recognition.constraints import _contact_frames, prior_constraints
from taskrec.recognition.contacts import ANGLE_TOLERANCE, POSITION_TOLERANCE, frame_motion
from taskrec.robot import Robot

SAMPLES, NV = 50, 4


def _path(drift: np.ndarray, turn: float = 0.0) -> FramePath:
    """A frame translated by ``drift`` ``(SAMPLES, 3)`` [m] and turned about z by up to
    ``turn`` [rad], whose Jacobian moves it along the first velocity coordinates."""
    angles = np.linspace(0.0, turn, SAMPLES)
    rotations = np.array([pin.exp3(np.array([0.0, 0.0, a])) for a in angles])
    jacobians = np.zeros((SAMPLES, 6, NV))
    jacobians[:, :3, :3] = np.eye(3)
    jacobians[:, 5, 3] = 1.0
    return FramePath(rotations, np.asarray(drift, dtype=float), jacobians)


def test_a_still_frame_is_fixed_and_its_limits_grow_with_the_noise() -> None:
    still = _path(np.zeros((SAMPLES, 3)))
    quiet = frame_motion(still, np.zeros(NV))
    assert quiet.fixed and quiet.displacement == 0.0
    assert quiet.position_limit == pytest.approx(POSITION_TOLERANCE)
    assert quiet.angle_limit == pytest.approx(ANGLE_TOLERANCE)
    noisy = frame_motion(still, np.full(NV, 1e-3))
    # 5 σ of the origin: three unit rows carry σ = 1e-3 each, so ‖σ_p‖ = √3 mm.
    assert noisy.position_limit == pytest.approx(5 * np.sqrt(3) * 1e-3 + POSITION_TOLERANCE)
    assert noisy.angle_limit == pytest.approx(5e-3 + ANGLE_TOLERANCE)


def test_a_frame_that_slides_or_turns_is_not_fixed() -> None:
    slide = np.zeros((SAMPLES, 3))
    slide[:, 0] = np.linspace(0.0, 0.02, SAMPLES)  # 2 cm: a step, not a held foot's drift
    moved = frame_motion(_path(slide), np.zeros(NV))
    assert moved.displacement == pytest.approx(0.02) and not moved.fixed
    turned = frame_motion(_path(np.zeros((SAMPLES, 3)), turn=0.1), np.zeros(NV))
    assert turned.rotation == pytest.approx(0.1) and not turned.fixed
    drift = np.zeros((SAMPLES, 3))
    drift[:, 2] = np.linspace(0.0, 0.8 * POSITION_TOLERANCE, SAMPLES)
    assert frame_motion(_path(drift), np.zeros(NV)).fixed  # millimetres of drift stay a contact


def test_prior_constraints_stack_contact_rows_and_limit_rows_where_flagged(talos: Robot) -> None:
    nv = talos.nv
    jac = np.zeros((SAMPLES, 6, nv))
    jac[:, :, :6] = np.eye(6)
    path = FramePath(np.repeat(np.eye(3)[None], SAMPLES, 0), np.zeros((SAMPLES, 3)), jac)
    flags = np.zeros(SAMPLES, dtype=bool)
    flags[10:20] = True
    joint = "arm_left_4_joint"
    limits = {joint: flags, "arm_right_4_joint": np.zeros(SAMPLES, dtype=bool)}
    rows, saturated = prior_constraints(talos, SAMPLES, limits, ["left_foot"], {"left_foot": path})
    assert rows.shape == (SAMPLES, 7, nv) and saturated == [joint]
    np.testing.assert_array_equal(rows[:, :6], jac)
    column = talos.model.joints[talos.model.getJointId(joint)].idx_v
    assert np.all(rows[10:20, 6, column] == 1.0) and rows[:, 6].sum() == 10.0
    empty, none = prior_constraints(talos, SAMPLES, {}, [], {})
    assert empty.shape == (SAMPLES, 0, nv) and none == []


def test_contact_names_are_checked(talos: Robot) -> None:
    assert _contact_frames(talos, None) == ["left_foot", "right_foot"]
    assert _contact_frames(talos, ["left_foot"]) == ["left_foot"]
    with pytest.raises(TaskrecError, match="not a string"):
        _contact_frames(talos, "left_foot")
    with pytest.raises(TaskrecError, match="listed twice"):
        _contact_frames(talos, ["left_foot", "left_foot"])
    with pytest.raises(RobotError, match="unknown frame 'left_fot'"):
        _contact_frames(talos, ["left_fot"])
