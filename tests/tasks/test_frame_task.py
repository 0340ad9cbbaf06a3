"""The frame task (rows of the local SE(3) log): error and Jacobian against finite differences,
its relation to the pose task, vectorized evaluation, and stack-file round trips."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from _configurations import random_configuration

from taskrec.errors import TaskSpecError
from taskrec.kinematics import along_motion
from taskrec.robot import Robot
from taskrec.tasks import FrameTask, PoseTask, PositionTask, Task, build_task

ROWS = [(0, 1, 2), (0, 2), (1, 3, 5), (3, 4, 5), (0, 1, 2, 3, 4, 5)]


def _numerical_jacobian(robot: Robot, task: Task, q: np.ndarray, eps: float = 1e-6) -> np.ndarray:
    """``(e(q ⊕ εv) - e(q ⊕ -εv)) / 2ε`` for every tangent direction (``pin.integrate``)."""
    data = robot.model.createData()
    columns = []
    for k in range(robot.nv):
        dv = np.zeros(robot.nv)
        dv[k] = eps
        plus = robot.compute_kinematics(pin.integrate(robot.model, q, dv), data)
        e_plus = task.error(robot, plus)
        minus = robot.compute_kinematics(pin.integrate(robot.model, q, -dv), data)
        columns.append((e_plus - task.error(robot, minus)) / (2 * eps))
    return np.array(columns).T


def _target_near(robot: Robot, q: np.ndarray, rng: np.random.Generator) -> pin.SE3:
    """A target placement near the right hand's placement at ``q``."""
    data = robot.compute_kinematics(q, robot.model.createData())
    near = pin.SE3(pin.exp3(rng.normal(scale=0.4, size=3)), rng.normal(scale=0.2, size=3))
    return data.oMf[robot.frame_id("right_hand")] * near


@pytest.mark.parametrize("rows", ROWS)
def test_jacobian_matches_finite_differences(talos: Robot, rows: tuple[int, ...]) -> None:
    rng = np.random.default_rng(sum(rows) + len(rows))
    for _ in range(2):
        q = random_configuration(talos, rng, spread=0.5)
        task = FrameTask(talos, "right_hand", _target_near(talos, q, rng), 1.0, rows)
        data = talos.compute_kinematics(q, talos.model.createData())
        analytic = task.jacobian(talos, data)
        assert analytic.shape == (len(rows), talos.nv)
        numeric = _numerical_jacobian(talos, task, q)
        np.testing.assert_allclose(analytic, numeric, atol=1e-6 * max(1.0, np.abs(numeric).max()))


def test_rows_of_the_pose_error(talos: Robot) -> None:
    """The error and Jacobian are the pose task's rows; rows 0..2 are not the world position
    error once the frame is rotated away from the target."""
    rng = np.random.default_rng(1)
    q = random_configuration(talos, rng, spread=0.5)
    target = _target_near(talos, q, rng)
    data = talos.compute_kinematics(q, talos.model.createData())
    pose = PoseTask(talos, "right_hand", target, 1.0)
    for rows in ROWS:
        frame = FrameTask(talos, "right_hand", target, 1.0, rows)
        np.testing.assert_allclose(frame.error(talos, data), pose.error(talos, data)[list(rows)])
        np.testing.assert_allclose(
            frame.jacobian(talos, data), pose.jacobian(talos, data)[list(rows)]
        )
    position = PositionTask(talos, "right_hand", target.translation, 1.0)
    local = target.rotation.T @ position.error(talos, data)
    translation_rows = FrameTask(talos, "right_hand", target, 1.0).error(talos, data)
    assert np.linalg.norm(translation_rows - local) > 1e-3  # coupled through the rotation
    frame = FrameTask(talos, "right_hand", target, 1.0)
    frame.set_target_from_value(frame.value(talos, data))
    np.testing.assert_allclose(frame.error(talos, data), 0.0, atol=1e-12)


def test_along_a_motion_equals_the_per_sample_error(talos: Robot) -> None:
    rng = np.random.default_rng(2)
    q0 = random_configuration(talos, rng, spread=0.5)
    samples = np.array(
        [pin.integrate(talos.model, q0, rng.normal(scale=0.2, size=talos.nv)) for _ in range(4)]
    )
    task = FrameTask(talos, "right_hand", _target_near(talos, q0, rng), 1.0, (0, 1, 2, 4))
    kinematics = along_motion(talos, samples, task.frame_ids, with_com=False)
    errors, jacobians = task.along(talos, kinematics)
    reference = Task.along(task, talos, kinematics)
    assert errors.shape == (4, 4) and jacobians.shape == (4, 4, talos.nv)
    np.testing.assert_allclose(errors, reference[0], atol=1e-12)
    np.testing.assert_allclose(jacobians, reference[1], atol=1e-12)


def test_stack_file_round_trip(talos: Robot) -> None:
    """An entry with an offset builds the task; its spec (absolute target) builds it again."""
    q = talos.posture()
    data0 = talos.compute_kinematics(q, talos.model.createData())
    entry = {
        "kind": "frame",
        "frames": ["right_hand"],
        "dims": [0, 1, 2],
        "gain": 2.0,
        "offset": {"translation": [0.1, -0.05, 0.2], "rotation": [0.0, 0.0, 0.3]},
    }
    task = build_task(talos, entry, data0)
    assert isinstance(task, FrameTask) and task.name == "frame:right_hand"
    initial = data0.oMf[talos.frame_id("right_hand")]
    shift = np.array([0.1, -0.05, 0.2])
    np.testing.assert_allclose(task.target.translation, initial.translation + shift)
    turn = pin.exp3(np.array([0.0, 0.0, 0.3]))
    np.testing.assert_allclose(task.target.rotation, turn @ initial.rotation)
    spec = task.spec()
    assert spec["dims"] == [0, 1, 2] and spec["kind"] == "frame"
    again = build_task(talos, spec, data0)
    assert isinstance(again, FrameTask) and again.dims == task.dims and again.gain == 2.0
    np.testing.assert_allclose(again.target.homogeneous, task.target.homogeneous, atol=1e-12)
    np.testing.assert_allclose(again.error(talos, data0), task.error(talos, data0), atol=1e-12)
    held = build_task(talos, {"kind": "frame", "frames": ["right_hand"], "gain": 1.0}, data0)
    assert isinstance(held, FrameTask) and held.dims == (0, 1, 2)
    np.testing.assert_allclose(held.error(talos, data0), 0.0, atol=1e-12)


@pytest.mark.parametrize("dims", [[], [6], [2, 1], [0, 0], "012", [True]])
def test_bad_rows_are_refused(talos: Robot, dims: object) -> None:
    data0 = talos.compute_kinematics(talos.posture(), talos.model.createData())
    entry = {"kind": "frame", "frames": ["right_hand"], "dims": dims, "gain": 1.0}
    with pytest.raises(TaskSpecError, match="dims"):
        build_task(talos, entry, data0)
